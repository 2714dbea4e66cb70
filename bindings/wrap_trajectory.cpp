//! Trajectory: veloce::Reference and PointToPointTrajectory (trajectory.hpp), and the
//! paper's scenario of MODEL.md section 6.

#include <string>
#include <vector>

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
  traj.def_property_readonly("waypoints", [](const PointToPointTrajectory& t) {
    py::array_t<double> out({static_cast<py::ssize_t>(t.waypoints().size()), py::ssize_t{4}});
    for (std::size_t i = 0; i < t.waypoints().size(); ++i) {
      for (int j = 0; j < 4; ++j) out.mutable_data()[4 * i + j] = t.waypoints()[i][j];
    }
    return out;
  });
  traj.def_property_readonly("move_time", [](const PointToPointTrajectory& t) { return t.timing().move_time; });
  traj.def_property_readonly("dwell", [](const PointToPointTrajectory& t) { return t.timing().dwell; });

  m.def(
      "paper_scenario", [](const py::object& params) { return paper_scenario(Model(params_from(params))); },
      py::arg("params") = py::none(),
      "The paper's scenario (MODEL.md section 6): S0 -> W1, then W1 -> ... -> W6 -> W1 twice; 13 motions of "
      "0.5 s each followed by 0.5 s of dwell (13 s).");
  m.def(
      "paper_scenario_waypoints",
      []() {
        const std::vector<Vec4> w = paper_scenario_waypoints();
        py::array_t<double> out({static_cast<py::ssize_t>(w.size()), py::ssize_t{4}});
        for (std::size_t i = 0; i < w.size(); ++i) {
          for (int j = 0; j < 4; ++j) out.mutable_data()[4 * i + j] = w[i][j];
        }
        return out;
      },
      "The scenario's waypoints, shape (14, 4).");
}

}  // namespace veloce::bindings
