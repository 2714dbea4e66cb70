#include <veloce/classical_nmpc_problem.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <unsupported/Eigen/AutoDiff>

#include <veloce/error.hpp>

namespace veloce {

namespace {

// 12 directions: the state (X, V) of the step and its NMPC torque Γ.
using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 12, 1>>;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::string TorqueSequenceSettings::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(torque_limit) && torque_limit > 0.0)) {
    msg << "torque_limit must be positive and finite, got " << torque_limit;
  } else if (!(rate_limit > 0.0)) {
    msg << "rate_limit must be positive (inf: none), got " << rate_limit;
  } else if (!(move_scale.allFinite() && (move_scale.array() > 0.0).all())) {
    msg << "move_scale must be positive and finite";
  }
  return msg.str();
}

ClassicalNmpcProblem::ClassicalNmpcProblem(const Model& model, const NmpcCostSettings& cost,
                                           const TorqueSequenceSettings& sequence, const PdSettings& pd, double period)
    : ClassicalNmpcProblem(model, (require_valid(cost.validation_error(), "nmpc cost"), cost),
                           (require_valid(sequence.validation_error(), "torque sequence"), sequence),
                           (require_valid(pd.validation_error(), "pd settings"), pd),
                           (require_valid(std::isfinite(period) && period > 0.0 ? std::string()
                                                                               : "period must be positive and finite",
                                          "classical nmpc"),
                            period),
                           Prevalidated{}) {}

ClassicalNmpcProblem::ClassicalNmpcProblem(const Model& model, const NmpcCostSettings& cost,
                                           const TorqueSequenceSettings& sequence, const PdSettings& pd, double period,
                                           Prevalidated)
    : model_(model), cost_(cost), sequence_(sequence), pd_(pd) {
  n_ = cost_.horizon;
  h_ = cost_.prediction_step_periods * period;
  torque_limit_ = sequence_.torque_limit;
  decay_ = detail::filter_decay(cost_, h_);
}

int ClassicalNmpcProblem::constraint_count() const noexcept {
  return std::isfinite(sequence_.rate_limit) ? 8 * (n_ - 1) : 0;
}

ModelStatus ClassicalNmpcProblem::prepare(const Vec4& X, const Vec4& Xd, const Measurement& measurement,
                                          const Reference& reference, double t, const Vec4& last_torque,
                                          const Vec4& acceleration_offset, PdVelocity pd_velocity) noexcept {
  ModelStatus s = detail::prepare_state(model_.constants(), X, Xd, measurement, last_torque, acceleration_offset,
                                        pd_velocity == PdVelocity::kFromState, state_);
  if (s != ModelStatus::kOk) return s;
  // No feedforward: the classical NMPC optimizes the whole torque (ClassicalNmpcSettings).
  s = detail::sample_targets(cost_, h_, decay_, X, Xd, reference, t, nullptr, targets_);
  if (s != ModelStatus::kOk) return s;
  detail::step0_torque(cost_, pd_, measurement, targets_, false, state_);
  rho_ = move_suppression_scale(cost_, h_, state_.B, sequence_.move_scale);
  return ModelStatus::kOk;
}

void ClassicalNmpcProblem::bounds(SequenceVector& lower, SequenceVector& upper) const noexcept {
  // Without a rate limit, lo = −inf and hi = inf leave the unit box as it is.
  Vec4 lo, hi;
  for (int j = 0; j < 4; ++j) {
    lo[j] = (state_.last[j] - sequence_.rate_limit) / torque_limit_;
    hi[j] = (state_.last[j] + sequence_.rate_limit) / torque_limit_;
  }
  detail::first_move_box(dimension(), lo, hi, lower, upper);
}

