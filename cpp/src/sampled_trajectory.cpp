#include <veloce/sampled_trajectory.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <veloce/error.hpp>
#include <veloce/trajectory.hpp>  // with_joint_part

namespace veloce {

namespace {

// Points of the spline checked for reachability inside each interval.
constexpr int kChecksPerInterval = 16;

// Second derivatives M of the cubic spline through (t, y): the tridiagonal system of the
// moments, solved by the Thomas algorithm (diagonally dominant, so no pivoting is needed).
std::vector<Vec4> spline_moments(const std::vector<double>& t, const std::vector<Vec4>& y, SplineEnd end) {
  const std::size_t n = t.size();
  std::vector<double> sub(n, 0.0), diag(n, 1.0), sup(n, 0.0);
  std::vector<Vec4> rhs(n, Vec4::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    sub[i] = h0;
    diag[i] = 2.0 * (h0 + h1);
    sup[i] = h1;
    rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
  }
  if (end == SplineEnd::kRest) {  // y'(t_0) = y'(t_{n-1}) = 0
    const double h0 = t[1] - t[0], hn = t[n - 1] - t[n - 2];
    diag[0] = 2.0 * h0;
    sup[0] = h0;
    rhs[0] = 6.0 * (y[1] - y[0]) / h0;
    sub[n - 1] = hn;
    diag[n - 1] = 2.0 * hn;
    rhs[n - 1] = -6.0 * (y[n - 1] - y[n - 2]) / hn;
  }  // natural: M_0 = M_{n-1} = 0, the identity rows set above
  for (std::size_t i = 1; i < n; ++i) {
    const double w = sub[i] / diag[i - 1];
    diag[i] -= w * sup[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  std::vector<Vec4> M(n);
  M[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) M[i] = (rhs[i] - sup[i] * M[i + 1]) / diag[i];
  return M;
}

}  // namespace

SampledTrajectory::SampledTrajectory(const Model& model, std::vector<double> t, std::vector<Vec4> X, SplineEnd end)
    : model_(model), t_(std::move(t)), X_(std::move(X)), end_(end) {
  if (t_.size() < 2) throw InvalidArgument("t: need at least two samples, got " + std::to_string(t_.size()));
  if (X_.size() != t_.size()) {
    throw InvalidArgument("X: has " + std::to_string(X_.size()) + " samples but t has " + std::to_string(t_.size()));
  }
  for (std::size_t i = 0; i < t_.size(); ++i) {
    std::ostringstream msg;
    if (!std::isfinite(t_[i])) {
      msg << "t[" << i << "]: must be finite, got " << t_[i];
    } else if (i == 0 && t_[0] < 0.0) {
      msg << "t[0]: must be >= 0, got " << t_[0];
    } else if (i > 0 && !(t_[i] > t_[i - 1])) {
      msg << "t: must be strictly increasing, got t[" << i << "] = " << t_[i] << " after t[" << i - 1
          << "] = " << t_[i - 1];
    } else if (!X_[i].allFinite()) {
      msg << "X[" << i << "]: must be finite";
    }
    if (!msg.str().empty()) throw InvalidArgument(msg.str());
  }
  for (std::size_t i = 0; i < X_.size(); ++i) {
    Mat4 Jm;
    const ModelStatus s = model_.jacobian(X_[i], Jm);
    if (s != ModelStatus::kOk) throw_if_error(s, "X[" + std::to_string(i) + "]");
  }
  M_ = spline_moments(t_, X_, end_);
  // The spline between two regular samples may overshoot into an unreachable or singular pose.
  for (std::size_t i = 0; i + 1 < t_.size(); ++i) {
    for (int k = 1; k < kChecksPerInterval; ++k) {
      const double tk = t_[i] + (t_[i + 1] - t_[i]) * k / kChecksPerInterval;
      Mat4 Jm;
      const ModelStatus s = model_.jacobian(sample_cartesian(tk).X, Jm);
      if (s != ModelStatus::kOk) {
        std::ostringstream msg;
        msg << "X: the spline between samples " << i << " and " << i + 1 << " (t = " << tk << " s)";
        throw_if_error(s, msg.str());
      }
    }
  }
}

ReferenceSample SampledTrajectory::sample_cartesian(double t) const noexcept {
  ReferenceSample out;
  if (!(t >= t_.front())) {  // also catches NaN
    out.X = X_.front();
    return out;
  }
  if (t > t_.back()) {
    out.X = X_.back();
    return out;
  }
  // Interval i with t_[i] <= t < t_[i+1] (the last one for t = t_[n-1]): a binary search over
  // the knots, no allocation.
  const std::size_t last = t_.size() - 2;
  const std::size_t i = std::min(
      last, static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1);
  const double h = t_[i + 1] - t_[i];
  const double a = t_[i + 1] - t, b = t - t_[i];
  const Vec4& M0 = M_[i];
  const Vec4& M1 = M_[i + 1];
  const Vec4 c0 = X_[i] / h - M0 * (h / 6.0);
  const Vec4 c1 = X_[i + 1] / h - M1 * (h / 6.0);
  out.X = M0 * (a * a * a / (6.0 * h)) + M1 * (b * b * b / (6.0 * h)) + c0 * a + c1 * b;
  out.Xd = M1 * (b * b / (2.0 * h)) - M0 * (a * a / (2.0 * h)) + c1 - c0;
  out.Xdd = M0 * (a / h) + M1 * (b / h);
  return out;
}

ReferenceSample SampledTrajectory::sample(double t) const noexcept {
  // The samples and the spline between them (16 points an interval) were checked at construction.
  return with_joint_part(model_, sample_cartesian(t));
}

ReferenceSample SampledTrajectory::sample_without_qdd(double t) const noexcept {
  return with_joint_part(model_, sample_cartesian(t), false);
}

}  // namespace veloce
