#pragma once
//! The NMPC-PD control law of seed eq. (13), Γ = Sat(Γ_NMPC + Γ_PD [+ Γ_FF]), written once for
//! every NMPC of the library (docs/architecture.md, "One control step"). What differs between
//! them is only the subproblem and how it is solved: the parameterized problem (4 or 8 decision
//! numbers) by the fast gradient or NLopt (parameterized_nmpc_pd.hpp), the full torque sequence
//! by NLopt (classical_nmpc.hpp). The law owns the rest of the step:
//!
//!   1. fault check: a latched fault, a non-finite time, an implausible measurement;
//!   2. the measured state: forward kinematics of the encoders and the observer
//!      (nmpc_state_estimator.hpp); a failed forward kinematics is a fault;
//!   3. the problem prepared at the estimate, from Γ_NMPC(k−1), on the reference the motors must
//!      track (shifted by the arms' deflection on a compliant robot, structural_compliance.hpp);
//!      a failed prepare is a fault;
//!   4. the caller's solve, which updates Γ_NMPC in place (or holds it when the solve failed);
//!   5. the PD term at the measured joints (eq. 11), the problem's feedforward, Sat (eq. 13);
//!   6. the observer's prediction under the torque applied: the one just computed, or with the
//!      observer's drive_model the one the drive delivers over the period (drive_model.hpp).
//!
//! Where the observer's settings ask for it (inertia_adaptation_hz), the rotor-inertia estimate
//! (rotor_inertia_estimate.hpp) learns after step 3 and adds its offset to the observer's: in the
//! observer's prediction of this step and in the next step's problem.
//!
//! A fault gives zero torque, latched until reset() (docs/controllers.md, "One control step",
//! item 1). Beside the law: the parts of a controller's settings it reads (law_settings), the
//! checks of those parts (law_part_error), and what a solver's outcome means for the step
//! (controller_status, solve_failed).

#include <cmath>
#include <initializer_list>
#include <string>

#include <veloce/box_solver.hpp>
#include <veloce/clock.hpp>
#include <veloce/controller.hpp>
#include <veloce/drive_model.hpp>
#include <veloce/error.hpp>
#include <veloce/model.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/nmpc_state_estimator.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/rotor_inertia_estimate.hpp>
#include <veloce/state_observer.hpp>
#include <veloce/structural_compliance.hpp>

