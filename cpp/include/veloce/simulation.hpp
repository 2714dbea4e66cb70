#pragma once
//! Closed-loop simulation entirely in C++: controller + plant + reference, logged into buffers
//! allocated before the loop. The tracking metrics of seed eq. (14)–(16).

#include <limits>
#include <string>

#include <Eigen/Core>

#include <veloce/controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>
#include <veloce/run_metrics.hpp>

namespace veloce {

using LogMatrix = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
//! The log's float columns: the measured velocity, the torques and the solver's figures, whose
//! own resolution (an encoder difference, a torque command, a timer reading, a stopping
//! tolerance) is far coarser than float's 6e-8 relative step; the metrics never read them (they
//! are accumulated in double inside the loop). Half the memory of double.
using LogMatrixF = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;

//! Options of a closed-loop run.
struct SimulationOptions {
  double duration = 0.0;     //!< [s]; <= 0 runs the reference's duration
  bool reset_plant = true;   //!< start the plant at rest at the reference's initial pose
  //! Keep every log_every-th control period in the log (k = 0, N, 2N, ...), >= 1; the log is
  //! preallocated to the kept rows, so memory is bounded by duration / (period * log_every).
  int log_every = 1;
};

//! Everything a run records, one row per control period k (state at the start of the period).
struct SimulationLog {
  int steps = 0;             //!< rows filled
  int simulated_steps = 0;   //!< control periods simulated (steps * log_every, about)
  int log_every = 1;         //!< rows are the periods k = 0, log_every, 2 log_every, ...
  double period = 0.0;       //!< T_e [s]
  LogMatrix X;               //!< measured pose: forward kinematics of the encoder readings
  LogMatrix X_true;          //!< the plant's true pose
  LogMatrix X_d;             //!< desired pose
  LogMatrix q;               //!< measured joint angles (encoders)
  LogMatrix q_true;          //!< true joint angles
  LogMatrix q_d;             //!< desired joint angles
  LogMatrixF qd;             //!< measured joint velocities (float)
  LogMatrixF tau;            //!< torque commanded by the controller (float)
  LogMatrixF tau_applied;    //!< torque that reached the joints (float)
  Eigen::VectorXi iterations;
  Eigen::VectorXi iteration_bound;  //!< the solver's a-priori bound on iterations (−1: none)
  Eigen::VectorXf compute_us;  //!< the controller's own timing of its step [µs] (float)
  Eigen::VectorXf cost;        //!< the solver's cost at its solution (float)
  Eigen::VectorXi status;    //!< ControllerStatus as int
  std::string error;         //!< why the run stopped early; empty when it ran to the end
  bool tripped = false;      //!< the following-error trip (PlantOptions::following_error_limit) stopped the run
  double trip_time = std::numeric_limits<double>::quiet_NaN();  //!< t of the tripping sample [s]; NaN: none
  RunMetrics metrics;        //!< accumulated over every simulated step (run_metrics.hpp)

  //! Time of row r [s]: the period k = r log_every starts at k T_e. Derived, not stored (8 B a
  //! row); the product is formed as the loop forms it, so it is bit-identical to the loop's t.
  double time(int row) const { return static_cast<double>(static_cast<long long>(row) * log_every) * period; }
};

//! Runs the loop. Throws InvalidArgument for an invalid duration, log_every, start pose or metrics
//! settings (the saturation torque and motor constant of log.metrics); a plant failure during
//! the run ends it early with log.error set. With the plant's following_error_limit on, a
//! sample with |q_d - q_measured| past it on any joint trips the drives: the run stops there
//! (that sample is neither logged nor torqued), with tripped, trip_time and error set.
SimulationLog simulate(Controller& controller, const Reference& reference, Plant& plant,
                       const SimulationOptions& options = {}, const RunMetricsSettings& metrics = {});

//! RMSE criteria of eq. (14)–(16) over all logged samples [mm, deg, deg].
struct TrackingMetrics {
  double rmse_tra_mm = 0.0;
  double rmse_rot_deg = 0.0;
  double rmse_q_deg = 0.0;
  double max_abs_torque = 0.0;  //!< [N m]
};

//! Errors are desired − measured at the same instant (use_true_state: desired − true).
TrackingMetrics tracking_metrics(const SimulationLog& log, bool use_true_state = false);

}  // namespace veloce
