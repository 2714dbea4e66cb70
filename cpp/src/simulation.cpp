#include <veloce/simulation.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include <veloce/closed_loop.hpp>
#include <veloce/error.hpp>

namespace veloce {

namespace {

// How far in path time from the reference's s the path error looks for the nearest point [s]:
// a robot more than this behind its reference has tripped long before.
constexpr double kPathSearchWindow = 0.1;

// The shortest text that reads back as x: two periods that differ print differently.
std::string shortest(double x) {
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, result.ptr);
}

// Why the first fault step faulted, as far as the loop can tell (the controller reports only
// the status): a non-finite reading; a reading beyond the controller's plausibility limit
// (max_joint_velocity, max_joint_angle), named with both values; else a model failure (the
// observer's forward kinematics or the model could not be evaluated there).
std::string fault_reason(const SimulationLog& log, int step, const Measurement& m, int steps,
                         const PlausibilityLimits& limits) {
  std::ostringstream msg;
  msg << "controller fault at t = " << log.fault_time << " s (step " << step << "): ";
  const double q_max = m.q.cwiseAbs().maxCoeff();
  const double qd_max = m.qd.cwiseAbs().maxCoeff();
  if (!m.q.allFinite() || !m.qd.allFinite()) {
    msg << "a non-finite measurement";
  } else if (qd_max > limits.max_joint_velocity) {
    msg << "the measured joint velocity max |qd| = " << qd_max << " rad/s exceeds the controller's max_joint_velocity = "
        << limits.max_joint_velocity << " rad/s (a bad measurement, or a limit below the motion's velocities)";
  } else if (q_max > limits.max_joint_angle) {
    msg << "the measured joint angle max |q| = " << q_max << " rad exceeds the controller's max_joint_angle = "
        << limits.max_joint_angle << " rad (a bad measurement, or a limit below the motion's angles)";
  } else {
    msg << "a model failure: the controller's model or observer could not be evaluated at the measured state "
           "(max |q| = "
        << q_max << " rad, max |qd| = " << qd_max << " rad/s)";
  }
  const int faults = log.metrics.status_counts[static_cast<std::size_t>(ControllerStatus::kFault)];
  msg << "; in fault (zero torque) on " << faults << " of " << steps << " steps";
  return msg.str();
}

// simulate's part of the closed loop (closed_loop.hpp): its own time k T_e, the log and
// the metrics; it stops at a plant failure.
struct SimulationHooks : ClosedLoopHooks {
  static constexpr bool kSamplesReference = true;  // the log's desired values
  SimulationLog& log;
  Plant& plant;
  const Model& model;  // the measured pose uses the identified kinematics
  const Reference& path;  // the reference as given (the governed one is p.reference's source)
  TimeScaling* governor;  // nullptr: none
  long path_periods;      // the periods of path time to cover; with a governor the run ends after them
  bool path_done = false;
  RunMetricsAccumulator metrics;
  TimeScalingAccumulator scaling;
  double period;
  int every;
  Vec4 X_meas, X_reach;  // FK of the readings, FK_true(q_d) (RunMetrics' floor), warm-started from the last
  RunSample sample;
  int r = 0;
  bool keep = false;
  ModelStatus failure = ModelStatus::kOk;  // the last plant step's status, and its t
  double failure_time = 0.0;

  SimulationHooks(SimulationLog& l, Plant& p, const Reference& reference, TimeScaling* g, long n, double T,
                  int n_every, const RunMetricsSettings& settings)
      : log(l), plant(p), model(p.nominal_model()), path(reference), governor(g), path_periods(n), metrics(T, settings),
        period(T), every(n_every), X_meas(p.pose()), X_reach(p.pose()) {}

  double release(long k) const noexcept { return static_cast<double>(k) * period; }  // SimulationLog::time()'s product