namespace veloce {

//! The parts of an NMPC controller's settings that the law itself reads.
struct NmpcPdLawSettings {
  PdSettings pd;                                //!< the PD term, its plausibility limits, the output limit
  ForwardKinematicsSettings forward_kinematics;  //!< measured pose from q
  ObserverSettings observer;                    //!< the state estimate the prediction starts from
  double period = kDefaultPeriod;               //!< T_e [s], the observer's step
  bool pd_uses_observer = true;                 //!< the PD term's q̇ from the observer, not the drive
  bool pd_term = true;                          //!< add Γ_PD; false: Γ = Sat(Γ_NMPC [+ Γ_FF])
  //! The arm chains' first structural mode [Hz] (structural_compliance.hpp): the NMPC and the PD
  //! term track the reference shifted by the deflection it needs; 0: a rigid robot.
  double structural_mode_hz = 0.0;
};

//! The law's part of an NMPC controller's settings: every such struct (ParameterizedNmpcPdSettings,
//! ClassicalNmpcSettings) names these fields alike. pd_term: the controller's own switch, on
//! where it has none (the parameterized law always has its PD term, eq. 13).
template <class Settings>
NmpcPdLawSettings law_settings(const Settings& s, bool pd_term = true) {
  NmpcPdLawSettings law;
  law.pd = s.pd;
  law.forward_kinematics = s.forward_kinematics;
  law.observer = s.observer;
  law.period = s.period;
  law.pd_uses_observer = s.pd_uses_observer;
  law.pd_term = pd_term;
  law.structural_mode_hz = s.structural_mode_hz;
  return law;
}

//! The first error among the parts of an NMPC controller's settings, as "<part>.<error>": the
//! PD term, then the controller's own parts in their order, then the law's observer and forward
//! kinematics; then the law's own structural_mode_hz. The checks across parts (the period, ...)
//! follow in the controller's validation_error().
template <class Settings>
std::string law_part_error(const Settings& s, std::initializer_list<SettingsPart> own_parts) {
  if (std::string e = first_part_error({{"pd", s.pd.validation_error()}}); !e.empty()) return e;
  if (std::string e = first_part_error(own_parts); !e.empty()) return e;
  if (std::string e = first_part_error({{"observer", s.observer.validation_error()},
                                        {"forward_kinematics", s.forward_kinematics.validation_error()}});
      !e.empty()) {
    return e;
  }
  return structural_mode_error(s.structural_mode_hz);
}

//! The controller status of a step whose solve ended with `status`.
inline ControllerStatus controller_status(SolverStatus status) noexcept {
  switch (status) {
    case SolverStatus::kConverged:
      return ControllerStatus::kOk;
    case SolverStatus::kMaxIterations:
      return ControllerStatus::kMaxIterations;
    case SolverStatus::kTimeLimit:
      return ControllerStatus::kTimeLimit;
    case SolverStatus::kNotFinite:
    case SolverStatus::kFailure:
      return ControllerStatus::kSolverFailure;
  }
  return ControllerStatus::kSolverFailure;
}

//! True when a solve gave no torque: the solver failed (kFailure) or the prediction left the
//! model's domain (kNotFinite). The solve then holds Γ_NMPC(k−1) and restarts its warm start
//! from "hold"; every other outcome's iterate is feasible and applied.
inline bool solve_failed(SolverStatus status) noexcept {
  return status == SolverStatus::kNotFinite || status == SolverStatus::kFailure;
}

//! The law around a subproblem type Problem (ParameterizedNmpcProblem, ClassicalNmpcProblem),
//! which provides prepare(), reference_now(), pd_velocity(), feedforward(), acceleration() and
//! input_gain().
//! step() is noexcept and allocates nothing of its own; the solve it is given decides the rest.
template <class Problem>
class NmpcPdLaw {
 public:
  //! Throws InvalidArgument on invalid observer settings (NmpcStateEstimator).
  NmpcPdLaw(const Model& model, const NmpcPdLawSettings& settings)
      : settings_(settings),
        estimator_(model, settings.forward_kinematics, settings.observer, settings.period),
        compensation_(model.params(), settings.structural_mode_hz, Prevalidated{}),
        inertia_(settings.observer.inertia_adaptation_hz, settings.period, model.params().actuator_inertia),
        drive_(settings.observer.drive_delay_periods, settings.observer.drive_torque_bandwidth_hz, settings.period) {
    require_valid(structural_mode_error(settings.structural_mode_hz), "structural_mode_hz");
  }
  //! Settings validated by the owner (error.hpp): the observer's are not checked again.
  NmpcPdLaw(const Model& model, const NmpcPdLawSettings& settings, Prevalidated)
      : settings_(settings),
        estimator_(model, settings.forward_kinematics, settings.observer, settings.period, Prevalidated{}),
        compensation_(model.params(), settings.structural_mode_hz, Prevalidated{}),
        inertia_(settings.observer.inertia_adaptation_hz, settings.period, model.params().actuator_inertia),
        drive_(settings.observer.drive_delay_periods, settings.observer.drive_torque_bandwidth_hz, settings.period) {}

