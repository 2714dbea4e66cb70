//! Trajectory: veloce::Reference, PointToPointTrajectory (trajectory.hpp) and
//! SampledTrajectory (sampled_trajectory.hpp); the scenarios (the paper's of docs/model.md
//! section 7, pick-and-place cycles, the contour) and their peak acceleration.

#include <algorithm>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <veloce/trajectory.hpp>

#include "conversions.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

py::dict sample_dict(const ReferenceSample& s) {
  py::dict d;
  d["X"] = to_numpy(s.X);
  d["Xd"] = to_numpy(s.Xd);
  d["Xdd"] = to_numpy(s.Xdd);
  d["q"] = to_numpy(s.q);
  d["qd"] = to_numpy(s.qd);
  d["qdd"] = to_numpy(s.qdd);
  return d;
}

std::vector<Vec4> waypoints_from(const py::handle& obj) {
  const DoubleArray a = as_double_array(obj, "waypoints");
  if (a.ndim() != 2 || a.shape(1) != 4) {
    throw py::value_error("waypoints: expected shape (n, 4) with n >= 2, got " + shape_string(a));
  }
  if (a.shape(0) < 2) throw py::value_error("waypoints: need at least two poses, got " + shape_string(a));
  require_finite(a.data(), a.size(), "waypoints");
  std::vector<Vec4> points;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const double* r = a.data() + 4 * i;
    points.emplace_back(r[0], r[1], r[2], r[3]);
  }
  return points;
}

// An int argument: to_int, and its range (a long long past int would wrap).
int int_arg(const py::handle& obj, const char* name) {
  const long long v = to_int(obj, name);
  if (v < -2'000'000'000LL || v > 2'000'000'000LL) {
    throw py::value_error(std::string(name) + ": integer out of range, got " + std::to_string(v));
  }
  return static_cast<int>(v);
}

py::array_t<double> poses_array(const std::vector<Vec4>& w) {
  py::array_t<double> out({static_cast<py::ssize_t>(w.size()), py::ssize_t{4}});
  for (std::size_t i = 0; i < w.size(); ++i) {
    for (int j = 0; j < 4; ++j) out.mutable_data()[4 * i + j] = w[i][j];
  }
  return out;
}

// from_samples: shapes here (ValueError naming t or X); values, order and reachability are
// checked by SampledTrajectory, whose InvalidArgument names them too.
SampledTrajectory sampled_from(const py::handle& t_obj, const py::handle& X_obj, const std::string& end,
                               const py::object& params) {
  const DoubleArray t = as_double_array(t_obj, "t");
  if (t.ndim() != 1) throw py::value_error("t: expected shape (n,), got " + shape_string(t));
  const DoubleArray X = as_double_array(X_obj, "X");
  if (X.ndim() != 2 || X.shape(1) != 4) throw py::value_error("X: expected shape (n, 4), got " + shape_string(X));
  if (X.shape(0) != t.shape(0)) {
    throw py::value_error("X: has " + std::to_string(X.shape(0)) + " rows but t has " + std::to_string(t.shape(0)) +
                          " samples");
  }
  SplineEnd e;
  if (end == "rest") {
    e = SplineEnd::kRest;
  } else if (end == "natural") {
    e = SplineEnd::kNatural;
  } else {
    throw py::value_error("end: expected 'rest' or 'natural', got '" + end + "'");
  }
  std::vector<double> times(t.data(), t.data() + t.shape(0));
  std::vector<Vec4> poses;
  for (py::ssize_t i = 0; i < X.shape(0); ++i) {
    const double* r = X.data() + 4 * i;
    poses.emplace_back(r[0], r[1], r[2], r[3]);
  }
  return SampledTrajectory(Model(params_from(params)), std::move(times), std::move(poses), e);
}

}  // namespace

