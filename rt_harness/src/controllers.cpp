#include <veloce/harness/controllers.hpp>

#include <sstream>

#include <veloce/classical_nmpc.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

#include <veloce/harness/json_writer.hpp>

namespace veloce::harness {

namespace {

void vec4(JsonWriter& w, const char* name, const Vec4& v) {
  w.key(name).begin_array(true);
  for (int i = 0; i < 4; ++i) w.value(v[i]);
  w.end_array();
}

void pd_settings(JsonWriter& w, const PdSettings& s) {
  w.begin_object()
      .field("kp", s.kp)
      .field("kd", s.kd)
      .field("torque_limit", s.torque_limit)
      .field("max_joint_angle", s.max_joint_angle)
      .field("max_joint_velocity", s.max_joint_velocity)
      .end_object();
}

void pd_ff_settings(JsonWriter& w, const PdFeedforwardSettings& s) {
  w.begin_object();
  w.key("pd");
  pd_settings(w, s.pd);
  w.field("feedforward_scale", s.feedforward_scale).field("feedforward", "inverse dynamics of the nominal model");
  w.end_object();
}

// Every setting the controller was built with: the report must say what ran.
void exfast_settings(JsonWriter& w, const ExFastNmpcPdSettings& s) {
  w.begin_object();
  w.key("pd");
  pd_settings(w, s.pd);
  const ParameterizationSettings& p = s.parameterization;
  w.key("parameterization").begin_object().field("lambda", p.lambda).field("q", p.q).field("period", p.period);
  vec4(w, "delta_max", p.delta_max);
  w.field("torque_limit", p.torque_limit).end_object();
  const NmpcCostSettings& c = s.cost;
  w.key("cost").begin_object().field("horizon", c.horizon).field("prediction_step_periods", c.prediction_step_periods);
  w.field("settling_time", c.settling_time);
  vec4(w, "pose_weight", c.pose_weight);
  w.field("terminal_weight", c.terminal_weight);
  vec4(w, "terminal_pose_weight", c.terminal_pose_weight);
  vec4(w, "terminal_velocity_weight", c.terminal_velocity_weight);
  w.field("move_weight", c.move_weight).field("pd_in_prediction", c.pd_in_prediction).end_object();
  w.key("forward_kinematics")
      .begin_object()
      .field("max_iterations", s.forward_kinematics.max_iterations)
      .field("tolerance", s.forward_kinematics.tolerance)
      .end_object();
  const ObserverSettings& o = s.observer;
  w.key("observer")
      .begin_object()
      .field("enabled", o.enabled)
      .field("bandwidth_hz", o.bandwidth_hz)
      .field("damping", o.damping)
      .field("estimate_disturbance", o.estimate_disturbance)
      .field("period", o.period)
      .end_object();
  w.field("pd_uses_observer", s.pd_uses_observer).field("nmpc_enabled", s.nmpc_enabled);
  w.field("shift_warm_start", s.shift_warm_start).field("horizon", s.cost.horizon);
  const FastGradientSettings& g = s.solver;
  w.key("solver")
      .begin_object()
      .field("name", "fast_gradient")
      .field("max_iterations", g.max_iterations)
      .field("tolerance", g.tolerance)
      .field("momentum", g.momentum == MomentumRule::kNesterov ? "nesterov" : "constant")
      .field("beta", g.beta)
      .field("lipschitz_safety", g.lipschitz_safety)
      .field("restart", g.restart)
      .field("gauss_newton", g.gauss_newton)
      .field("max_linearizations", g.max_linearizations)
      .field("max_qp_iterations", g.max_qp_iterations)
      .field("cost_tolerance", g.cost_tolerance)
      .field("time_budget_us", g.time_budget_us)
      .end_object();
  w.end_object();
}

// The NLopt-backed controllers: the solver and what differs from the defaults.
void nlopt_settings(JsonWriter& w, const std::string& algorithm, int horizon, const char* description) {
  w.begin_object()
      .field("solver", "nlopt")
      .field("algorithm", algorithm)
      .field("horizon", horizon)
      .field("description", description)
      .end_object();
}

}  // namespace

ControllerSetup make_controller(ControllerKind kind, const Model& model, double period_s,
                                const std::string& algorithm, int horizon, double time_budget_us) {
  ControllerSetup setup;
  std::ostringstream json;
  JsonWriter w(json, 0);
  switch (kind) {
    case ControllerKind::kNone:
      setup.controller = std::make_unique<NullController>();
      setup.uses_plant = false;
      w.begin_object().field("description", "empty controller: zero torque, no plant (the OS floor)").end_object();
      break;
    case ControllerKind::kPd: {
      auto pd = std::make_unique<PdController>();
      pd_settings(w, pd->settings());
      setup.controller = std::move(pd);
      break;
    }
    case ControllerKind::kPdFeedforward: {
      auto ff = std::make_unique<PdFeedforwardController>(model);
      pd_ff_settings(w, ff->settings());
      setup.controller = std::move(ff);
      break;
    }
    case ControllerKind::kExFast: {
      ExFastNmpcPdSettings settings;
      settings.parameterization.period = period_s;
      settings.observer.period = period_s;
      settings.cost.horizon = horizon;
      settings.solver.time_budget_us = time_budget_us;
      auto exfast = std::make_unique<ExFastNmpcPd>(model, settings);
      exfast_settings(w, exfast->settings());
      setup.controller = std::move(exfast);
      break;
    }
    case ControllerKind::kNlopt: {
      NloptParameterizedNmpcSettings settings;
      settings.parameterization.period = period_s;
      settings.observer.period = period_s;
      settings.solver.algorithm = algorithm;
      settings.cost.horizon = horizon;
      auto nlopt = std::make_unique<NloptParameterizedNmpc>(model, settings);
      nlopt_settings(w, algorithm, settings.cost.horizon,
                     "Ex-Fast NMPC-PD settings, the subproblem solved by NLopt to convergence");
      setup.controller = std::move(nlopt);
      break;
    }
    case ControllerKind::kClassical: {
      ClassicalNmpcSettings settings;
      settings.sequence.period = period_s;
      settings.observer.period = period_s;
      settings.solver.algorithm = algorithm;
      auto classical = std::make_unique<ClassicalNmpc>(model, settings);
      nlopt_settings(w, algorithm, settings.cost.horizon,
                     "classical NMPC over the whole torque sequence, solved by NLopt to convergence");
      setup.controller = std::move(classical);
      break;
    }
  }
  setup.settings_json = json.str();
  return setup;
}

}  // namespace veloce::harness
