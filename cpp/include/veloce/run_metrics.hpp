#pragma once
//! The figures of merit of a closed-loop run, accumulated over every simulated step (not
//! from a thinned log): tracking errors, torque chatter, saturation and energy
//! (docs/scenarios.md, "Metrics"), and the controller's per-step figures (status, iterations,
//! computation time) over every step.

#include <array>
#include <limits>
#include <string>

#include <veloce/controller.hpp>
#include <veloce/field_list.hpp>
#include <veloce/log_histogram.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! The number of ControllerStatus values (kOk .. kFault).
constexpr int kControllerStatusCount = static_cast<int>(enum_count<ControllerStatus>());
static_assert(kControllerStatusCount == static_cast<int>(ControllerStatus::kFault) + 1,
              "enum_names(ControllerStatus) spells every value");

//! How the accumulator judges saturation and electrical energy.
struct RunMetricsSettings {
  //! The controller's output limit: a step saturates when any |commanded τ_i| reaches it
  //! (within 1e-9 relative) [N m]. Default: Table II's 8 N m; simulate() in Python takes it
  //! from the controller's settings.
  double saturation_torque = 8.0;
  //! Motor constant k_m = k_t / √R of the direct drives: copper loss τ² / k_m² [N m/√W].
  double motor_constant = 4.0;

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! Metrics of one run. Errors are desired − actual at the start of each period; translation
//! errors are Euclidean norms of (x, y, z), joint errors Euclidean norms over the 4 joints.
struct RunMetrics {
  int steps = 0;                 //!< control periods simulated
  double duration_s = 0.0;       //!< steps · T_e [s]
  // The paper's criteria, eq. (14)–(16): against the measured state (FK of the encoders).
  double rmse_tra_mm = 0.0;      //!< [mm]
  double rmse_rot_deg = 0.0;     //!< [deg]
  double rmse_q_deg = 0.0;       //!< [deg]
  // The primary criteria: against the plant's true state.
  double true_rmse_tra_mm = 0.0;   //!< [mm]
  double true_rmse_rot_deg = 0.0;  //!< [deg]
  double true_rmse_q_deg = 0.0;    //!< [deg]
  double max_err_tra_mm = 0.0;     //!< max over steps of the true translation error [mm]
  double max_err_rot_deg = 0.0;    //!< max true |α error| [deg]
  double max_err_q_deg = 0.0;      //!< max true joint error norm [deg]
  // The floor: the pose the true robot reaches with its arms exactly at q_d, X_r = FK_true(q_d).
  // X_d − X_r is its length error, which no controller on the nominal kinematics can see; X_r −
  // X_true is the error a controller can change. NaN when no sample had X_r.
  double floor_rmse_tra_mm = 0.0;        //!< RMS of X_d − X_r, translation [mm]
  double floor_rmse_rot_deg = 0.0;       //!< RMS of X_d − X_r, rotation [deg]
  double above_floor_rmse_tra_mm = 0.0;  //!< RMS of X_r − X_true, translation [mm]
  double above_floor_rmse_rot_deg = 0.0; //!< RMS of X_r − X_true, rotation [deg]
  // The path error: the true position's distance from the reference's geometric path, whatever
  // the timing (path_distance in time_scaling.hpp). NaN when no sample had it.
  double path_rmse_tra_mm = 0.0;  //!< RMS over steps [mm]
  double path_max_tra_mm = 0.0;   //!< max over steps [mm]
  // The commanded torque τ_k.
  double chatter_rms_nm = 0.0;      //!< sqrt(mean over k ≥ 1 and joints of (τ_k,i − τ_k−1,i)²) [N m]
  double torque_tv_nm_per_s = 0.0;  //!< Σ_k Σ_i |τ_k,i − τ_k−1,i| / duration [N m/s]
  double saturation_share = 0.0;    //!< share of steps with any |τ_k,i| at the saturation torque [-]
  double max_abs_torque_nm = 0.0;   //!< max |τ_k,i| commanded [N m]
  // The applied torque τ_a and the true joint velocity q̇ (held over each period).
  double energy_mech_j = 0.0;  //!< Σ_k Σ_i |τ_a,i q̇_i| T_e [J]
  double energy_elec_j = 0.0;  //!< Σ_k Σ_i τ_a,i² / k_m² T_e (copper loss) [J]
  // The controller's StepInfo, every step counted.
  std::array<int, kControllerStatusCount> status_counts{};  //!< steps per ControllerStatus (exact)
  double mean_iterations = 0.0;  //!< exact mean of StepInfo::iterations
  int max_iterations = 0;        //!< exact max of StepInfo::iterations
  double compute_mean_us = 0.0;  //!< exact mean of StepInfo::compute_us [µs] (NaN without steps)
  double compute_max_us = 0.0;   //!< exact max [µs] (NaN without steps)
  //! Nearest-rank percentiles of compute_us from a LogHistogram: within 0.481 % of the exact
  //! nearest-rank values (LogHistogram::kRelativeResolution) [µs]; NaN without steps.
  double compute_p50_us = 0.0, compute_p99_us = 0.0, compute_p99_9_us = 0.0;
};

//! RunMetrics' field list (field_list.hpp): SimResult.metrics() is its main part, every value a
//! number; SimResult.step_statistics() its "steps" section (the controller's StepInfo figures,
//! timings among them). Names are the dict keys: snake_case, the unit last.
template <class S, class V, result_list_for<S, RunMetrics> = 0>
void visit_fields(S& s, V&& v) {
  v("steps", s.steps, field_doc("control periods simulated"));
  v("duration_s", s.duration_s, field_doc("steps T_e [s]"));
  v("rmse_tra_mm", s.rmse_tra_mm, field_doc("RMSE of the measured translation error, eq. (14) [mm]"));
  v("rmse_rot_deg", s.rmse_rot_deg, field_doc("RMSE of the measured rotation error, eq. (15) [deg]"));
  v("rmse_q_deg", s.rmse_q_deg, field_doc("RMSE of the measured joint error, eq. (16) [deg]"));
  v("true_rmse_tra_mm", s.true_rmse_tra_mm, field_doc("RMSE of the true translation error [mm]"));
  v("true_rmse_rot_deg", s.true_rmse_rot_deg, field_doc("RMSE of the true rotation error [deg]"));
  v("true_rmse_q_deg", s.true_rmse_q_deg, field_doc("RMSE of the true joint error [deg]"));
  v("max_err_tra_mm", s.max_err_tra_mm, field_doc("max true translation error [mm]"));
  v("max_err_rot_deg", s.max_err_rot_deg, field_doc("max true rotation error [deg]"));
  v("max_err_q_deg", s.max_err_q_deg, field_doc("max true joint error norm [deg]"));
  v("floor_rmse_tra_mm", s.floor_rmse_tra_mm, field_doc("RMS of X_d - FK_true(q_d), translation: the length error [mm]"));
  v("floor_rmse_rot_deg", s.floor_rmse_rot_deg, field_doc("RMS of X_d - FK_true(q_d), rotation [deg]"));
  v("above_floor_rmse_tra_mm", s.above_floor_rmse_tra_mm, field_doc("RMS of FK_true(q_d) - X_true, translation [mm]"));
  v("above_floor_rmse_rot_deg", s.above_floor_rmse_rot_deg, field_doc("RMS of FK_true(q_d) - X_true, rotation [deg]"));
  v("path_rmse_tra_mm", s.path_rmse_tra_mm, field_doc("RMS distance of the true position from the geometric path [mm]"));
  v("path_max_tra_mm", s.path_max_tra_mm, field_doc("max distance from the geometric path [mm]"));
  v("chatter_rms_nm", s.chatter_rms_nm, field_doc("RMS change of the commanded torque per period [N m]"));
  v("torque_tv_nm_per_s", s.torque_tv_nm_per_s, field_doc("total variation of the commanded torque per second [N m/s]"));
  v("saturation_share", s.saturation_share, field_doc("share of steps with a joint at the saturation torque [-]"));
  v("max_abs_torque_nm", s.max_abs_torque_nm, field_doc("max |commanded torque| [N m]"));
  v("energy_mech_j", s.energy_mech_j, field_doc("integral of sum |tau_a qd| [J]"));
  v("energy_elec_j", s.energy_elec_j, field_doc("integral of sum tau_a^2 / k_m^2 (copper loss) [J]"));
  constexpr const char* steps = "steps";  // SimResult.step_statistics()
  v("status_counts", s.status_counts, field_doc("steps per ControllerStatus").in_section(steps));
  v("mean_iterations", s.mean_iterations, field_doc("exact mean of StepInfo.iterations").in_section(steps));
  v("max_iterations", s.max_iterations, field_doc("exact max of StepInfo.iterations").in_section(steps));
  v("compute_mean_us", s.compute_mean_us, field_doc("exact mean of StepInfo.compute_us [us]").in_section(steps));
  v("compute_max_us", s.compute_max_us, field_doc("exact max of StepInfo.compute_us [us]").in_section(steps));
  v("compute_p50_us", s.compute_p50_us, field_doc("nearest-rank median of compute_us, within 0.481 % [us]").in_section(steps));
  v("compute_p99_us", s.compute_p99_us, field_doc("nearest-rank 99th percentile of compute_us [us]").in_section(steps));
  v("compute_p99_9_us", s.compute_p99_9_us, field_doc("nearest-rank 99.9th percentile of compute_us [us]").in_section(steps));
}

//! What the accumulator reads at one step.
struct RunSample {
  Vec4 X_d, X_measured, X_true;  //!< desired, measured (FK of encoders) and true pose
  Vec4 q_d, q_measured, q_true;  //!< desired, encoder and true joint angles [rad]
  Vec4 qd_true;                  //!< true joint velocity [rad/s]
  Vec4 tau;                      //!< commanded torque [N m]
  Vec4 tau_applied;              //!< torque that reached the joints [N m]
  StepInfo step;                 //!< the controller's record of this step
  //! FK_true(q_d): the pose of the true robot with its arms at the joint reference (the floor's
  //! target, RunMetrics); NaN where unknown (the sample then counts for no floor figure).
  Vec4 X_reachable = Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
  //! The true position's distance from the reference's geometric path [m]; NaN where unknown.
  double path_error = std::numeric_limits<double>::quiet_NaN();
};

//! Sums the metrics step by step: add() once per control period (noexcept, allocation-free,
//! so it may sit in any loop), result() at the end.
class RunMetricsAccumulator {
 public:
  //! Throws InvalidArgument when the settings or the period are invalid.
  RunMetricsAccumulator(double period, const RunMetricsSettings& settings = RunMetricsSettings{});

