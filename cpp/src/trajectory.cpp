#include <veloce/trajectory.hpp>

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

ReferenceSample PointToPointTrajectory::sample(double t) const noexcept {
  ReferenceSample out = sample_cartesian(t);
  // Every point was checked at construction, so this succeeds; on the impossible failure
  // the joint part stays zero rather than NaN.
  Vec4 q, qd, qdd;
  if (model_.joint_motion(out.X, out.Xd, out.Xdd, q, qd, qdd) == ModelStatus::kOk) {
    out.q = q;
    out.qd = qd;
    out.qdd = qdd;
  }
  return out;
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

}  // namespace veloce
