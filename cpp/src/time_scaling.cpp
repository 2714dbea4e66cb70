#include <veloce/time_scaling.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <veloce/clock.hpp>
#include <veloce/error.hpp>

namespace veloce {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The braking curve's values this close to 1 are 1: the plan's LP rounds, and a path the
// torque allows at full speed must be left exactly as it is (bit-identical).
constexpr double kFullSpeedSnap = 1e-9;

// The range [lo, hi] of s̈ that keeps a s̈ + b x + c within ±limit on every joint at ṡ² = x;
// lo > hi when no s̈ does.
void acceleration_range(const TimeScaling::PathPoint& p, double x, double limit, double& lo, double& hi) noexcept {
  lo = -kInf;
  hi = kInf;
  for (int j = 0; j < 4; ++j) {
    const double rest = p.b[j] * x + p.c[j];
    const double a = p.a[j];
    if (std::abs(a) < 1e-12) {  // the path rests here: s̈ moves nothing, the torque is b x + c
      if (std::abs(rest) > limit) {
        lo = kInf;
        hi = -kInf;
        return;
      }
      continue;
    }
    const double u1 = (-limit - rest) / a, u2 = (limit - rest) / a;
    lo = std::max(lo, std::min(u1, u2));
    hi = std::min(hi, std::max(u1, u2));
  }
}

// The half-plane α x + β u ≤ γ in the plane of (x = ṡ², u = s̈).
struct HalfPlane {
  double alpha, beta, gamma;
};

// The largest x in [0, 1] with some u such that the torque stays within ±limit at the point,
// the next grid point (δ of path time on) is reached with 0 ≤ x + 2 δ u ≤ next_max, and
// |u| ≤ u_max: the backward step of the controllable set. −1 when there is none. A two-variable
// LP of at most 22 constraints, solved by its vertices (outside the real-time path).
double max_controllable(const TimeScaling::PathPoint& p, const TimeScaling::PathPoint& next, double limit,
                        double next_max, double delta, double u_max) {
  std::array<HalfPlane, 22> h{};
  int n = 0;
  for (int j = 0; j < 4; ++j) {
    h[n++] = {p.b[j], p.a[j], limit - p.c[j]};
    h[n++] = {-p.b[j], -p.a[j], limit + p.c[j]};
    // The same s̈ at the next point, reached with ṡ² = x + 2 δ s̈ (the first-order
    // interpolation of Pham and Pham): the limit holds across the grid step, not only at its start.
    const double alpha = next.b[j], beta = next.a[j] + 2.0 * delta * next.b[j];
    h[n++] = {alpha, beta, limit - next.c[j]};
    h[n++] = {-alpha, -beta, limit + next.c[j]};
  }
  h[n++] = {1.0, 0.0, 1.0};
  h[n++] = {-1.0, 0.0, 0.0};
  h[n++] = {1.0, 2.0 * delta, next_max};
  h[n++] = {-1.0, -2.0 * delta, 0.0};
  if (std::isfinite(u_max)) {
    h[n++] = {0.0, 1.0, u_max};
    h[n++] = {0.0, -1.0, u_max};
  }
  double best = -1.0;
  for (int i = 0; i < n; ++i) {
    for (int k = i + 1; k < n; ++k) {
      const double det = h[i].alpha * h[k].beta - h[k].alpha * h[i].beta;
      const double scale = (std::abs(h[i].alpha) + std::abs(h[i].beta)) * (std::abs(h[k].alpha) + std::abs(h[k].beta));
      if (!(std::abs(det) > 1e-14 * scale)) continue;  // parallel
      const double x = (h[i].gamma * h[k].beta - h[k].gamma * h[i].beta) / det;
      const double u = (h[i].alpha * h[k].gamma - h[k].alpha * h[i].gamma) / det;
      if (!(x > best)) continue;
      bool inside = true;
      for (int m = 0; m < n && inside; ++m) {
        const double tol = 1e-9 * (1.0 + std::abs(h[m].gamma) + std::abs(h[m].alpha * x) + std::abs(h[m].beta * u));
        inside = h[m].alpha * x + h[m].beta * u <= h[m].gamma + tol;
      }
      if (inside) best = x;
    }
  }
  if (best < 0.0) return best < -0.5 ? -1.0 : 0.0;  // a vertex at x = −tol is x = 0
  return best > 1.0 - kFullSpeedSnap ? 1.0 : best;
}

// The braking curve of the grid (max ṡ² per point, −1 where none) under `limit` and u_max,
// backwards from the path's end (which may be reached at any ṡ ≤ 1 the torque allows there).
// Where a point admits no state, the one before it must stop there (a hold).
std::vector<double> controllable_set(const std::vector<TimeScaling::PathPoint>& points, double delta, double limit,
                                     double u_max) {
  const std::size_t n = points.size();
  std::vector<double> x(n, -1.0);
  x[n - 1] = max_controllable(points[n - 1], points[n - 1], limit, 1.0, delta, u_max);
  for (std::size_t i = n - 1; i-- > 0;) {
    if (x[i + 1] < 0.0) {  // no way past the next point: stop here, if the torque holds the robot at rest
      double lo, hi;
      acceleration_range(points[i], 0.0, limit, lo, hi);
      x[i] = lo <= hi ? 0.0 : -1.0;
    } else {
      x[i] = max_controllable(points[i], points[i + 1], limit, x[i + 1], delta, u_max);
    }
  }
  return x;
}

// The first grid index from which the path cannot be passed (its braking curve is 0 there and
// the next point has no state), or n when the whole path can be followed.
std::size_t first_hold(const std::vector<double>& x) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < 0.0) return i == 0 ? 0 : i - 1;
  }
  return x.size();
}