  void add(const RunSample& s) noexcept;
  //! The metrics of the steps added so far (before the first: zero, the compute-time figures
  //! NaN).
  RunMetrics result() const noexcept;
  //! The computation times of the steps added so far: any percentile (LogHistogram::percentile).
  const LogHistogram& compute_histogram() const noexcept { return compute_us_; }

 private:
  double period_;
  RunMetricsSettings settings_;
  int steps_ = 0;
  double sq_tra_ = 0, sq_rot_ = 0, sq_q_ = 0;                 // measured
  double sq_tra_true_ = 0, sq_rot_true_ = 0, sq_q_true_ = 0;  // true
  double sq_tra_floor_ = 0, sq_rot_floor_ = 0, sq_tra_above_ = 0, sq_rot_above_ = 0;  // the floor (X_reachable)
  long floor_steps_ = 0;
  double sq_path_ = 0, max_path_ = 0;
  long path_steps_ = 0;
  double max_tra_ = 0, max_rot_ = 0, max_q_ = 0;
  double sq_dtau_ = 0, abs_dtau_ = 0, max_tau_ = 0;
  int saturated_steps_ = 0;
  double energy_mech_ = 0, energy_elec_ = 0;
  Vec4 last_tau_ = Vec4::Zero();
  std::array<int, kControllerStatusCount> status_counts_{};
  long long iterations_sum_ = 0;
  int max_iterations_ = 0;
  double compute_sum_us_ = 0.0;
  LogHistogram compute_us_;  // in the object: 10.6 kB, allocated with it, before any loop
};

}  // namespace veloce
