#pragma once
//! The NMPC-PD control law of seed eq. (13), Γ = Sat(Γ_NMPC + Γ_PD [+ Γ_FF]), written once for
//! every NMPC of the library (docs/architecture.md, "One control step"). What differs between
//! them is only the subproblem and how it is solved: the parameterized problem (4 or 8 decision
//! numbers) by the fast gradient or NLopt (parameterized_nmpc_pd.hpp), the full torque sequence
//! by NLopt (classical_nmpc.hpp). The law owns the rest of the step:
//!
//!   1. fault check: a latched fault, a non-finite time, an implausible measurement;
//!   2. the measured state: forward kinematics of the encoders and the observer
//!      (nmpc_state_estimator.hpp);
//!   3. the problem prepared at the estimate, from Γ_NMPC(k−1);
//!   4. the caller's solve, which updates Γ_NMPC in place (or holds it when the solve failed);
//!   5. the PD term at the measured joints (eq. 11), the problem's feedforward, Sat (eq. 13);
//!   6. the observer's prediction under the torque applied.
//!
//! A fault gives zero torque, latched until reset() (docs/controllers.md, "Faults").

#include <cmath>

#include <veloce/clock.hpp>
#include <veloce/controller.hpp>
#include <veloce/model.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/nmpc_state_estimator.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/state_observer.hpp>

namespace veloce {

//! The parts of an NMPC controller's settings that the law itself reads.
struct NmpcPdLawSettings {
  PdSettings pd;                                //!< the PD term, its plausibility limits, the output limit
  ForwardKinematicsSettings forward_kinematics;  //!< measured pose from q
  ObserverSettings observer;                    //!< the state estimate the prediction starts from
  double period = kDefaultPeriod;               //!< T_e [s], the observer's step
  bool pd_uses_observer = true;                 //!< the PD term's q̇ from the observer, not the drive
  bool pd_term = true;                          //!< add Γ_PD; false: Γ = Sat(Γ_NMPC [+ Γ_FF])
};

//! The law around a subproblem type Problem (ParameterizedNmpcProblem, ClassicalNmpcProblem),
//! which provides prepare(), reference_now(), pd_velocity(), feedforward() and acceleration().
//! step() is noexcept and allocates nothing of its own; the solve it is given decides the rest.
template <class Problem>
class NmpcPdLaw {
 public:
  //! Throws InvalidArgument on invalid observer settings (NmpcStateEstimator).
  NmpcPdLaw(const Model& model, const NmpcPdLawSettings& settings)
      : settings_(settings), estimator_(model, settings.forward_kinematics, settings.observer, settings.period) {}
  //! Settings validated by the owner (error.hpp): the observer's are not checked again.
  NmpcPdLaw(const Model& model, const NmpcPdLawSettings& settings, Prevalidated)
      : settings_(settings),
        estimator_(model, settings.forward_kinematics, settings.observer, settings.period, Prevalidated{}) {}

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
    if (!fault) {
      const StateObserver& observer = estimator_.observer();
      const PdVelocity pd_velocity = settings_.pd_uses_observer ? PdVelocity::kFromState : PdVelocity::kMeasured;
      fault = problem.prepare(observer.pose(), observer.velocity(), measurement, reference, t, nmpc_torque_,
                              observer.disturbance(), pd_velocity) != ModelStatus::kOk;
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
    estimator_.predict(problem.acceleration(torque));
    info.compute_us = monotonic_us() - start;
    return info;
  }

  //! Forgets the torques, the fault latch and the estimator's state.
  void reset() noexcept {
    nmpc_torque_.setZero();
    pd_torque_.setZero();
    faulted_ = false;
    estimator_.reset();
  }

  bool faulted() const noexcept { return faulted_; }
  //! Γ_NMPC applied at the last step (Γ(k−1) of the next one) [N m].
  const Vec4& nmpc_torque() const noexcept { return nmpc_torque_; }
  //! Γ_PD of the last step [N m].
  const Vec4& pd_torque() const noexcept { return pd_torque_; }
  const NmpcStateEstimator& estimator() const noexcept { return estimator_; }

 private:
  NmpcPdLawSettings settings_;
  NmpcStateEstimator estimator_;
  Vec4 nmpc_torque_ = Vec4::Zero(), pd_torque_ = Vec4::Zero();
  bool faulted_ = false;
};

}  // namespace veloce