void wrap_trajectory(py::module_& m) {
  py::class_<Reference> ref(m, "Reference", "A desired motion a controller tracks; sample(t) at any time.");
  ref.def(
      "sample", [](const Reference& r, const py::object& t) { return sample_dict(r.sample(to_double(t, "t"))); },
      py::arg("t"),
      "Desired X, Xd, Xdd (Cartesian) and q, qd, qdd (joint) at time t [s] as a dict of arrays.");
  ref.def_property_readonly("duration", &Reference::duration, "[s]");

  py::class_<PointToPointTrajectory, Reference> traj(m, "Trajectory", R"pbdoc(
    Straight-line Cartesian point-to-point motions with the quintic rest-to-rest profile,
    each followed by a dwell; joint references from the model's inverse kinematics.
  )pbdoc");
  traj.def_static(
      "point_to_point",
      [](const py::object& waypoints, const py::object& move_time, const py::object& dwell, const py::object& params) {
        return PointToPointTrajectory(Model(params_from(params)), waypoints_from(waypoints),
                                      PointToPointTiming{to_double(move_time, "move_time"), to_double(dwell, "dwell")});
      },
      py::arg("waypoints"), py::arg("move_time") = 0.5, py::arg("dwell") = 0.5, py::arg("params") = py::none(),
      "Trajectory through waypoints (shape (n, 4): x, y, z [m], alpha [rad]), starting at rest at waypoints[0]. "
      "ValueError when a waypoint or segment is unreachable or singular, or a timing is not positive.");
  traj.def_property_readonly("waypoints", [](const PointToPointTrajectory& t) { return poses_array(t.waypoints()); });
  traj.def_property_readonly("move_time", [](const PointToPointTrajectory& t) { return t.timing().move_time; });
  traj.def_property_readonly("dwell", [](const PointToPointTrajectory& t) { return t.timing().dwell; });

  m.def(
      "paper_scenario", [](const py::object& params) { return paper_scenario(Model(params_from(params))); },
      py::arg("params") = py::none(),
      "The paper's scenario (docs/model.md section 7): S0 -> W1, then W1 -> ... -> W6 -> W1 twice; 13 motions of "
      "0.5 s each followed by 0.5 s of dwell (13 s).");
  m.def(
      "paper_scenario_waypoints",
      []() { return poses_array(paper_scenario_waypoints()); },
      "The scenario's waypoints, shape (14, 4).");

  py::class_<SampledTrajectory, Reference> sampled(m, "SampledTrajectory", R"pbdoc(
    A C2-smooth path through sampled poses: a cubic spline per coordinate (x, y, z, alpha)
    that gives pose, velocity and acceleration; joint references from the model. Made by
    Trajectory.from_samples(t, X) (see docs/scenarios.md).
  )pbdoc");
  sampled.def_property_readonly("t", [](const SampledTrajectory& s) {
    py::array_t<double> out(static_cast<py::ssize_t>(s.times().size()));
    std::copy(s.times().begin(), s.times().end(), out.mutable_data());
    return out;
  }, "the sample times [s]");
  sampled.def_property_readonly("X", [](const SampledTrajectory& s) { return poses_array(s.poses()); },
                                "the sampled poses, shape (n, 4)");
  sampled.def_property_readonly("end", [](const SampledTrajectory& s) {
    return std::string(s.end_condition() == SplineEnd::kRest ? "rest" : "natural");
  });
  traj.def_static("from_samples", &sampled_from, py::arg("t"), py::arg("X"), py::arg("end") = "rest",
                  py::arg("params") = py::none(), R"pbdoc(
    A SampledTrajectory through (t[i], X[i]): t of shape (n,) strictly increasing from t[0] >= 0
    [s], X of shape (n, 4) (x, y, z [m], alpha [rad]), n >= 2. A cubic spline per coordinate:
    pose, velocity and acceleration continuous, exact at the samples. end='rest' (default):
    zero velocity at both ends, for a path from rest to rest; end='natural': zero acceleration
    at both ends. Outside [t[0], t[-1]] the end pose is held at rest. ValueError naming t or X
    for bad shapes, NaN, non-monotone times, or a sample or a point of the spline between
    samples that is unreachable or singular.
  )pbdoc");

  m.def(
      "pick_and_place",
      // Numbers through to_double / to_int: a bool, a string or a one-element list is refused
      // with the argument's name (pybind11's float caster would take True as 1.0).
      [](const py::object& move_time, const py::object& width, const py::object& height, const py::object& z,
         const py::object& rotation, const py::object& cycles, const py::object& dwell, const py::object& params) {
        return pick_and_place(Model(params_from(params)), to_double(move_time, "move_time"),
                              PickAndPlaceOptions{to_double(width, "width"), to_double(height, "height"),
                                                  to_double(z, "z"), to_double(rotation, "rotation"),
                                                  int_arg(cycles, "cycles"), to_double(dwell, "dwell")});
      },
      py::arg("move_time"), py::arg("width") = PickAndPlaceOptions{}.width,
      py::arg("height") = PickAndPlaceOptions{}.height, py::arg("z") = PickAndPlaceOptions{}.z,
      py::arg("rotation") = PickAndPlaceOptions{}.rotation, py::arg("cycles") = PickAndPlaceOptions{}.cycles,
      py::arg("dwell") = PickAndPlaceOptions{}.dwell, py::arg("params") = py::none(), R"pbdoc(
    Pick-and-place cycles (docs/scenarios.md): from rest at (-width/2, 0, z, 0), up by height,
    across to (width/2, 0, z + height) while the tool turns by rotation [rad], down; then back;
    `cycles` times. Each of the 6 moves of a cycle lasts move_time [s] (the speed knob) and is
    followed by `dwell` [s]. Defaults: 0.2 m across, 0.05 m up, z = -0.65 m, 30 deg, 3 cycles,
    0.05 s dwell. ValueError for a bad value or an unreachable pose.
  )pbdoc");
  m.def(
      "contour_scenario",
      [](const py::object& radius_x, const py::object& radius_y, const py::object& z_center,
         const py::object& z_amplitude, const py::object& rotation_amplitude, const py::object& laps,
         const py::object& lap_time, const py::object& samples_per_lap, const py::object& params) {
        return contour_scenario(
            Model(params_from(params)),
            ContourOptions{to_double(radius_x, "radius_x"), to_double(radius_y, "radius_y"),
                           to_double(z_center, "z_center"), to_double(z_amplitude, "z_amplitude"),
                           to_double(rotation_amplitude, "rotation_amplitude"), int_arg(laps, "laps"),
                           to_double(lap_time, "lap_time"), int_arg(samples_per_lap, "samples_per_lap")});
      },
      py::arg("radius_x") = ContourOptions{}.radius_x, py::arg("radius_y") = ContourOptions{}.radius_y,
      py::arg("z_center") = ContourOptions{}.z_center, py::arg("z_amplitude") = ContourOptions{}.z_amplitude,
      py::arg("rotation_amplitude") = ContourOptions{}.rotation_amplitude, py::arg("laps") = ContourOptions{}.laps,
      py::arg("lap_time") = ContourOptions{}.lap_time,
      py::arg("samples_per_lap") = ContourOptions{}.samples_per_lap, py::arg("params") = py::none(), R"pbdoc(
    The continuous-contour scenario (docs/scenarios.md): an ellipse (radius_x, radius_y [m])
    around the axis with z = z_center + z_amplitude sin(2 theta) and alpha =
    rotation_amplitude sin(theta), theta from 0 to 2 pi laps on the quintic rest-to-rest profile
    over laps * lap_time [s], sampled at samples_per_lap points a lap and passed through
    Trajectory.from_samples (rest ends).
  )pbdoc");
  m.def(
      "peak_acceleration_g",
      [](const Reference& trajectory, const py::object& step) {
        return peak_acceleration_g(trajectory, to_double(step, "step"));  // a bool is not a step
      },
      py::arg("trajectory"), py::arg("step") = 1e-4,
        "The peak Cartesian acceleration |(xdd, ydd, zdd)| of a trajectory in g (9.80665 m/s^2), sampled every "
        "`step` seconds.");
}

}  // namespace veloce::bindings
