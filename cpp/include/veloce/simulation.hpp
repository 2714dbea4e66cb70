#pragma once
//! Closed-loop simulation entirely in C++: controller + plant + reference, logged into buffers
//! allocated before the loop. The tracking metrics of seed eq. (14)–(16).

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>

#include <veloce/controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>
#include <veloce/run_metrics.hpp>
#include <veloce/time_scaling.hpp>

namespace veloce {

using LogMatrix = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
//! The log's float columns: the measured velocity, the torques and the solver's figures, whose
//! own resolution (an encoder difference, a torque command, a timer reading, a stopping
//! tolerance) is far coarser than float's 6e-8 relative step; and the tracking errors
//! (desired − measured, desired − true), whose float rounding is 6e-8 of the error itself (a
//! 1 mm error is kept to 0.06 nm), not of the pose. The metrics never read them (they are
//! accumulated in double inside the loop). Half the memory of double.
using LogMatrixF = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;
using LogStatus = Eigen::Matrix<std::int8_t, Eigen::Dynamic, 1>;

//! Options of a closed-loop run.
struct SimulationOptions {
  double duration = 0.0;     //!< [s]; <= 0 runs the reference's duration
  bool reset_plant = true;   //!< start the plant at rest at the reference's initial pose
  //! Keep every log_every-th control period in the log (k = 0, N, 2N, ...), >= 1; the log is
  //! preallocated to the kept rows, so memory is bounded by duration / (period * log_every).
  int log_every = 1;
  //! The time-scaling governor between the reference and the controller (time_scaling.hpp),
  //! built on the plant's nominal model; none when empty. With it the run covers `duration` of
  //! the reference's own (path) time: it lasts that long plus the time the governor loses, up
  //! to max_time_factor × duration.
  std::optional<TimeScalingSettings> time_scaling = std::nullopt;
};

//! Everything a run records, one row per control period k (state at the start of the period).
//! 193 B a row: the desired pose and joint angles in double; the measured and true pose and
//! joint angles as float errors against them (X = X_d − X_error, formed in double by X(),
//! is within 6e-8 |X_error| + 1 ulp of X_d of the double the loop saw); the velocity, torques,
//! timing and cost in float; the iteration counts in int32 and the status in int8.
struct SimulationLog {
  int steps = 0;             //!< rows filled
  int simulated_steps = 0;   //!< control periods simulated (steps * log_every, about)
  int log_every = 1;         //!< rows are the periods k = 0, log_every, 2 log_every, ...
  double period = 0.0;       //!< T_e [s]
  LogMatrix X_d;             //!< desired pose
  LogMatrix q_d;             //!< desired joint angles
  LogMatrixF X_error;        //!< X_d − measured pose (forward kinematics of the encoder readings), float
  LogMatrixF X_true_error;   //!< X_d − the plant's true pose, float
  LogMatrixF q_error;        //!< q_d − measured joint angles (encoders), float
  LogMatrixF q_true_error;   //!< q_d − true joint angles, float
  LogMatrixF qd;             //!< measured joint velocities (float)
  LogMatrixF tau;            //!< torque commanded by the controller (float)
  LogMatrixF tau_applied;    //!< torque that reached the joints (float)
  Eigen::VectorXi iterations;
  Eigen::VectorXi iteration_bound;  //!< the solver's a-priori bound on iterations (−1: none)
  Eigen::VectorXf compute_us;  //!< the controller's own timing of its step [µs] (float)
  Eigen::VectorXf cost;        //!< the solver's cost at its solution (float)
  LogStatus status;          //!< ControllerStatus as int8
  std::string error;         //!< why the run stopped early; empty when it ran to the end
  bool tripped = false;      //!< the following-error trip (PlantOptions::following_error_limit) stopped the run
  double trip_time = std::numeric_limits<double>::quiet_NaN();  //!< t of the tripping sample [s]; NaN: none
  //! The controller returned ControllerStatus::kFault on some step (a bad measurement or a
  //! model failure: it outputs zero torque, latched until reset, so the run went on without
  //! control). The run is not stopped (a fault is the controller's reaction, not a plant
  //! failure), but its metrics then describe an uncontrolled robot.
  bool faulted = false;
  double fault_time = std::numeric_limits<double>::quiet_NaN();  //!< t of the first fault step [s]; NaN: none
  std::string fault_reason;  //!< the first fault: when, what was measured, how many steps; empty: none
  RunMetrics metrics;        //!< accumulated over every simulated step (run_metrics.hpp)
  //! The governor's figures (enabled false without SimulationOptions::time_scaling).
  TimeScalingMetrics time_scaling;
  //! Every simulated step's StepInfo::compute_us, binned: percentiles over the whole run
  //! whatever log_every kept (LogHistogram::percentile; 10.6 kB, not per row).
  LogHistogram compute_histogram;

