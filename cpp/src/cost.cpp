#include <veloce/cost.hpp>

#include <cmath>
#include <sstream>

namespace veloce {

namespace {

bool weights_ok(const Vec4& w) { return w.allFinite() && (w.array() >= 0.0).all(); }

}  // namespace

std::string NmpcCostSettings::validation_error() const {
  std::ostringstream msg;
  if (horizon < 1 || horizon > kMaxHorizon) {
    msg << "horizon must lie in [1, " << kMaxHorizon << "], got " << horizon;
  } else if (prediction_step_periods < 1 || prediction_step_periods > 1000) {
    msg << "prediction_step_periods must lie in [1, 1000], got " << prediction_step_periods;
  } else if (!(std::isfinite(settling_time) && settling_time > 0.0)) {
    msg << "settling_time must be positive and finite, got " << settling_time;
  } else if (!weights_ok(pose_weight)) {
    msg << "pose_weight must be finite and >= 0";
  } else if (!(std::isfinite(terminal_weight) && terminal_weight >= 0.0)) {
    msg << "terminal_weight must be >= 0 and finite, got " << terminal_weight;
  } else if (!weights_ok(terminal_pose_weight)) {
    msg << "terminal_pose_weight must be finite and >= 0";
  } else if (!(std::isfinite(move_weight) && move_weight >= 0.0)) {
    msg << "move_weight must be >= 0 and finite, got " << move_weight;
  } else if (!weights_ok(terminal_velocity_weight)) {
    msg << "terminal_velocity_weight must be finite and >= 0";
  } else if (pose_weight.sum() + terminal_weight * (terminal_pose_weight.sum() + terminal_velocity_weight.sum()) <= 0.0) {
    msg << "the weights are all zero: the cost would not depend on the decision";
  }
  return msg.str();
}

}  // namespace veloce