// The greedy forward pass under the braking curve: from ṡ = min(1, curve) at the start, the
// largest s̈ the torque allows at this point and the next, capped by the curve at the next one; ṡ² is linear in s over a
// grid step, so the step lasts 2δ / (ṡ_i + ṡ_i+1). The time at each grid point; +inf from where
// it stops (a hold).
std::vector<double> forward_times(const std::vector<TimeScaling::PathPoint>& points, const std::vector<double>& curve,
                                  double delta, double limit, double u_max) {
  std::vector<double> times(points.size(), kInf);
  const std::size_t hold = first_hold(curve);
  double x = std::min(1.0, std::max(0.0, curve[0]));
  times[0] = 0.0;
  for (std::size_t i = 0; i + 1 < points.size() && i + 1 < hold; ++i) {
    double lo, hi, lo_next, hi_next;
    acceleration_range(points[i], x, limit, lo, hi);
    // The same s̈ within the limit at the next point too, reached with ṡ² = x + 2 δ s̈: the
    // backward pass's constraint (without it the profile passed the limit at the far end of
    // a step, up to 9 N m of 8, and came out 0.05 % shorter than the exact scheme's).
    TimeScaling::PathPoint reached = points[i + 1];
    reached.a += 2.0 * delta * reached.b;
    acceleration_range(reached, x, limit, lo_next, hi_next);
    const double u = std::min({hi, hi_next, u_max});
    const double x_next = std::clamp(x + 2.0 * delta * u, 0.0, curve[i + 1]);
    const double speeds = std::sqrt(x) + std::sqrt(x_next);
    if (!(speeds > 0.0)) break;
    times[i + 1] = times[i] + 2.0 * delta / speeds;
    x = x_next;
  }
  return times;
}

// Over dt from ṡ with constant s̈ = u, ṡ kept in [0, 1]: the path time covered, and ṡ, s̈ at
// the end (s̈ = 0 once a bound is reached).
void integrate(double dt, double s_dot, double u, double& ds, double& s_dot_end, double& u_end) noexcept {
  u_end = u;
  if (u == 0.0) {
    ds = s_dot * dt;
    s_dot_end = s_dot;
    return;
  }
  s_dot_end = s_dot + u * dt;
  if (dt > 0.0 && u > 0.0 && s_dot_end > 1.0) {
    const double t1 = (1.0 - s_dot) / u;
    ds = s_dot * t1 + 0.5 * u * t1 * t1 + (dt - t1);
    s_dot_end = 1.0;
    u_end = 0.0;
  } else if (dt > 0.0 && u < 0.0 && s_dot_end < 0.0) {
    const double t1 = s_dot / -u;
    ds = s_dot * t1 + 0.5 * u * t1 * t1;
    s_dot_end = 0.0;
    u_end = 0.0;
  } else {
    ds = s_dot * dt + 0.5 * u * dt * dt;
    s_dot_end = std::clamp(s_dot_end, 0.0, 1.0);
  }
}

}  // namespace

const char* to_string(TimeScalingStatus status) noexcept { return enum_name(status); }