  void applying(const ClosedLoopPeriod& p) noexcept {
    const Measurement& measurement = p.measured;
    const ReferenceSample& ref = p.reference;
    // The measured pose as the paper's criteria see it: FK of the encoder readings.
    Vec4 X_fk;
    if (model.forward_kinematics(measurement.q, X_meas, X_fk).status == ModelStatus::kOk) X_meas = X_fk;
    const long k = p.k;
    keep = k % every == 0;  // the decimation of the logged rows
    r = static_cast<int>(k / every);
    if (keep) {
      // Errors against the desired values, formed in double and rounded once to float.
      log.X_d.row(r) = ref.X.transpose();
      log.q_d.row(r) = ref.q.transpose();
      log.X_error.row(r) = (ref.X - X_meas).transpose().cast<float>();
      log.X_true_error.row(r) = (ref.X - plant.pose()).transpose().cast<float>();
      log.q_error.row(r) = (ref.q - measurement.q).transpose().cast<float>();
      log.q_true_error.row(r) = (ref.q - plant.joint_position()).transpose().cast<float>();
      log.qd.row(r) = measurement.qd.transpose().cast<float>();
      log.tau.row(r) = p.torque.transpose().cast<float>();
      log.iterations[r] = p.info.iterations;
      log.iteration_bound[r] = p.info.iteration_bound;
      log.compute_us[r] = static_cast<float>(p.info.compute_us);
      log.cost[r] = static_cast<float>(p.info.cost);
      log.status[r] = static_cast<std::int8_t>(p.info.status);
    }
    // The metrics see every period, whatever the log keeps.
    sample = RunSample{ref.X, X_meas, plant.pose(), ref.q, measurement.q, plant.joint_position(),
                       plant.joint_velocity(), p.torque, Vec4::Zero(), p.info};
    // Where the true robot would be with its arms exactly at q_d: the floor's target.
    Vec4 X_r;
    if (plant.model().forward_kinematics(ref.q, X_reach, X_r).status == ModelStatus::kOk) {
      X_reach = X_r;
      sample.X_reachable = X_r;
    }
    // The path error: the nearest path point, searched from where the reference is now.
    double sigma = governor != nullptr ? p.scaling.s : p.t;
    sample.path_error = path_distance(path, Vec3(plant.pose().head<3>()), sigma, kPathSearchWindow);
  }

  bool applied(const ClosedLoopPeriod& p) noexcept {
    sample.tau_applied = p.plant.applied_torque;
    metrics.add(sample);
    if (keep) {
      log.tau_applied.row(r) = p.plant.applied_torque.transpose().cast<float>();
      log.steps = r + 1;
    }
    log.simulated_steps = static_cast<int>(p.k + 1);
    failure = p.plant.status;
    failure_time = p.t;
    if (governor != nullptr) {
      scaling.add(p.scaling);
      // Done once the next period would start past the path's end (in whole periods, so an
      // unslowed run ends exactly where the ungoverned one does).
      path_done = governor->path_time_at(p.t + period) / period >= static_cast<double>(path_periods) - 1e-6;
    }
    return p.plant.status == ModelStatus::kOk && !path_done;  // a plant failure ends the run
  }
};

}  // namespace