  //! Time of row r [s]: the period k = r log_every starts at k T_e. Derived, not stored (8 B a
  //! row); the product is formed as the loop forms it, so it is bit-identical to the loop's t.
  double time(int row) const { return static_cast<double>(static_cast<long long>(row) * log_every) * period; }

  //! The measured pose, the true pose, the measured and the true joint angles of the filled
  //! rows, desired − error in double (built on each call: steps × 32 B).
  LogMatrix X() const { return reconstructed(X_d, X_error); }
  LogMatrix X_true() const { return reconstructed(X_d, X_true_error); }
  LogMatrix q() const { return reconstructed(q_d, q_error); }
  LogMatrix q_true() const { return reconstructed(q_d, q_true_error); }

  //! desired − error of the filled rows, in double, written to out (steps × 4, row-major): the
  //! one reconstruction every reader uses (the bindings write it straight into a numpy array).
  void reconstruct(const LogMatrix& desired, const LogMatrixF& deviation, double* out) const {
    Eigen::Map<LogMatrix>(out, steps, 4) = desired.topRows(steps) - deviation.topRows(steps).cast<double>();
  }
  LogMatrix reconstructed(const LogMatrix& desired, const LogMatrixF& deviation) const {
    LogMatrix m(steps, 4);
    reconstruct(desired, deviation, m.data());
    return m;
  }
};

//! Runs the loop. Throws InvalidArgument for an invalid duration, log_every, start pose or metrics
//! settings (the saturation torque and motor constant of log.metrics); a plant failure during
//! the run ends it early with log.error set. With the plant's following_error_limit on, a
//! sample with |q_d - q_measured| past it on any joint trips the drives: the run stops there
//! (that sample is neither logged nor torqued), with tripped, trip_time and error set. A step
//! the controller reports as kFault sets faulted, fault_time and fault_reason (the first one).
SimulationLog simulate(Controller& controller, const Reference& reference, Plant& plant,
                       const SimulationOptions& options = {}, const RunMetricsSettings& metrics = {});

//! RMSE criteria of eq. (14)–(16) over all logged samples [mm, deg, deg].
struct TrackingMetrics {
  double rmse_tra_mm = 0.0;
  double rmse_rot_deg = 0.0;
  double rmse_q_deg = 0.0;
  double max_abs_torque = 0.0;  //!< [N m]
};

//! TrackingMetrics' field list (field_list.hpp): SimResult.rmse() and compare_solvers' tracking.
template <class S, class V, result_list_for<S, TrackingMetrics> = 0>
void visit_fields(S& s, V&& v) {
  v("rmse_tra_mm", s.rmse_tra_mm, field_doc("RMSE of the translation error, eq. (14) [mm]"));
  v("rmse_rot_deg", s.rmse_rot_deg, field_doc("RMSE of the rotation error, eq. (15) [deg]"));
  v("rmse_q_deg", s.rmse_q_deg, field_doc("RMSE of the joint error, eq. (16) [deg]"));
  v("max_abs_torque", s.max_abs_torque, field_doc("max |commanded torque| [N m]"));
}

//! Errors are desired − measured at the same instant (use_true_state: desired − true): the
//! log's float errors, summed in double, over its first `rows` rows (−1: every logged row).
TrackingMetrics tracking_metrics(const SimulationLog& log, bool use_true_state = false, int rows = -1);

}  // namespace veloce