std::string TimeScalingSettings::validation_error() const {
  std::ostringstream msg;
  if (!(margin >= 0.0 && margin < 1.0)) {
    msg << "margin must be in [0, 1), got " << margin;
  } else if (!(std::isfinite(torque_limit) && torque_limit > 0.0)) {
    msg << "torque_limit must be positive and finite, got " << torque_limit;
  } else if (!(std::isfinite(grid_step) && grid_step >= 1e-5 && grid_step <= 0.1)) {
    msg << "grid_step must be in [1e-5, 0.1] s, got " << grid_step;
  } else if (!(max_path_acceleration > 0.0)) {  // +inf allowed: the torque alone bounds s̈
    msg << "max_path_acceleration must be positive, got " << max_path_acceleration;
  } else if (!(std::isfinite(max_time_factor) && max_time_factor >= 1.0 && max_time_factor <= 100.0)) {
    msg << "max_time_factor must be in [1, 100], got " << max_time_factor;
  }
  return msg.str();
}

TimeScaling::TimeScaling(const Reference& path, const Model& model, double period, const TimeScalingSettings& settings)
    : path_(&path), settings_(validated(settings, "time_scaling")), period_(period) {
  if (!(std::isfinite(period) && period > 0.0)) {
    throw InvalidArgument("period: must be positive and finite, got " + std::to_string(period));
  }
  const double duration = path.duration();
  if (!(std::isfinite(duration) && duration > 0.0)) {
    throw InvalidArgument("reference: a path of no duration cannot be time-scaled (duration " + std::to_string(duration) + " s)");
  }
  const long intervals = std::max(1L, std::lround(std::ceil(duration / settings_.grid_step)));
  if (intervals > 10'000'000) {
    throw InvalidArgument("time_scaling.grid_step: gives more than 1e7 grid points on a path of " + std::to_string(duration) + " s");
  }
  step_ = duration / static_cast<double>(intervals);
  points_.resize(static_cast<std::size_t>(intervals) + 1);
  for (long i = 0; i <= intervals; ++i) {
    const double s = static_cast<double>(i) * step_;
    const ReferenceSample n = path.sample_cartesian(s);
    Vec4 c, a, ab;
    const bool ok = model.inverse_dynamics(n.X, Vec4::Zero(), Vec4::Zero(), c) == ModelStatus::kOk &&
                    model.inverse_dynamics(n.X, Vec4::Zero(), n.Xd, a) == ModelStatus::kOk &&
                    model.inverse_dynamics(n.X, n.Xd, n.Xdd, ab) == ModelStatus::kOk;
    if (!ok) {
      std::ostringstream msg;
      msg << "reference: the model cannot evaluate the inverse dynamics at path time " << s << " s";
      throw InvalidArgument(msg.str());
    }
    PathPoint& p = points_[static_cast<std::size_t>(i)];
    p.c = c;
    p.a = a - c;   // M X'
    p.b = ab - c;  // M X'' + N(X, X') X'
  }
  const double limit = (1.0 - settings_.margin) * settings_.torque_limit;
  controllable_ = controllable_set(points_, step_, limit, settings_.max_path_acceleration);
  const std::size_t hold = first_hold(controllable_);
  if (hold < points_.size()) {
    hold_at_ = static_cast<double>(hold) * step_;
    for (std::size_t i = hold; i < controllable_.size(); ++i) controllable_[i] = 0.0;
  }
  planned_time_ = forward_times(points_, controllable_, step_, limit, settings_.max_path_acceleration);
  optimal_time_ = forward_times(points_, controllable_set(points_, step_, settings_.torque_limit, kInf), step_,
                                settings_.torque_limit, kInf);
  planned_duration_ = planned_time_.back();
  time_optimal_duration_ = optimal_time_.back();
  reset();
}

void TimeScaling::reset() noexcept {
  started_ = false;
  t_ = 0.0;
  lag_ = 0.0;
  s_dot_ = 1.0;
  s_ddot_ = 0.0;
}

TimeScaling::PathPoint TimeScaling::point_at(double s) const noexcept {
  const double last = static_cast<double>(points_.size() - 1);
  const double g = std::clamp(s / step_, 0.0, last);
  const std::size_t i = std::min(static_cast<std::size_t>(g), points_.size() - 2);  // two points at least
  const double w = g - static_cast<double>(i);
  const PathPoint& p0 = points_[i];
  const PathPoint& p1 = points_[i + 1];
  return {p0.a + w * (p1.a - p0.a), p0.b + w * (p1.b - p0.b), p0.c + w * (p1.c - p0.c)};
}

