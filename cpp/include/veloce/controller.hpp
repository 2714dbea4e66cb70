#pragma once
//! The interface every controller of veloce-rt implements, so that the closed-loop
//! simulation, the benchmarks and the real-time harness can run any of them.

#include <array>
#include <limits>

#include <veloce/field_list.hpp>
#include <veloce/reference.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! What the drives report at the start of a control period.
struct Measurement {
  Vec4 q = Vec4::Zero();   //!< joint angles [rad]
  Vec4 qd = Vec4::Zero();  //!< joint velocities [rad/s]
};

//! Outcome of one control step.
enum class ControllerStatus {
  kOk = 0,            //!< torque computed; an optimizer, if any, met its tolerance
  kMaxIterations,     //!< optimizer stopped at its iteration cap: torque valid, not optimal
  kTimeLimit,         //!< optimizer stopped at its time budget: torque valid, not optimal
  kSolverFailure,     //!< optimizer failed; the controller fell back to a safe value (see docs)
  kFault,             //!< bad measurement or model failure: safe torque (zero), latched until reset()
};

//! The one spelling of each ControllerStatus: to_string, the harness report's status counts,
//! the Python enum (upper case: ControllerStatus.MAX_ITERATIONS) and the result dicts.
constexpr std::array<EnumName<ControllerStatus>, 5> enum_names(ControllerStatus) {
  return {{{"ok", ControllerStatus::kOk},
           {"max_iterations", ControllerStatus::kMaxIterations},
           {"time_limit", ControllerStatus::kTimeLimit},
           {"solver_failure", ControllerStatus::kSolverFailure},
           {"fault", ControllerStatus::kFault}}};
}

//! enum_name(status): "ok", "max_iterations", ...
const char* to_string(ControllerStatus status) noexcept;

//! Per-step information record.
struct StepInfo {
  ControllerStatus status = ControllerStatus::kOk;
  int iterations = 0;                  //!< optimizer iterations (0 without optimizer)
  //! A-priori bound on `iterations` from the problem's conditioning (fast gradient
  //! certificate, docs/controllers.md); −1: the optimizer gives none; 0 without optimizer.
  int iteration_bound = 0;
  double cost = 0.0;                   //!< optimal cost reached (0 without optimizer)
  double projected_gradient_norm = 0;  //!< first-order optimality at the returned point
  double compute_us = 0.0;             //!< wall time of the step [µs]
};

//! StepInfo's field list (field_list.hpp): Controller.step()'s info dict in Python.
template <class S, class V, result_list_for<S, StepInfo> = 0>
void visit_fields(S& s, V&& v) {
  v("status", s.status, field_doc("the step's ControllerStatus"));
  v("iterations", s.iterations, field_doc("optimizer iterations (0 without optimizer)"));
  v("iteration_bound", s.iteration_bound, field_doc("a-priori bound on iterations (-1: none; 0 without optimizer)"));
  v("cost", s.cost, field_doc("optimal cost reached (0 without optimizer)"));
  v("projected_gradient_norm", s.projected_gradient_norm, field_doc("first-order optimality at the returned point"));
  v("compute_us", s.compute_us, field_doc("wall time of the step [us]"));
}

//! The readings a controller takes for a bad measurement and faults on (PdSettings'
//! max_joint_angle and max_joint_velocity): what a fault's reason compares the measurement with.
//! Infinite for a controller without such limits.
struct PlausibilityLimits {
  double max_joint_angle = std::numeric_limits<double>::infinity();     //!< [rad]
  double max_joint_velocity = std::numeric_limits<double>::infinity();  //!< [rad/s]
};

//! A torque controller running at a fixed period. step() is the real-time path:
//! noexcept, allocation-free, lock-free, with a bounded amount of work.
class Controller {
 public:
  virtual ~Controller() = default;

  //! Computes the torque for the period starting at time t [s].
  virtual StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                        Vec4& torque) noexcept = 0;

  //! Forgets warm starts, filters and a latched fault, before a new run.
  virtual void reset() noexcept = 0;

  //! A short identifier, e.g. "pd", "exfast".
  virtual const char* name() const noexcept = 0;

  //! True while a fault is latched.
  virtual bool faulted() const noexcept = 0;

  //! The control period T_e [s] the controller was built for (its prediction, observer and
  //! parameterization assume it), or 0 for a controller with no fixed period (PD, PD +
  //! feedforward). simulate() and the real-time harness refuse a loop of another period.
  virtual double period() const noexcept { return 0.0; }

  //! The limits beyond which a measurement is a fault (for the reason simulate() gives).
  virtual PlausibilityLimits plausibility_limits() const noexcept { return {}; }
};

}  // namespace veloce