SimulationLog simulate(Controller& controller, const Reference& reference, Plant& plant,
                       const SimulationOptions& options, const RunMetricsSettings& metrics_settings) {
  if (dynamic_cast<const TimeScaling*>(&reference) != nullptr) {
    // Only the loop advances a governor: given as the trajectory, it would be the nominal path.
    throw InvalidArgument("trajectory: a TimeScaling is advanced by the loop, not tracked as a trajectory; pass its path "
                          "and SimulationOptions::time_scaling (Python: time_scaling=...)");
  }
  const double duration = options.duration > 0.0 ? options.duration : reference.duration();
  if (!std::isfinite(duration) || duration <= 0.0) {
    throw InvalidArgument("duration: must be positive and finite");
  }
  const double period = plant.options().period;
  if (const double controller_period = controller.period(); controller_period != 0.0 && controller_period != period) {
    throw InvalidArgument("controller: its period T_e = " + shortest(controller_period) +
                          " s differs from the plant's period " + shortest(period) +
                          " s (PlantOptions::period); the loop has one control period, give both the same");
  }
  const long n_long = std::lround(duration / period);
  if (n_long < 1 || n_long > 100000000) throw InvalidArgument("duration: gives no or too many steps");
  std::optional<TimeScaling> governor;
  long periods = n_long;
  if (options.time_scaling) {
    governor.emplace(reference, plant.nominal_model(), period, *options.time_scaling);
    periods = std::lround(static_cast<double>(n_long) * options.time_scaling->max_time_factor);
    if (periods > 100000000) throw InvalidArgument("duration: with time_scaling.max_time_factor, gives too many steps");
  }
  const int n = static_cast<int>(periods);
  if (options.log_every < 1) throw InvalidArgument("log_every: must be an integer >= 1");
  const int every = options.log_every;
  const int rows = (n - 1) / every + 1;  // the periods k = 0, every, 2 every, ... below n

  SimulationLog log;
  log.period = period;
  log.log_every = every;
  for (LogMatrix* m : {&log.X_d, &log.q_d}) m->resize(rows, 4);
  for (LogMatrixF* m : {&log.X_error, &log.X_true_error, &log.q_error, &log.q_true_error, &log.qd, &log.tau, &log.tau_applied}) {
    m->resize(rows, 4);
  }
  log.iterations.resize(rows);
  log.iteration_bound.resize(rows);
  log.compute_us.resize(rows);
  log.cost.resize(rows);
  log.status.resize(rows);

  if (options.reset_plant) {
    // The plant's "X: ..." would blame an argument simulate does not have: the trajectory's
    // start is out of the true robot's reach (its params differ from the controller's model).
    try {
      plant.reset(reference.sample(0.0).X, Vec4::Zero());
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("trajectory: its start pose cannot be reached by the plant's robot (plant params): ") +
                            e.what());
    }
  }
  controller.reset();

  TimeScaling* g = governor ? &*governor : nullptr;
  SimulationHooks hooks(log, plant, reference, g, n_long, period, every, metrics_settings);

  const ClosedLoopEnd end = run_closed_loop(controller, &plant, reference, n, hooks, g);
  if (end.trip.tripped()) {  // the drives tripped: no torque from there on
    std::ostringstream msg;
    msg << "following-error trip at t = " << end.trip.time << " s: joint " << end.trip.joint + 1
        << " |q_d - q| = " << end.trip.following_error << " rad > following_error_limit " << end.trip.limit << " rad";
    log.error = msg.str();
    log.tripped = true;
    log.trip_time = end.trip.time;
  } else if (end.stopped && hooks.failure != ModelStatus::kOk) {  // not the governed path's end
    std::ostringstream msg;
    msg << "plant stopped at t = " << hooks.failure_time << " s: " << to_string(hooks.failure);
    log.error = msg.str();
  }
  RunMetricsAccumulator& metrics = hooks.metrics;
  if (end.fault_period >= 0) {
    log.faulted = true;
    log.fault_time = end.fault_time;
  }
  log.metrics = metrics.result();
  if (governor) {
    TimeScalingMetrics& ts = log.time_scaling = hooks.scaling.result();
    ts.completed = hooks.path_done;
    ts.nominal_duration_s = static_cast<double>(n_long) * period;
    ts.time_lost_s = ts.completed ? static_cast<double>(end.periods - n_long) * period : std::numeric_limits<double>::quiet_NaN();
    ts.planned_duration_s = governor->planned_time(ts.nominal_duration_s);  // of the part the run covers
    ts.time_optimal_duration_s = governor->time_optimal_time(ts.nominal_duration_s);
    if (!ts.completed && log.error.empty()) {
      std::ostringstream msg;
      msg << "time scaling: the path was not finished in max_time_factor = " << options.time_scaling->max_time_factor
          << " times its duration (at path time " << governor->path_time() << " of " << ts.nominal_duration_s << " s)";
      if (!governor->feasible()) {
        msg << "; the torque limit (with the margin) cannot hold the path from path time " << governor->hold_at()
            << " s on (gravity alone exceeds it), so the governor held the reference before it";
      }
      log.error = msg.str();
    }
  }
  log.compute_histogram = metrics.compute_histogram();
  if (log.faulted) {
    log.fault_reason = fault_reason(log, static_cast<int>(end.fault_period), end.fault_measurement, log.metrics.steps,
                                    controller.plausibility_limits());
  }
  return log;
}

TrackingMetrics tracking_metrics(const SimulationLog& log, bool use_true_state, int rows) {
  TrackingMetrics m;
  const int n = rows < 0 ? log.steps : std::min(rows, log.steps);
  if (n <= 0) throw InvalidArgument("log: has no samples");
  const LogMatrixF& eX = use_true_state ? log.X_true_error : log.X_error;
  const LogMatrixF& eq = use_true_state ? log.q_true_error : log.q_error;
  double tra = 0, rot = 0, joint = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::RowVector4d e = eX.row(k).cast<double>();
    tra += e.head<3>().squaredNorm();
    rot += e[3] * e[3];
    joint += eq.row(k).cast<double>().squaredNorm();
    m.max_abs_torque = std::max(m.max_abs_torque, static_cast<double>(log.tau_applied.row(k).cwiseAbs().maxCoeff()));
  }
  constexpr double kDeg = 180.0 / M_PI;
  m.rmse_tra_mm = 1e3 * std::sqrt(tra / n);
  m.rmse_rot_deg = kDeg * std::sqrt(rot / n);
  m.rmse_q_deg = kDeg * std::sqrt(joint / n);
  return m;
}

}  // namespace veloce
