#include <veloce/trajectory.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <veloce/error.hpp>

namespace veloce {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Quintic rest-to-rest profile and its first two derivatives with respect to u.
struct Profile {
  double s, ds, dds;
};
Profile quintic(double u) {
  const double u2 = u * u, u3 = u2 * u;
  return {u3 * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - 2.0 * u + u2),
          60.0 * u * (1.0 - 3.0 * u + 2.0 * u2)};
}

}  // namespace

PointToPointTrajectory::PointToPointTrajectory(const Model& model, std::vector<Vec4> waypoints,
                                               const PointToPointTiming& timing)
    : model_(model), waypoints_(std::move(waypoints)), timing_(timing) {
  if (waypoints_.size() < 2) throw InvalidArgument("waypoints: need at least two poses");
  if (!(std::isfinite(timing_.move_time) && timing_.move_time > 0.0)) {
    throw InvalidArgument("move_time: must be positive and finite");
  }
  if (!(std::isfinite(timing_.dwell) && timing_.dwell >= 0.0)) {
    throw InvalidArgument("dwell: must be >= 0 and finite");
  }
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    Mat4 Jm;
    const ModelStatus s = model_.jacobian(waypoints_[i], Jm);
    if (s != ModelStatus::kOk) {
      std::ostringstream msg;
      msg << "waypoints[" << i << "]";
      throw_if_error(s, msg.str());
    }
  }
  // The straight segment between two regular poses may still cross a singularity.
  for (std::size_t i = 0; i + 1 < waypoints_.size(); ++i) {
    for (int n = 1; n < 64; ++n) {
      const Vec4 X = waypoints_[i] + (n / 64.0) * (waypoints_[i + 1] - waypoints_[i]);
      Mat4 Jm;
      const ModelStatus s = model_.jacobian(X, Jm);
      if (s != ModelStatus::kOk) {
        std::ostringstream msg;
        msg << "waypoints: segment " << i << " -> " << i + 1;
        throw_if_error(s, msg.str());
      }
    }
  }
  duration_ = static_cast<double>(waypoints_.size() - 1) * (timing_.move_time + timing_.dwell);
  if (!std::isfinite(duration_)) {  // move_time = 1e308: each value finite, their sum is not
    std::ostringstream msg;
    msg << "move_time: the trajectory's duration, " << waypoints_.size() - 1 << " motions x (move_time "
        << timing_.move_time << " + dwell " << timing_.dwell << ") s, is not finite";
    throw InvalidArgument(msg.str());
  }
}

ReferenceSample PointToPointTrajectory::sample_cartesian(double t) const noexcept {
  ReferenceSample out;
  const double cycle = timing_.move_time + timing_.dwell;
  const std::size_t motions = waypoints_.size() - 1;
  if (!(t > 0.0)) {  // also catches NaN
    out.X = waypoints_.front();
  } else if (t >= duration_) {
    out.X = waypoints_.back();
  } else {
    std::size_t seg = static_cast<std::size_t>(t / cycle);
    if (seg >= motions) seg = motions - 1;
    const double local = t - static_cast<double>(seg) * cycle;
    const Vec4& a = waypoints_[seg];
    const Vec4& b = waypoints_[seg + 1];
    if (local >= timing_.move_time) {
      out.X = b;
    } else {
      const double T = timing_.move_time;
      const Profile p = quintic(local / T);
      out.X = a + p.s * (b - a);
      out.Xd = (p.ds / T) * (b - a);
      out.Xdd = (p.dds / (T * T)) * (b - a);
    }
  }
  return out;
}

ReferenceSample with_joint_part(const Model& model, ReferenceSample sample, bool acceleration) noexcept {
  Vec4 q, qd, qdd;
  if (!acceleration) {
    if (model.joint_motion(sample.X, sample.Xd, q, qd) == ModelStatus::kOk) {
      sample.q = q;
      sample.qd = qd;
    }
    return sample;
  }
  if (model.joint_motion(sample.X, sample.Xd, sample.Xdd, q, qd, qdd) == ModelStatus::kOk) {
    sample.q = q;
    sample.qd = qd;
    sample.qdd = qdd;
  }
  return sample;
}

ReferenceSample PointToPointTrajectory::sample(double t) const noexcept {
  return with_joint_part(model_, sample_cartesian(t));
}

ReferenceSample PointToPointTrajectory::sample_without_qdd(double t) const noexcept {
  return with_joint_part(model_, sample_cartesian(t), false);
}

std::vector<Vec4> paper_scenario_waypoints() {
  const Vec4 S0(0.0, 0.0, -0.580, 0.0);
  const Vec4 W[6] = {
      {0.0, 0.0, -0.625, 0.0},         {0.100, 0.0, -0.625, 0.0},
      {0.100, 0.100, -0.575, 30 * kDeg}, {-0.100, 0.100, -0.675, -30 * kDeg},
      {-0.100, -0.100, -0.625, 45 * kDeg}, {0.100, -0.100, -0.575, 0.0},
  };
  std::vector<Vec4> points{S0, W[0]};
  for (int loop = 0; loop < 2; ++loop) {
    for (int i = 1; i < 6; ++i) points.push_back(W[i]);
    points.push_back(W[0]);
  }
  return points;
}