void ClassicalNmpcProblem::constraints(const double* u, double* c, double* jacobian) noexcept {
  const int m = constraint_count();
  if (m == 0) return;
  const int d = dimension();
  const double r = sequence_.rate_limit * cost_.prediction_step_periods / torque_limit_;
  if (jacobian != nullptr) std::fill(jacobian, jacobian + static_cast<long>(m) * d, 0.0);
  int row = 0;
  for (int i = 1; i < n_; ++i) {
    for (int j = 0; j < 4; ++j) {
      const int now = 4 * i + j, before = 4 * (i - 1) + j;
      const double move = u[now] - u[before];
      c[row] = move - r;
      c[row + 1] = -move - r;
      if (jacobian != nullptr) {
        jacobian[static_cast<long>(row) * d + now] = 1.0;
        jacobian[static_cast<long>(row) * d + before] = -1.0;
        jacobian[static_cast<long>(row + 1) * d + now] = -1.0;
        jacobian[static_cast<long>(row + 1) * d + before] = 1.0;
      }
      row += 2;
    }
  }
}

double ClassicalNmpcProblem::cost_scale() const noexcept {
  // Open loop with the input matrix of the measured state: ∂X(j)/∂Γ(0) = h² (j − ½) B,
  // ∂V(N)/∂Γ(0) = h B. Γ(0) has the largest such curvature; each Γ(i) enters two moves.
  const double h2 = h_ * h_, h4 = h2 * h2;
  const Vec4& W = cost_.pose_weight;
  const double lam = cost_.terminal_weight;
  Vec4 w = Vec4::Zero();
  for (int j = 1; j <= n_; ++j) w += (h4 * (j - 0.5) * (j - 0.5)) * W;
  w += (lam * h4 * (n_ - 0.5) * (n_ - 0.5)) * cost_.terminal_pose_weight + (lam * h2) * cost_.terminal_velocity_weight;
  double largest = 0.0;
  for (int j = 0; j < 4; ++j) {
    const double move = (n_ > 1 ? 4.0 : 2.0) * rho_ / (sequence_.move_scale[j] * sequence_.move_scale[j]);
    largest = std::max(largest, 2.0 * w.dot(state_.B.col(j).cwiseAbs2()) + move);
  }
  largest *= torque_limit_ * torque_limit_;
  return (std::isfinite(largest) && largest > 0.0) ? 1.0 / largest : 1.0;
}

double ClassicalNmpcProblem::evaluate(const SequenceVector& u, SequenceVector& gradient) noexcept {
  gradient.resize(dimension());
  if (u.size() != dimension()) return kNan;
  return evaluate_impl(u.data(), gradient.data());
}

double ClassicalNmpcProblem::cost(const SequenceVector& u) noexcept {
  if (u.size() != dimension()) return kNan;
  return evaluate_impl(u.data(), nullptr);
}

double ClassicalNmpcProblem::evaluate(const double* u, double* gradient) noexcept {
  return evaluate_impl(u, gradient);
}

