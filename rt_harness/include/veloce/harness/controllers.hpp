#pragma once
//! The controllers the harness can run, built from the options (a kind, its settings from a
//! TOML file and a spec, by the one reader veloce/settings/), and their settings as JSON for the report: every
//! field of the controller's settings struct, from its field list. NullController is the
//! baseline's empty controller.

#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <veloce/controller.hpp>
#include <veloce/model.hpp>
#include <veloce/plant.hpp>
#include <veloce/time_scaling.hpp>

#include <veloce/harness/options.hpp>
#include <veloce/harness/time_budget.hpp>

namespace veloce::harness {

//! The baseline: zero torque, no work, never faults. Its TET is the cost of a virtual call
//! between two clock reads, the floor under every other controller's TET.
class NullController final : public Controller {
 public:
  StepInfo step(const Measurement&, const Reference&, double, Vec4& torque) noexcept override {
    torque.setZero();
    return StepInfo{};
  }
  void reset() noexcept override {}
  const char* name() const noexcept override { return "none"; }
  bool faulted() const noexcept override { return false; }
};

//! A controller with its description.
struct ControllerSetup {
  std::unique_ptr<Controller> controller;
  std::string settings_json;   //!< a JSON object with every setting
  std::string model_json;      //!< every parameter of the controller's model; "" when it has none (pd, none)
  bool uses_plant = true;      //!< false for the baseline: no plant is stepped
  TimeBudget time_budget;      //!< the solver's budget and what set it (time_budget.hpp)
  //! The saturation of the controller's output torque [N m]: its setting of flat keyword
  //! torque_limit (the PD part of every kind but none); NaN when it has none.
  double torque_limit = std::numeric_limits<double>::quiet_NaN();
};

//! Everything a run builds from its options before the loop: the controller on its model, and
//! the plant, each validated once (by its constructor).
struct RunSetup {
  ControllerSetup controller;
  ControllerKind kind = ControllerKind::kExFast;  //!< as run: --controller's, else the config's
  std::string kind_name = "exfast";               //!< its name (pd_observer, ...)
  Params plant_params;         //!< the nominal robot the plant draws its true robot from
  PlantOptions plant_options;  //!< with period = the loop's
  std::unique_ptr<Plant> plant;  //!< built from plant_params and plant_options
  std::string plant_json;      //!< {"model", "options", "true_params"}: every field
  //! The time-scaling governor's settings when it is on (--time-scaling, or the --config's
  //! [time_scaling] table unless it says enabled = false); nullopt: off. Its torque_limit is
  //! the controller's (ControllerSetup::torque_limit) unless the table sets one.
  std::optional<TimeScalingSettings> time_scaling;
  //! What set time_scaling->torque_limit: "controller" (its torque_limit), "--config FILE"
  //! (the [time_scaling] table) or "default" (TimeScalingSettings'); empty when off.
  std::string time_scaling_torque_limit_source;
};

//! Builds the controller and the plant of a run: the kind's defaults (Table II), its fixed
//! settings (pd_observer: nmpc=false), the harness's default time budget (time_budget.hpp;
//! kinds with the setting time_budget_us), the --config file's, --algorithm / --horizon /
//! --time-budget-us (each the spec assignment of its flat keyword; refused by a kind without
//! it), then the --controller spec's; the control period is the loop's. The time-scaling
//! governor's settings: TimeScalingSettings' defaults, the controller's torque_limit, the
//! --config's [time_scaling] table (every field of TimeScalingSettings, plus enabled). Throws
//! InvalidArgument with a one-line message naming the setting, the option or the file when
//! anything is bad.
RunSetup make_run_setup(const HarnessOptions& options);

}  // namespace veloce::harness