  //! One control step. solve(info, nmpc_torque) runs on the prepared problem: it fills the
  //! solver's part of info (status, iterations, bound, cost) and sets nmpc_torque to Γ_NMPC(k),
  //! or leaves it at Γ_NMPC(k−1) to hold it. compute_us covers the whole step.
  template <class Solve>
  StepInfo step(Problem& problem, const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque, Solve&& solve) noexcept {
    const double start = monotonic_us();
    StepInfo info;
    const PdSettings& pd = settings_.pd;
    bool fault = faulted_ || !std::isfinite(t) ||
                 !measurement_plausible(measurement, pd.max_joint_angle, pd.max_joint_velocity);
    if (!fault) fault = !estimator_.update(measurement);
    // What the motors track: the reference itself, or on a compliant robot the reference
    // shifted by the deflection its motion needs (the encoders see the motors, not the arms).
    const CompensatedReference compensated(reference, compensation_);
    const Reference& target = compensation_.enabled() ? static_cast<const Reference&>(compensated) : reference;
    if (!fault) {
      const StateObserver& observer = estimator_.observer();
      const PdVelocity pd_velocity = settings_.pd_uses_observer ? PdVelocity::kFromState : PdVelocity::kMeasured;
      const Vec4 offset = observer.disturbance() + inertia_.acceleration_offset();
      const ObserverSettings& o = settings_.observer;
      Vec4 start_pose = o.start_from_encoders ? estimator_.measured_pose() : observer.pose();
      Vec4 start_velocity = observer.velocity();
      double start_time = t;
      if (o.compensate_delay) {
        // The torque computed now acts delay periods from now: start where the robot will be
        // then, on the reference of then (the PD term's too).
        const double lead = o.drive_delay_periods * settings_.period;
        start_pose += lead * start_velocity + (0.5 * lead * lead) * last_acceleration_;
        start_velocity += lead * last_acceleration_;
        start_time += lead;
      }
      fault = problem.prepare(start_pose, start_velocity, measurement, target, start_time, nmpc_torque_, offset,
                              pd_velocity) != ModelStatus::kOk;
      if (!fault) inertia_.update(problem.input_gain(), observer.disturbance(), problem.reference_now().qd);
    }
    if (fault) {  // safe torque off, latched until reset()
      faulted_ = true;
      torque.setZero();
      info.status = ControllerStatus::kFault;
      info.compute_us = monotonic_us() - start;
      return info;
    }
    solve(info, nmpc_torque_);
    pd_torque_.setZero();
    if (settings_.pd_term) {
      const ReferenceSample& ref = problem.reference_now();
      pd_torque_ = pd_law(pd, measurement.q, problem.pd_velocity(), ref.q, ref.qd);
    }
    torque = (nmpc_torque_ + pd_torque_ + problem.feedforward()).cwiseMax(-pd.torque_limit).cwiseMin(pd.torque_limit);
    const Vec4 delivered = settings_.observer.drive_model ? drive_.advance(torque) : torque;
    last_acceleration_ = problem.acceleration(delivered) + inertia_.acceleration_offset();
    estimator_.predict(last_acceleration_);
    info.compute_us = monotonic_us() - start;
    return info;
  }

  //! Forgets the torques, the fault latch and the estimator's state.
  void reset() noexcept {
    nmpc_torque_.setZero();
    pd_torque_.setZero();
    faulted_ = false;
    estimator_.reset();
    inertia_.reset();
    drive_.reset();
    last_acceleration_.setZero();
  }

  bool faulted() const noexcept { return faulted_; }
  PlausibilityLimits plausibility_limits() const noexcept {
    return {settings_.pd.max_joint_angle, settings_.pd.max_joint_velocity};
  }
  //! Γ_NMPC applied at the last step (Γ(k−1) of the next one) [N m].
  const Vec4& nmpc_torque() const noexcept { return nmpc_torque_; }
  //! Γ_PD of the last step [N m].
  const Vec4& pd_torque() const noexcept { return pd_torque_; }
  const NmpcStateEstimator& estimator() const noexcept { return estimator_; }
  const DeflectionCompensation& compensation() const noexcept { return compensation_; }
  const RotorInertiaEstimate& inertia_estimate() const noexcept { return inertia_; }

 private:
  NmpcPdLawSettings settings_;
  NmpcStateEstimator estimator_;
  DeflectionCompensation compensation_;
  RotorInertiaEstimate inertia_;
  DriveModel drive_;
  Vec4 last_acceleration_ = Vec4::Zero();  // of the observer's last prediction (compensate_delay)
  Vec4 nmpc_torque_ = Vec4::Zero(), pd_torque_ = Vec4::Zero();
  bool faulted_ = false;
};

}  // namespace veloce