double TimeScaling::braking_curve(double s) const noexcept {
  if (s >= hold_at_) return 0.0;
  const double last = static_cast<double>(controllable_.size() - 1);
  const double g = std::clamp(s / step_, 0.0, last);
  const std::size_t i = std::min(static_cast<std::size_t>(g), controllable_.size() - 2);
  const double w = g - static_cast<double>(i);
  // x_i + w (x_i+1 − x_i), not (1 − w) x_i + w x_i+1: exactly 1 between two points at 1.
  return controllable_[i] + w * (controllable_[i + 1] - controllable_[i]);
}

namespace {
// A cumulative time of the grid at path time s, linear between its points.
double time_on_grid(const std::vector<double>& times, double step, double s) noexcept {
  const double g = std::clamp(s / step, 0.0, static_cast<double>(times.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(g), times.size() - 2);
  const double w = g - static_cast<double>(i);
  if (w <= 0.0) return times[i];
  if (w >= 1.0 || !std::isfinite(times[i + 1])) return times[i + 1];  // inf past a hold, not inf − inf
  return times[i] + w * (times[i + 1] - times[i]);
}
}  // namespace

double TimeScaling::planned_time(double s) const noexcept { return time_on_grid(planned_time_, step_, s); }
double TimeScaling::time_optimal_time(double s) const noexcept { return time_on_grid(optimal_time_, step_, s); }

double TimeScaling::max_path_speed(double s) const noexcept { return std::sqrt(std::max(0.0, braking_curve(s))); }

Vec4 TimeScaling::nominal_torque(double s, double s_dot, double s_ddot) const noexcept {
  const PathPoint p = point_at(s);
  return p.a * s_ddot + p.b * (s_dot * s_dot) + p.c;
}

TimeScalingStep TimeScaling::advance(double t) noexcept {
  const double start_us = monotonic_us();
  if (!started_) {
    started_ = true;
    t_ = t;
    lag_ = t;  // the run starts the path at s = 0
  } else {
    double ds, s_dot, u;
    const double dt = t - t_;
    integrate(dt, s_dot_, s_ddot_, ds, s_dot, u);
    if (s_dot_ != 1.0 || s_ddot_ != 0.0) lag_ += dt - ds;  // ṡ = 1: no time lost, bit for bit
    t_ = t;
    s_dot_ = s_dot;
  }
  TimeScalingStep step;
  const double s = t_ - lag_;
  step.s = s;
  if (s >= path_->duration()) {  // done: the path's final sample holds at any speed
    s_dot_ = 1.0;
    s_ddot_ = 0.0;
  } else {
    const double limit = (1.0 - settings_.margin) * settings_.torque_limit;
    double lo, hi;
    acceleration_range(point_at(s), s_dot_ * s_dot_, limit, lo, hi);
    const double braking = (std::sqrt(std::max(0.0, braking_curve(s + s_dot_ * period_))) - s_dot_) / period_;
    const double cap = std::min({settings_.max_path_acceleration, (1.0 - s_dot_) / period_, braking});
    double u;
    if (lo <= hi) {
      u = std::min(hi, cap);
      step.status = u < lo ? TimeScalingStatus::kSaturated : TimeScalingStatus::kScaled;
    } else {
      // Above what the torque allows at any s̈ (the braking curve is linear between grid
      // points, the limit is not): the s̈ of least overshoot, not a joint's extreme.
      // Where the path rests on a violated joint (lo = +inf, hi = −inf) only a lower speed helps.
      const double least = std::isfinite(lo + hi) ? 0.5 * (lo + hi) : -settings_.max_path_acceleration;
      u = std::min(least, cap);
      step.status = TimeScalingStatus::kSaturated;
    }
    u = std::max(u, -s_dot_ / period_);  // ṡ ≥ 0: the path is never run backwards
    if (s_dot_ == 1.0 && u >= 0.0) {
      u = 0.0;
      step.status = TimeScalingStatus::kNominal;
    }
    // Within a grid step of a point it cannot pass, the governor creeps to a stop: it holds.
    if (s + s_dot_ * period_ >= hold_at_ - step_) step.status = TimeScalingStatus::kHolding;
    s_ddot_ = u;
  }
  step.s_dot = s_dot_;
  step.s_ddot = s_ddot_;
  step.compute_us = monotonic_us() - start_us;
  return step;
}

void TimeScaling::scaled_time(double t, double& s, double& s_dot, double& s_ddot) const noexcept {
  double ds;
  const double dt = t - t_;
  integrate(dt, s_dot_, s_ddot_, ds, s_dot, s_ddot);
  // s = t − lag(t): at ṡ = 1, s̈ = 0 the time lost is unchanged (dt − ds = 0 exactly), so s is
  // t − lag bit for bit (t_ − lag_ + ds would round differently).
  s = t - (lag_ + (dt - ds));
}

double TimeScaling::path_time_at(double t) const noexcept {
  if (!started_) return t;
  double s, s_dot, s_ddot;
  scaled_time(t, s, s_dot, s_ddot);
  return s;
}

ReferenceSample TimeScaling::scaled(const ReferenceSample& n, double s_dot, double s_ddot, bool acceleration) const noexcept {
  ReferenceSample r = n;
  const double s_dot_sq = s_dot * s_dot;
  r.Xd = n.Xd * s_dot;
  r.Xdd = n.Xdd * s_dot_sq + n.Xd * s_ddot;
  r.qd = n.qd * s_dot;
  r.qdd = acceleration ? Vec4(n.qdd * s_dot_sq + n.qd * s_ddot) : Vec4(n.qdd);
  return r;
}

ReferenceSample TimeScaling::governed(double t, Sampler sampler, bool acceleration) const noexcept {
  if (!started_) return (path_->*sampler)(t);
  double s, s_dot, s_ddot;
  scaled_time(t, s, s_dot, s_ddot);
  if (s_dot == 1.0 && s_ddot == 0.0) return (path_->*sampler)(s);
  return scaled((path_->*sampler)(s), s_dot, s_ddot, acceleration);
}

ReferenceSample TimeScaling::sample(double t) const noexcept { return governed(t, &Reference::sample, true); }

ReferenceSample TimeScaling::sample_cartesian(double t) const noexcept {
  return governed(t, &Reference::sample_cartesian, true);
}

ReferenceSample TimeScaling::sample_without_qdd(double t) const noexcept {
  return governed(t, &Reference::sample_without_qdd, false);
}

void TimeScalingAccumulator::add(const TimeScalingStep& step) noexcept {
  ++steps_;
  slowed_ += step.s_dot < 1.0;
  saturated_ += step.status == TimeScalingStatus::kSaturated;
  holding_ += step.status == TimeScalingStatus::kHolding;
  min_speed_ = std::min(min_speed_, step.s_dot);
  max_us_ = std::max(max_us_, step.compute_us);
  compute_us_.add(step.compute_us);
}

TimeScalingMetrics TimeScalingAccumulator::result() const noexcept {
  TimeScalingMetrics m;
  m.enabled = true;
  const double n = static_cast<double>(std::max(1L, steps_));
  m.min_path_speed = min_speed_;
  m.slowed_share = static_cast<double>(slowed_) / n;
  m.saturated_share = static_cast<double>(saturated_) / n;
  m.holding_steps = holding_;
  m.compute_p50_us = steps_ > 0 ? compute_us_.percentile(50.0) : std::numeric_limits<double>::quiet_NaN();
  m.compute_p99_us = steps_ > 0 ? compute_us_.percentile(99.0) : std::numeric_limits<double>::quiet_NaN();
  m.compute_max_us = steps_ > 0 ? max_us_ : std::numeric_limits<double>::quiet_NaN();
  return m;
}

double path_distance(const Reference& path, const Vec3& position, double& sigma, double window) noexcept {
  const double lo = std::max(0.0, sigma - window), hi = std::min(path.duration(), sigma + window);
  double s = std::clamp(sigma, lo, hi);
  double best = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 4; ++iteration) {
    const ReferenceSample n = path.sample_cartesian(s);
    const Vec3 e = n.X.head<3>() - position;
    const double d = e.norm();
    if (!(d < best)) break;  // Newton did not get closer (an overshoot): keep the best point
    best = d;
    sigma = s;
    const Vec3 v = n.Xd.head<3>();
    const double gradient = e.dot(v);
    const double curvature = v.squaredNorm() + e.dot(n.Xdd.head<3>());
    if (!(curvature > 0.0) || gradient == 0.0) break;  // the path rests here, or a maximum
    const double next = std::clamp(s - gradient / curvature, lo, hi);
    if (next == s) break;
    s = next;
  }
  return best;
}

}  // namespace veloce
