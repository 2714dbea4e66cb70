#pragma once
//! The controllers the harness can run, built from the options (a kind, its settings from a
//! TOML file and a spec, settings_io.hpp), and their settings as JSON for the report: every
//! field of the controller's settings struct, from its field list. NullController is the
//! baseline's empty controller.

#include <memory>
#include <string>

#include <veloce/controller.hpp>
#include <veloce/model.hpp>
#include <veloce/plant.hpp>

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
};

//! Builds the controller and the plant of a run: the kind's defaults (Table II), its fixed
//! settings (pd_observer: nmpc=false), the harness's default time budget (time_budget.hpp;
//! kinds with the setting time_budget_us), the --config file's, --algorithm / --horizon /
//! --time-budget-us (each the spec assignment of its flat keyword; refused by a kind without
//! it), then the --controller spec's; the control period is the loop's. Throws
//! InvalidArgument with a one-line message naming the setting, the option or the file when
//! anything is bad.
RunSetup make_run_setup(const HarnessOptions& options);

}  // namespace veloce::harness