double ClassicalNmpcProblem::evaluate_impl(const double* u, double* gradient) noexcept {
  const int n = n_;
  const double h = h_, half_h2 = 0.5 * h_ * h_;
  const double G = torque_limit_, lim_total = pd_.torque_limit;
  const ModelConstants& mc = model_.constants();
  const bool pd_pred = cost_.pd_in_prediction;

  // --- Step 0, from the measured state: affine in u(0). ---
  Vec4 tau;
  for (int j = 0; j < 4; ++j) {
    const double total = G * u[j] + state_.added_torque[j];
    tau[j] = std::clamp(total, -lim_total, lim_total);
    active0_[j] = std::abs(total) < lim_total ? 1.0 : 0.0;
  }
  detail::first_step(state_, h, tau, X_[1], V_[1]);  // displacements from X(k), as the targets

  // --- Steps 1..N−1: the model; with the gradient, each step's Jacobian by forward-mode AD. ---
  for (int i = 1; i < n; ++i) {
    const Vec4& ref_q = targets_.ref_q[i];
    const Vec4& ref_qd = targets_.ref_qd[i];
    if (gradient == nullptr) {
      Vec4 X = X_[i], V = V_[i];
      Vec4 gamma;
      for (int j = 0; j < 4; ++j) gamma[j] = G * u[4 * i + j];
      if (detail::predict_step<double>(mc, pd_, pd_pred, ref_q, ref_qd, state_.offset, h, state_.X, gamma, X, V) !=
          ModelStatus::kOk) {
        return kNan;
      }
      X_[i + 1] = X;
      V_[i + 1] = V;
    } else {
      Vec4T<Ad> X, V, gamma;
      for (int r = 0; r < 4; ++r) {
        X[r] = Ad(X_[i][r], 12, r);
        V[r] = Ad(V_[i][r], 12, 4 + r);
        gamma[r] = Ad(G * u[4 * i + r], 12, 8 + r);
      }
      if (detail::predict_step<Ad>(mc, pd_, pd_pred, ref_q, ref_qd, state_.offset, h, state_.X, gamma, X, V) !=
          ModelStatus::kOk) {
        return kNan;
      }
      Jacobian& J = jacobian_[i];
      for (int r = 0; r < 4; ++r) {
        X_[i + 1][r] = X[r].value();
        V_[i + 1][r] = V[r].value();
        J.row(r) = X[r].derivatives().transpose();
        J.row(4 + r) = V[r].derivatives().transpose();
      }
    }
  }

  // --- Cost: stage terms at i = 1..N, terminal terms at N, move suppression. ---
  const StageWeights final_stage = stage_weights(cost_, n, n);
  const Vec4 WN = final_stage.pose_total(), WV = final_stage.velocity;
  double J = 0.0;
  for (int i = 1; i <= n; ++i) {
    const Vec4 r = X_[i] - targets_.pose[i];
    J += (stage_weights(cost_, i, n).pose_total().array() * r.array().square()).sum();
  }
  const Vec4 rV = V_[n] - targets_.velocity;
  J += (WV.array() * rV.array().square()).sum();
  const Vec4& delta = sequence_.move_scale;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double before = i == 0 ? state_.last[j] : G * u[4 * (i - 1) + j];
      const double move = (G * u[4 * i + j] - before) / delta[j];
      J += rho_ * move * move;
    }
  }
  if (!std::isfinite(J)) return kNan;
  if (gradient == nullptr) return J;

  // --- Adjoint: μ(i) = ∂J/∂(X(i), V(i)) through the rest of the horizon. ---
  Eigen::Matrix<double, 8, 1> mu;
  mu.head<4>() = 2.0 * WN.cwiseProduct(X_[n] - targets_.pose[n]);
  mu.tail<4>() = 2.0 * WV.cwiseProduct(rV);
  for (int i = n - 1; i >= 1; --i) {
    const Jacobian& Jac = jacobian_[i];
    const Vec4 dgamma = Jac.rightCols<4>().transpose() * mu;  // ∂J/∂Γ(i) [1/(N m)]
    for (int j = 0; j < 4; ++j) gradient[4 * i + j] = G * dgamma[j];
    Eigen::Matrix<double, 8, 1> next = Jac.leftCols<8>().transpose() * mu;
    next.head<4>() += 2.0 * stage_weights(cost_, i, n).pose_total().cwiseProduct(X_[i] - targets_.pose[i]);
    mu = next;
  }
  // Step 0: ∂(X(1), V(1))/∂Γ(0) = (½h², h) B0 diag(active).
  const Vec4 force = half_h2 * mu.head<4>() + h * mu.tail<4>();
  const Vec4 dgamma0 = (state_.B.transpose() * force).cwiseProduct(active0_);
  for (int j = 0; j < 4; ++j) gradient[j] = G * dgamma0[j];
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double before = i == 0 ? state_.last[j] : G * u[4 * (i - 1) + j];
      const double dmove = 2.0 * rho_ * (G * u[4 * i + j] - before) / (delta[j] * delta[j]);  // ∂/∂Γ(i)
      gradient[4 * i + j] += G * dmove;
      if (i > 0) gradient[4 * (i - 1) + j] -= G * dmove;
    }
  }
  return J;
}

}  // namespace veloce
