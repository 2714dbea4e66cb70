//! Veloce: veloce::Model (model.hpp), kinematics and dynamics of docs/model.md sections 2-3,
//! with ForwardKinematicsSettings/Info, JointDynamics and ModelConstants.
//!
//! Each method converts its arrays with conversions.hpp (shape (4,), finite) and raises
//! ValueError("X: <status>") when the model rejects the pose, so no NaN reaches Python.

#include <sstream>
#include <string>
#include <utility>

#include <pybind11/pybind11.h>

#include <veloce/model.hpp>

#include "conversions.hpp"
#include "fields.hpp"
#include "settings_class.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

ForwardKinematicsSettings fk_settings_from(const py::handle& obj) {
  if (obj.is_none()) return ForwardKinematicsSettings{};
  try {
    return py::cast<ForwardKinematicsSettings>(obj);
  } catch (const py::cast_error&) {
    throw py::value_error("settings: expected a ForwardKinematicsSettings or None, got " +
                          std::string(py::str(py::repr(obj))));
  }
}

std::string fk_failure(const ForwardKinematicsInfo& info) {
  std::ostringstream msg;
  msg << "q: " << to_string(info.status);
  if (info.status == ModelStatus::kNotConverged || info.status == ModelStatus::kParallelSingularity) {
    msg << " (residual " << info.residual << " rad after " << info.iterations << " iterations)";
  }
  return msg.str();
}

// (X or None, info)
std::pair<py::object, ForwardKinematicsInfo> fk(const Model& model, const py::handle& q_obj,
                                                const py::handle& guess_obj, const py::handle& settings_obj) {
  const Vec4 q = to_vec4(q_obj, "q");
  const Vec4 guess = guess_obj.is_none() ? model.home_pose() : to_vec4(guess_obj, "guess");
  const ForwardKinematicsSettings settings = fk_settings_from(settings_obj);
  // The struct's own validation (a field may have been set after construction).
  const std::string error = settings.validation_error();
  if (!error.empty()) throw py::value_error("settings: " + error);
  Vec4 X = Vec4::Zero();
  const ForwardKinematicsInfo info = model.forward_kinematics(q, guess, X, settings);
  if (info.status != ModelStatus::kOk) return {py::none(), info};
  return {to_numpy(X), info};
}

// inverse_dynamics reports a non-finite torque as a singularity; outside the real-time path
// the argument to blame is found by evaluating again at rest: finite there, the pose is fine
// and the overflow came from Xd (the velocity terms) or else from Xdd.
std::string inverse_dynamics_blame(const Model& model, const Vec4& X, const Vec4& Xd) {
  Vec4 tau;
  if (model.inverse_dynamics(X, Vec4::Zero(), Vec4::Zero(), tau) != ModelStatus::kOk) {
    return std::string("X: ") + to_string(ModelStatus::kParallelSingularity);
  }
  const char* culprit = model.inverse_dynamics(X, Xd, Vec4::Zero(), tau) != ModelStatus::kOk ? "Xd" : "Xdd";
  return std::string(culprit) + ": too large in magnitude: the result of inverse_dynamics is not finite in float64";
}

// The Newton iteration fails at once from a guess the chains cannot reach (1e308): the
// guess is to blame, not q.
std::string fk_failure(const Model& model, const Vec4& guess, const ForwardKinematicsInfo& info) {
  Vec4 q_guess;
  const ModelStatus g = model.inverse_kinematics(guess, q_guess);
  if (g != ModelStatus::kOk) {
    return std::string("guess: ") + to_string(g) + " (the Newton iteration starts there: give a reachable pose, or None for the home pose)";
  }
  return fk_failure(info);
}

JointDynamics joint_dynamics(const Model& model, const Vec4& X, const Vec4& Xd) {
  JointDynamics jd;
  check(model.joint_dynamics(X, Xd, jd), "X");
  require_finite_result(jd.M.data(), 16, "X", "joint_dynamics");
  require_finite_result(jd.Nqd, "Xd", "joint_dynamics");
  require_finite_result(jd.G, "X", "joint_dynamics");
  return jd;
}

}  // namespace

