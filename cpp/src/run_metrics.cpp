#include <veloce/run_metrics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <veloce/error.hpp>

namespace veloce {

std::string RunMetricsSettings::validation_error() const {
  std::ostringstream msg;
  if (!(saturation_torque > 0.0)) {  // +inf allowed: no saturation counted
    msg << "saturation_torque must be positive, got " << saturation_torque;
  } else if (!(std::isfinite(motor_constant) && motor_constant > 0.0)) {
    msg << "motor_constant must be positive and finite, got " << motor_constant;
  }
  return msg.str();
}

RunMetricsAccumulator::RunMetricsAccumulator(double period, const RunMetricsSettings& settings)
    : period_(period), settings_(settings) {
  if (!(std::isfinite(period_) && period_ > 0.0)) throw InvalidArgument("period: must be positive and finite");
  const std::string error = settings_.validation_error();
  if (!error.empty()) throw InvalidArgument("metrics settings: " + error);
}

void RunMetricsAccumulator::add(const RunSample& s) noexcept {
  const Vec4 e = s.X_d - s.X_measured;
  const Vec4 e_true = s.X_d - s.X_true;
  const double eq2 = (s.q_d - s.q_measured).squaredNorm();
  const double eq2_true = (s.q_d - s.q_true).squaredNorm();
  sq_tra_ += e.head<3>().squaredNorm();
  sq_rot_ += e[3] * e[3];
  sq_q_ += eq2;
  const double tra2 = e_true.head<3>().squaredNorm();
  sq_tra_true_ += tra2;
  sq_rot_true_ += e_true[3] * e_true[3];
  sq_q_true_ += eq2_true;
  max_tra_ = std::max(max_tra_, std::sqrt(tra2));
  max_rot_ = std::max(max_rot_, std::abs(e_true[3]));
  max_q_ = std::max(max_q_, std::sqrt(eq2_true));
  if (s.X_reachable.allFinite()) {
    const Vec4 floor = s.X_d - s.X_reachable, above = s.X_reachable - s.X_true;
    sq_tra_floor_ += floor.head<3>().squaredNorm();
    sq_rot_floor_ += floor[3] * floor[3];
    sq_tra_above_ += above.head<3>().squaredNorm();
    sq_rot_above_ += above[3] * above[3];
    ++floor_steps_;
  }
  if (std::isfinite(s.path_error)) {
    sq_path_ += s.path_error * s.path_error;
    max_path_ = std::max(max_path_, s.path_error);
    ++path_steps_;
  }

  if (steps_ > 0) {
    const Vec4 d = s.tau - last_tau_;
    sq_dtau_ += d.squaredNorm();
    abs_dtau_ += d.cwiseAbs().sum();
  }
  last_tau_ = s.tau;
  const double peak = s.tau.cwiseAbs().maxCoeff();
  max_tau_ = std::max(max_tau_, peak);
  // Within a relative 1e-9 of the limit: a clamped output equals it up to rounding.
  if (peak >= settings_.saturation_torque * (1.0 - 1e-9)) ++saturated_steps_;

  energy_mech_ += s.tau_applied.cwiseProduct(s.qd_true).cwiseAbs().sum() * period_;
  const double km = settings_.motor_constant;
  energy_elec_ += s.tau_applied.squaredNorm() / (km * km) * period_;

  const int status = static_cast<int>(s.step.status);
  if (status >= 0 && status < kControllerStatusCount) ++status_counts_[static_cast<std::size_t>(status)];
  iterations_sum_ += s.step.iterations;
  max_iterations_ = steps_ == 0 ? s.step.iterations : std::max(max_iterations_, s.step.iterations);
  compute_sum_us_ += s.step.compute_us;
  compute_us_.add(s.step.compute_us);
  ++steps_;
}

RunMetrics RunMetricsAccumulator::result() const noexcept {
  RunMetrics m;
  m.steps = steps_;
  m.compute_p50_us = compute_us_.percentile(50.0);
  m.compute_p99_us = compute_us_.percentile(99.0);
  m.compute_p99_9_us = compute_us_.percentile(99.9);
  m.compute_max_us = compute_us_.max();  // NaN without steps, as the percentiles
  m.compute_mean_us = steps_ > 0 ? compute_sum_us_ / steps_ : compute_us_.max();
  if (steps_ == 0) return m;
  const double n = steps_;
  constexpr double kDeg = 180.0 / M_PI;
  m.duration_s = n * period_;
  m.rmse_tra_mm = 1e3 * std::sqrt(sq_tra_ / n);
  m.rmse_rot_deg = kDeg * std::sqrt(sq_rot_ / n);
  m.rmse_q_deg = kDeg * std::sqrt(sq_q_ / n);
  m.true_rmse_tra_mm = 1e3 * std::sqrt(sq_tra_true_ / n);
  m.true_rmse_rot_deg = kDeg * std::sqrt(sq_rot_true_ / n);
  m.true_rmse_q_deg = kDeg * std::sqrt(sq_q_true_ / n);
  m.max_err_tra_mm = 1e3 * max_tra_;
  m.max_err_rot_deg = kDeg * max_rot_;
  m.max_err_q_deg = kDeg * max_q_;
  const double nf = floor_steps_ > 0 ? static_cast<double>(floor_steps_) : std::numeric_limits<double>::quiet_NaN();
  m.floor_rmse_tra_mm = 1e3 * std::sqrt(sq_tra_floor_ / nf);
  m.floor_rmse_rot_deg = kDeg * std::sqrt(sq_rot_floor_ / nf);
  m.above_floor_rmse_tra_mm = 1e3 * std::sqrt(sq_tra_above_ / nf);
  m.above_floor_rmse_rot_deg = kDeg * std::sqrt(sq_rot_above_ / nf);
  const double np = path_steps_ > 0 ? static_cast<double>(path_steps_) : std::numeric_limits<double>::quiet_NaN();
  m.path_rmse_tra_mm = 1e3 * std::sqrt(sq_path_ / np);
  m.path_max_tra_mm = path_steps_ > 0 ? 1e3 * max_path_ : np;
  if (steps_ > 1) m.chatter_rms_nm = std::sqrt(sq_dtau_ / (4.0 * (n - 1.0)));
  m.torque_tv_nm_per_s = abs_dtau_ / m.duration_s;
  m.saturation_share = saturated_steps_ / n;
  m.max_abs_torque_nm = max_tau_;
  m.energy_mech_j = energy_mech_;
  m.energy_elec_j = energy_elec_;
  m.status_counts = status_counts_;
  m.mean_iterations = static_cast<double>(iterations_sum_) / n;
  m.max_iterations = max_iterations_;
  return m;
}

}  // namespace veloce
