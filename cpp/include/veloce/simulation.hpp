#pragma once
//! Closed-loop simulation entirely in C++: controller + plant + reference, logged into buffers
//! allocated before the loop. The tracking metrics of seed eq. (14)–(16).

#include <string>

#include <Eigen/Core>

#include <veloce/controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>

namespace veloce {

using LogMatrix = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;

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
  Eigen::VectorXd t;         //!< [s]
  LogMatrix X;               //!< measured pose: forward kinematics of the encoder readings
  LogMatrix X_true;          //!< the plant's true pose
  LogMatrix X_d;             //!< desired pose
  LogMatrix q;               //!< measured joint angles (encoders)
  LogMatrix q_true;          //!< true joint angles
  LogMatrix q_d;             //!< desired joint angles
  LogMatrix qd;              //!< measured joint velocities
  LogMatrix tau;             //!< torque commanded by the controller
  LogMatrix tau_applied;     //!< torque that reached the joints
  Eigen::VectorXi iterations;
  Eigen::VectorXd compute_us;
  Eigen::VectorXd cost;
  Eigen::VectorXi status;    //!< ControllerStatus as int
  std::string error;         //!< why the run stopped early; empty when it ran to the end
};

//! Runs the loop. Throws InvalidArgument for an invalid duration, log_every or start pose; a plant
//! failure during the run ends it early with log.error set.
SimulationLog simulate(Controller& controller, const Reference& reference, Plant& plant,
                       const SimulationOptions& options = {});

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