void wrap_model(py::module_& m) {
  // --- ForwardKinematicsSettings / ForwardKinematicsInfo ----------------------------
  py::class_<ForwardKinematicsSettings> settings_cls(m, "ForwardKinematicsSettings",
                                                 "Settings of the forward kinematics Newton iteration.");
  // C++ names (max_iterations, tolerance): the struct is used on its own, not flattened.
  def_settings_from_list<ForwardKinematicsSettings>(settings_cls, "ForwardKinematicsSettings", false);

  py::class_<ForwardKinematicsInfo>(m, "ForwardKinematicsInfo", "Outcome of forward kinematics by Newton's method.")
      .def_readonly("status", &ForwardKinematicsInfo::status, "ModelStatus.ok when converged")
      .def_readonly("iterations", &ForwardKinematicsInfo::iterations, "Newton steps taken")
      .def_readonly("residual", &ForwardKinematicsInfo::residual, "max |IK(X) - q| at the returned X [rad]")
      .def_property_readonly(
          "converged", [](const ForwardKinematicsInfo& i) { return i.status == ModelStatus::kOk; },
          "status == ModelStatus.ok")
      .def("__repr__", [](const ForwardKinematicsInfo& i) {
        std::ostringstream s;
        s << "ForwardKinematicsInfo(status=" << to_string(i.status) << ", iterations=" << i.iterations
          << ", residual=" << i.residual << ")";
        return s.str();
      });

  // --- JointDynamics, ModelConstants ------------------------------------------------
  py::class_<JointDynamics>(m, "JointDynamics", "Joint-space dynamics M(q) qdd + N(q, qd) qd + G(q) = tau at one state.")
      .def_property_readonly(
          "M", [](const JointDynamics& j) { return to_numpy(j.M); }, "joint mass matrix (4, 4) [kg m^2]")
      .def_property_readonly(
          "Nqd", [](const JointDynamics& j) { return to_numpy(j.Nqd); }, "N(q, qd) qd, shape (4,) [N m]")
      .def_property_readonly(
          "G", [](const JointDynamics& j) { return to_numpy(j.G); }, "gravity torque G(q), shape (4,) [N m]");

  py::class_<ModelConstants>(m, "ModelConstants", "Numbers the model derives once from its parameters (read only).")
      .def_readonly("R", &ModelConstants::R, "base radius [m]")
      .def_readonly("La", &ModelConstants::La, "arm length [m]")
      .def_readonly("Lf", &ModelConstants::Lf, "forearm length [m]")
      .def_readonly("r", &ModelConstants::r, "plate radius [m]")
      .def_readonly("k", &ModelConstants::k, "screw lead / 2 pi [m/rad]")
      .def_readonly("h0", &ModelConstants::h0, "upper part offset [m]")
      .def_readonly("m_sum", &ModelConstants::m_sum, "plate mass incl. forearm halves and payload [kg]")
      .def_readonly("m_up", &ModelConstants::m_up, "mass riding the screw (upper part) [kg]")
      .def_readonly("I_tot", &ModelConstants::I_tot, "per-actuator inertia I_act + I_arm + La^2 Mf/2 [kg m^2]")
      .def_readonly("I_tool", &ModelConstants::I_tool, "tool inertia about z [kg m^2]")
      .def_readonly("g", &ModelConstants::g, "gravity [m/s^2]")
      .def_readonly("gq", &ModelConstants::gq, "(La Mf/2 + m_arm r_G) g, so G_q,i = -gq cos q_i [N m]")
      .def_property_readonly(
          "M_tot", [](const ModelConstants& c) { return to_numpy(c.M_tot); }, "plate mass matrix (4, 4)")
      .def_property_readonly(
          "G_X", [](const ModelConstants& c) { return to_numpy(c.G_X); }, "gravity force on the plate (4,)")
      .def_property_readonly(
          "delta", [](const ModelConstants& c) { return to_numpy(Vec4(c.delta[0], c.delta[1], c.delta[2], c.delta[3])); },
          "delta_i as 0.0/1.0 (4,)");

  // --- Veloce ------------------------------------------------------------------------
  py::class_<Model> cls(m, "Veloce", R"pbdoc(
    The VELOCE robot model: kinematics and simplified dynamics (docs/model.md).

    Veloce(params=None) builds the model of VeloceParams (the defaults when None).
    Pose X = (x, y, z, alpha) [m, m, m, rad] is the lower plate part and the tool angle;
    q are the arm angles [rad] (0 horizontal, positive down); torques in N m. Arguments
    are anything numpy reads as float64 of shape (4,); results are new numpy arrays.
    A pose the model rejects (out of reach, singular) raises ValueError naming it.
  )pbdoc");
  cls.def(py::init([](const py::object& params) { return Model(params_from(params)); }), py::arg("params") = py::none());
  cls.def_property_readonly(
      "params", [](const Model& model) { return model.params(); }, "A copy of the VeloceParams of this model.");
  cls.def_property_readonly(
      "constants", [](const Model& model) { return model.constants(); }, "Derived constants (ModelConstants).");
  cls.def(
      "home_pose", [](const Model& model) { return to_numpy(model.home_pose()); },
      "The pose at q = 0: (0, 0, -sqrt(L_f^2 - (R + L_a - r)^2), 0) [m, rad].");
  cls.def(
      "inverse_kinematics",
      [](const Model& model, const py::object& X_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        Vec4 q;
        check(model.inverse_kinematics(X, q), "X");
        return to_numpy(q);
      },
      py::arg("X"), "q = IK(X), elbow-out branch [rad]. ValueError when X is out of reach.");
  cls.def(
      "forward_kinematics",
      [](const Model& model, const py::object& q, const py::object& guess, const py::object& settings) {
        auto [X, info] = fk(model, q, guess, settings);
        if (info.status != ModelStatus::kOk) {
          throw py::value_error(fk_failure(model, guess.is_none() ? model.home_pose() : to_vec4(guess, "guess"), info));
        }
        return X;
      },
      py::arg("q"), py::arg("guess") = py::none(), py::kw_only(), py::arg("settings") = py::none(),
      R"pbdoc(
        X with IK(X) = q by Newton's method with backtracking, warm-started from guess
        (the home pose when None). Raises ValueError when it does not converge.
      )pbdoc");
  cls.def(
      "forward_kinematics_info",
      [](const Model& model, const py::object& q, const py::object& guess, const py::object& settings) {
        auto [X, info] = fk(model, q, guess, settings);
        return py::make_tuple(X, info);
      },
      py::arg("q"), py::arg("guess") = py::none(), py::kw_only(), py::arg("settings") = py::none(),
      "(X, ForwardKinematicsInfo): like forward_kinematics, but X is None instead of an error.");
  cls.def(
      "jacobian",
      [](const Model& model, const py::object& X_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        Mat4 Jm;
        check(model.jacobian(X, Jm), "X");
        require_finite_result(Jm.data(), 16, "X", "jacobian");
        return to_numpy(Jm);
      },
      py::arg("X"), "Inverse Jacobian J_m (4, 4) with qd = J_m Xd.");
  cls.def(
      "jdot_xdot",
      [](const Model& model, const py::object& X_obj, const py::object& Xd_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 Xd = to_vec4(Xd_obj, "Xd");
        Vec4 out;
        check(model.jdot_xdot(X, Xd, out), "X");
        require_finite_result(out, "Xd", "jdot_xdot");
        return to_numpy(out);
      },
      py::arg("X"), py::arg("Xd"), "J_m_dot Xd, the velocity product of qdd = J_m Xdd + J_m_dot Xd.");
  cls.def(
      "cartesian_velocity",
      [](const Model& model, const py::object& X_obj, const py::object& qd_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 qd = to_vec4(qd_obj, "qd");
        Vec4 Xd;
        check(model.cartesian_velocity(X, qd, Xd), "X");
        require_finite_result(Xd, "qd", "cartesian_velocity");
        return to_numpy(Xd);
      },
      py::arg("X"), py::arg("qd"), "Xd = J_m^-1 qd at pose X.");
  cls.def(
      "joint_velocity",
      [](const Model& model, const py::object& X_obj, const py::object& Xd_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 Xd = to_vec4(Xd_obj, "Xd");
        Mat4 Jm;
        check(model.jacobian(X, Jm), "X");
        const Vec4 qd = Jm * Xd;
        require_finite_result(qd, "Xd", "joint_velocity");
        return to_numpy(qd);
      },
      py::arg("X"), py::arg("Xd"), "qd = J_m Xd at pose X.");
  cls.def(
      "forward_dynamics",
      [](const Model& model, const py::object& X_obj, const py::object& Xd_obj, const py::object& tau_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 Xd = to_vec4(Xd_obj, "Xd");
        const Vec4 tau = to_vec4(tau_obj, "tau");
        Vec4 Xdd;
        check(model.forward_dynamics(X, Xd, tau, Xdd), "X");
        require_finite_result(Xdd, "Xd or tau", "forward_dynamics");
        return to_numpy(Xdd);
      },
      py::arg("X"), py::arg("Xd"), py::arg("tau"),
      "Xdd from (M_tot + J_m^T I_tot J_m) Xdd = J_m^T (tau - I_tot J_m_dot Xd - G_q) - G_X.");
  cls.def(
      "joint_dynamics",
      [](const Model& model, const py::object& X, const py::object& Xd) {
        const Vec4 X4 = to_vec4(X, "X");
        return joint_dynamics(model, X4, Xd.is_none() ? Vec4::Zero() : to_vec4(Xd, "Xd"));
      },
      py::arg("X"), py::arg("Xd") = py::none(),
          "JointDynamics (M, Nqd, G) at (X, Xd); Xd = 0 when None.");
  cls.def(
      "joint_mass_matrix",
      [](const Model& model, const py::object& X) { return to_numpy(joint_dynamics(model, to_vec4(X, "X"), Vec4::Zero()).M); },
      py::arg("X"), "M(q) = I_tot + J_m^-T M_tot J_m^-1 (4, 4) [kg m^2].");
  cls.def(
      "joint_coriolis",
      [](const Model& model, const py::object& X, const py::object& Xd) {
        const Vec4 X4 = to_vec4(X, "X");
        return to_numpy(joint_dynamics(model, X4, to_vec4(Xd, "Xd")).Nqd);
      },
      py::arg("X"), py::arg("Xd"), "N(q, qd) qd = -J_m^-T M_tot J_m^-1 J_m_dot Xd [N m].");
  cls.def(
      "joint_gravity",
      [](const Model& model, const py::object& X) { return to_numpy(joint_dynamics(model, to_vec4(X, "X"), Vec4::Zero()).G); },
      py::arg("X"), "G(q) = G_q + J_m^-T G_X [N m]: the torque that holds the robot still at X.");
  cls.def(
      "inverse_dynamics",
      [](const Model& model, const py::object& X_obj, const py::object& Xd_obj, const py::object& Xdd_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 Xd = to_vec4(Xd_obj, "Xd");
        const Vec4 Xdd = to_vec4(Xdd_obj, "Xdd");
        Vec4 tau;
        const ModelStatus s = model.inverse_dynamics(X, Xd, Xdd, tau);
        if (s == ModelStatus::kParallelSingularity) throw py::value_error(inverse_dynamics_blame(model, X, Xd));
        check(s, "X");
        require_finite_result(tau, "Xd or Xdd", "inverse_dynamics");
        return to_numpy(tau);
      },
      py::arg("X"), py::arg("Xd"), py::arg("Xdd"), "The torque tau that produces Xdd at (X, Xd) [N m].");
  cls.def(
      "energy",
      [](const Model& model, const py::object& X_obj, const py::object& Xd_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 Xd = to_vec4(Xd_obj, "Xd");
        double E = 0.0;
        check(model.energy(X, Xd, E), "X");
        require_finite_result(E, "Xd", "energy");
        return E;
      },
      py::arg("X"), py::arg("Xd"), "Total mechanical energy, kinetic + potential [J].");
  cls.def(
      "potential_energy",
      [](const Model& model, const py::object& X_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        double E = 0.0;
        check(model.energy(X, Vec4::Zero(), E), "X");
        return E;
      },
      py::arg("X"), "Potential energy of gravity at X, energy(X, 0) [J].");
  cls.def("__repr__", [](const Model& model) {
    return "Veloce(" + std::string(py::str(py::repr(py::cast(model.params())))) + ")";
  });
  cls.def(py::pickle([](const Model& model) { return py::make_tuple(model.params()); },
                     [](const py::tuple& t) { return Model(py::cast<Params>(t[0])); }));
}

}  // namespace veloce::bindings