PointToPointTrajectory paper_scenario(const Model& model) {
  return PointToPointTrajectory(model, paper_scenario_waypoints(), PointToPointTiming{});
}

std::string PickAndPlaceOptions::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(width) && width > 0.0)) {
    msg << "width must be positive and finite, got " << width;
  } else if (!(std::isfinite(height) && height > 0.0)) {
    msg << "height must be positive and finite, got " << height;
  } else if (!std::isfinite(z)) {
    msg << "z must be finite, got " << z;
  } else if (!std::isfinite(rotation)) {
    msg << "rotation must be finite, got " << rotation;
  } else if (cycles < 1 || cycles > 1000) {
    msg << "cycles must lie in [1, 1000], got " << cycles;
  } else if (!(std::isfinite(dwell) && dwell >= 0.0)) {
    msg << "dwell must be >= 0 and finite, got " << dwell;
  }
  return msg.str();
}

PointToPointTrajectory pick_and_place(const Model& model, double move_time, const PickAndPlaceOptions& options) {
  const std::string error = options.validation_error();
  if (!error.empty()) throw InvalidArgument("pick_and_place options: " + error);
  const double x = 0.5 * options.width;
  const double top = options.z + options.height;
  const Vec4 pick(-x, 0.0, options.z, 0.0), pick_up(-x, 0.0, top, 0.0);
  const Vec4 place_up(x, 0.0, top, options.rotation), place(x, 0.0, options.z, options.rotation);
  std::vector<Vec4> points{pick};
  for (int c = 0; c < options.cycles; ++c) {
    for (const Vec4& p : {pick_up, place_up, place, place_up, pick_up, pick}) points.push_back(p);
  }
  try {
    return PointToPointTrajectory(model, std::move(points), PointToPointTiming{move_time, options.dwell});
  } catch (const InvalidArgument& e) {  // say which scenario and which options place the poses
    throw InvalidArgument(std::string("pick_and_place (move_time, width, height, z, rotation): ") + e.what());
  }
}

std::string ContourOptions::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(radius_x) && radius_x > 0.0)) {
    msg << "radius_x must be positive and finite, got " << radius_x;
  } else if (!(std::isfinite(radius_y) && radius_y > 0.0)) {
    msg << "radius_y must be positive and finite, got " << radius_y;
  } else if (!std::isfinite(z_center)) {
    msg << "z_center must be finite, got " << z_center;
  } else if (!std::isfinite(z_amplitude)) {
    msg << "z_amplitude must be finite, got " << z_amplitude;
  } else if (!std::isfinite(rotation_amplitude)) {
    msg << "rotation_amplitude must be finite, got " << rotation_amplitude;
  } else if (laps < 1 || laps > 1000) {
    msg << "laps must lie in [1, 1000], got " << laps;
  } else if (!(std::isfinite(lap_time) && lap_time > 0.0)) {
    msg << "lap_time must be positive and finite, got " << lap_time;
  } else if (samples_per_lap < 8 || samples_per_lap > 100000) {
    msg << "samples_per_lap must lie in [8, 100000], got " << samples_per_lap;
  }
  return msg.str();
}

SampledTrajectory contour_scenario(const Model& model, const ContourOptions& o) {
  const std::string error = o.validation_error();
  if (!error.empty()) throw InvalidArgument("contour options: " + error);
  const int n = o.laps * o.samples_per_lap;
  const double duration = o.laps * o.lap_time;
  std::vector<double> t(n + 1);
  std::vector<Vec4> X(n + 1);
  for (int k = 0; k <= n; ++k) {
    t[k] = duration * k / n;
    const double theta = 2.0 * M_PI * o.laps * quintic(static_cast<double>(k) / n).s;
    X[k] = Vec4(o.radius_x * std::cos(theta), o.radius_y * std::sin(theta),
                o.z_center + o.z_amplitude * std::sin(2.0 * theta), o.rotation_amplitude * std::sin(theta));
  }
  try {
    return SampledTrajectory(model, std::move(t), std::move(X), SplineEnd::kRest);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("contour (radius_x, radius_y, z_center, z_amplitude, rotation_amplitude): ") +
                          e.what());
  }
}

double peak_acceleration_g(const Reference& reference, double step) {
  const double duration = reference.duration();
  if (!(std::isfinite(step) && step > 0.0) || duration / step > 1e8) {
    throw InvalidArgument("step: must be positive and finite and give at most 1e8 samples");
  }
  if (step > duration && duration > 0.0) {  // the two ends only, both at rest: a peak of 0 g
    std::ostringstream msg;
    msg << "step: " << step << " s is longer than the trajectory (" << duration << " s); sample it finer";
    throw InvalidArgument(msg.str());
  }
  const long n = static_cast<long>(std::ceil(duration / step));
  double peak = 0.0;
  for (long k = 0; k <= n; ++k) {
    const double t = std::min(k * step, duration);
    peak = std::max(peak, reference.sample_cartesian(t).Xdd.head<3>().norm());
  }
  return peak / kStandardGravity;
}

}  // namespace veloce
