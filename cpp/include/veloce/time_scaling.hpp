#pragma once
//! The time-scaling governor: a motion that asks more torque than the drives have keeps its
//! path and slows down, instead of leaving the path and tripping (docs/time_scaling.md).
//!
//! The governor sits between a reference (the path, timed in its own "path time" s) and any
//! controller: the controller is given the path at the scaled time s(t), with 0 ≤ ṡ ≤ 1.
//! Along the path the nominal inverse dynamics is
//!
//!   Γ(s, ṡ, s̈) = a(s) s̈ + b(s) ṡ² + c(s),
//!     a = M(X) X',  b = M(X) X'' + N(X, X') X',  c = G(X)
//!
//! (X' = dX/ds, X'' = d²X/ds²: the path's own velocity and acceleration), so |Γ_i| ≤ L, with
//! L = (1 − margin) torque_limit, is a pair of linear constraints on (ṡ², s̈) per joint. At
//! construction the governor grids the path and computes, backwards from its end, the largest
//! ṡ² from which the rest of the path can still be followed within L (the controllable set of
//! time-optimal path parameterization, Pham and Pham 2018). In each period it then takes the
//! largest s̈ that keeps Γ within L, stays under that braking curve and never lets ṡ exceed 1:
//! it brakes in time, and returns to ṡ = 1 as soon as the path allows.
//!
//! advance() is the real-time part (noexcept, allocation-free, a bounded table look-up); the
//! closed loop (closed_loop.hpp) calls it once per period, before the controller's step.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <veloce/field_list.hpp>
#include <veloce/log_histogram.hpp>
#include <veloce/model.hpp>
#include <veloce/reference.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! Settings of the time-scaling governor.
struct TimeScalingSettings {
  //! The share of torque_limit kept for the feedback: the nominal torque of the scaled path
  //! stays within (1 − margin) torque_limit, in [0, 1) [-].
  double margin = 0.25;
  //! The controllers' output saturation the path must respect [N m] (Python: the controller's
  //! settings.torque_limit by default).
  double torque_limit = 8.0;
  //! Path time between the points of the governor's grid [s]: the finer, the closer the
  //! braking curve is to the exact one (the margin absorbs the rest); memory 120 B a point.
  double grid_step = 1e-3;
  //! Bound on |s̈| [1/s²]: how fast the path speed may change where the torque does not bound
  //! it (at rest points), so that the reference's acceleration has no large steps.
  double max_path_acceleration = 200.0;
  //! The longest a governed run may last, as a multiple of the path's duration [-]: the run
  //! ends there even if the path is not finished (a path the governor holds, for example).
  double max_time_factor = 4.0;

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The field list of TimeScalingSettings (field_list.hpp).
template <class S, class V, field_list_for<S, TimeScalingSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("margin", s.margin, field_doc("share of the torque limit kept for the feedback, in [0, 1) [-]"));
  v("torque_limit", s.torque_limit, field_doc("the controllers' output saturation the scaled path respects [N m]"));
  v("grid_step", s.grid_step, field_doc("path time between the governor's grid points [s]"));
  v("max_path_acceleration", s.max_path_acceleration,
    field_doc("bound on |s''| where the torque does not bound it [1/s^2]; inf: none").allow_infinity());
  v("max_time_factor", s.max_time_factor, field_doc("longest governed run, as a multiple of the path's duration [-]"));
}

//! What the governor did in one period.
enum class TimeScalingStatus {
  kNominal = 0,  //!< ṡ = 1, s̈ = 0: the reference as programmed
  kScaled,       //!< slowed down or speeding back up, the torque within the margin
  kSaturated,    //!< following the braking curve needs more torque than the margin leaves
  kHolding,      //!< the path ahead cannot be followed at any speed (gravity alone exceeds the limit): held
};

//! The one spelling of each TimeScalingStatus (to_string, the Python enum's names).
constexpr std::array<EnumName<TimeScalingStatus>, 4> enum_names(TimeScalingStatus) {
  return {{{"NOMINAL", TimeScalingStatus::kNominal},
           {"SCALED", TimeScalingStatus::kScaled},
           {"SATURATED", TimeScalingStatus::kSaturated},
           {"HOLDING", TimeScalingStatus::kHolding}}};
}

//! enum_name(status): "NOMINAL", "SCALED", ...
const char* to_string(TimeScalingStatus status) noexcept;

//! One period of the governor.
struct TimeScalingStep {
  TimeScalingStatus status = TimeScalingStatus::kNominal;
  double s = 0.0;       //!< path time at the period's start [s]
  double s_dot = 1.0;   //!< ṡ at the period's start [-]
  double s_ddot = 0.0;  //!< s̈ over the period [1/s]
  double compute_us = 0.0;  //!< wall time of advance() [µs]
};

//! TimeScalingStep's field list (field_list.hpp): TimeScaling.advance()'s dict in Python.
template <class S, class V, result_list_for<S, TimeScalingStep> = 0>
void visit_fields(S& s, V&& v) {
  v("status", s.status, field_doc("the period's TimeScalingStatus"));
  v("s", s.s, field_doc("path time at the period's start [s]"));
  v("s_dot", s.s_dot, field_doc("s' at the period's start [-]"));
  v("s_ddot", s.s_ddot, field_doc("s'' over the period [1/s]"));
  v("compute_us", s.compute_us, field_doc("wall time of advance() [us]"));
}

//! The reference `path` at the governed time s(t). The path must outlive the governor.
class TimeScaling final : public Reference {
 public:
  //! Grids the path and computes its braking curve (outside the real-time path). `model` is
  //! the controllers' nominal model, `period` the loop's T_e. Throws InvalidArgument for
  //! invalid settings or period, a path of no duration, or a path point the model cannot
  //! evaluate. A path the torque cannot hold (gravity alone above the limit) is not an error
  //! here: feasible() is false, and the governor holds before it (kHolding).
  TimeScaling(const Reference& path, const Model& model, double period, const TimeScalingSettings& settings = {});

  //! Starts over: s = 0 at the next advance(), ṡ = 1.
  void reset() noexcept;
  //! The governor's step for the period starting at t [s], t increasing over a run (the first
  //! call after reset() starts the path: s = 0 at that t). noexcept, allocation-free, constant
  //! time.
  TimeScalingStep advance(double t) noexcept;

  //! The path at s(t): X = X(s), Ẋ = X' ṡ, Ẍ = X'' ṡ² + X' s̈ (and the joint part alike), with
  //! s(t) extrapolated from the last advance() at constant s̈ (ṡ kept in [0, 1]), so a
  //! controller's prediction sees the scaled motion. While ṡ = 1 and s̈ = 0 this is the path's
  //! own sample at t − time_lost(), bit for bit.
  ReferenceSample sample(double t) const noexcept override;
  ReferenceSample sample_cartesian(double t) const noexcept override;
  ReferenceSample sample_without_qdd(double t) const noexcept override;
  //! The planned duration: the path's, plus the time the governor plans to lose on it with
  //! its margin (planned_duration()).
  double duration() const noexcept override { return planned_duration_; }

  const Reference& path() const noexcept { return *path_; }
  const TimeScalingSettings& settings() const noexcept { return settings_; }
  double period() const noexcept { return period_; }

  //! The path time reached at the last advance() [s], and the time lost t − s there [s].
  double path_time() const noexcept { return t_ - lag_; }
  double time_lost() const noexcept { return lag_; }
  double path_speed() const noexcept { return s_dot_; }
  //! s(t) as sample() extrapolates it from the last advance() [s].
  double path_time_at(double t) const noexcept;
  //! True when the path can be followed to its end within the limit (with the margin).
  bool feasible() const noexcept { return hold_at_ == std::numeric_limits<double>::infinity(); }
  //! The path time the governor holds before when !feasible() [s]; +inf otherwise.
  double hold_at() const noexcept { return hold_at_; }
  //! The scaled path's duration, planned offline on the grid with the margin (the governor's
  //! own profile, up to its per-period discretization) [s]; +inf when it holds.
  double planned_duration() const noexcept { return planned_duration_; }
  //! The time-optimal bound: the shortest duration of the path at ṡ ≤ 1 with the full torque
  //! limit (no margin, no s̈ bound) on the same nominal model and grid [s]; +inf if infeasible.
  double time_optimal_duration() const noexcept { return time_optimal_duration_; }
  //! The planned and the time-optimal time to reach path time s (a part of the path) [s].
  double planned_time(double s) const noexcept;
  double time_optimal_time(double s) const noexcept;
  //! The largest ṡ from which the rest of the path can be followed within the margin's limit,
  //! at path time s [-] (the braking curve, interpolated; 0 where the governor holds).
  double max_path_speed(double s) const noexcept;
  //! The nominal torque a(s) s̈ + b(s) ṡ² + c(s) the scaled path needs, from the grid [N m].
  Vec4 nominal_torque(double s, double s_dot, double s_ddot) const noexcept;

  //! One grid point: the coefficients of the nominal torque along the path.
  struct PathPoint {
    Vec4 a = Vec4::Zero(), b = Vec4::Zero(), c = Vec4::Zero();
  };

 private:
  // s(t), ṡ(t), s̈(t) extrapolated from the last advance().
  void scaled_time(double t, double& s, double& s_dot, double& s_ddot) const noexcept;
  ReferenceSample scaled(const ReferenceSample& n, double s_dot, double s_ddot, bool acceleration) const noexcept;
  // The path's sample (by one of its three samplers) at s(t), scaled.
  using Sampler = ReferenceSample (Reference::*)(double) const noexcept;
  ReferenceSample governed(double t, Sampler sampler, bool acceleration) const noexcept;
  PathPoint point_at(double s) const noexcept;
  double braking_curve(double s) const noexcept;  // max ṡ² at s

  const Reference* path_;
  TimeScalingSettings settings_;
  double period_;
  double step_;  // grid spacing in path time [s]
  std::vector<PathPoint> points_;
  std::vector<double> controllable_;  // max ṡ² at each grid point; 0 from where it holds
  std::vector<double> planned_time_, optimal_time_;  // the forward passes' time at each grid point
  double hold_at_ = std::numeric_limits<double>::infinity();
  double planned_duration_ = 0.0;
  double time_optimal_duration_ = 0.0;
  // The governor's state at its last advance(): t, t − s, ṡ, s̈.
  bool started_ = false;
  double t_ = 0.0, lag_ = 0.0, s_dot_ = 1.0, s_ddot_ = 0.0;
};

//! What the governor did over a run.
struct TimeScalingMetrics {
  bool enabled = false;            //!< a governor ran (the rest is its figures; defaults without)
  bool completed = true;           //!< the path's end was reached within the run
  double nominal_duration_s = 0.0; //!< the path's own duration (what was to be covered) [s]
  double time_lost_s = 0.0;        //!< the run's end time minus nominal_duration_s, when completed [s]
  double planned_duration_s = 0.0;       //!< TimeScaling::planned_time() of the covered path time [s]
  double time_optimal_duration_s = 0.0;  //!< TimeScaling::time_optimal_time() of it: the bound [s]
  double min_path_speed = 1.0;     //!< min ṡ over the run [-]
  double slowed_share = 0.0;       //!< share of periods with ṡ < 1 [-]
  double saturated_share = 0.0;    //!< share of periods in TimeScalingStatus::kSaturated [-]
  long holding_steps = 0;          //!< periods in TimeScalingStatus::kHolding
  //! advance()'s wall time: median, 99th percentile (nearest rank, LogHistogram) and max [µs]
  //! (NaN without steps)
  double compute_p50_us = 0.0, compute_p99_us = 0.0, compute_max_us = 0.0;
};

//! TimeScalingMetrics' field list (field_list.hpp): SimResult.time_scaling in Python and the
//! harness report's "time_scaling" object are written from it.
template <class S, class V, result_list_for<S, TimeScalingMetrics> = 0>
void visit_fields(S& s, V&& v) {
  v("enabled", s.enabled, field_doc("a governor ran (the rest is its figures; defaults without)"));
  v("completed", s.completed, field_doc("the path's end was reached within the run"));
  v("nominal_duration_s", s.nominal_duration_s, field_doc("the path's own duration [s]"));
  v("time_lost_s", s.time_lost_s, field_doc("the run's end time minus nominal_duration_s (NaN: not completed) [s]"));
  v("planned_duration_s", s.planned_duration_s, field_doc("TimeScaling.planned_time() of the covered path [s]"));
  v("time_optimal_duration_s", s.time_optimal_duration_s, field_doc("TimeScaling.time_optimal_time() of it [s]"));
  v("min_path_speed", s.min_path_speed, field_doc("min s' over the run [-]"));
  v("slowed_share", s.slowed_share, field_doc("share of periods with s' < 1 [-]"));
  v("saturated_share", s.saturated_share, field_doc("share of periods SATURATED [-]"));
  v("holding_steps", s.holding_steps, field_doc("periods HOLDING"));
  v("compute_p50_us", s.compute_p50_us, field_doc("median wall time of advance() [us]"));
  v("compute_p99_us", s.compute_p99_us, field_doc("99th percentile of it [us]"));
  v("compute_max_us", s.compute_max_us, field_doc("max of it [us]"));
}

//! Sums the governor's steps: add() once per period (noexcept, allocation-free).
class TimeScalingAccumulator {
 public:
  void add(const TimeScalingStep& step) noexcept;
  //! The figures so far; the durations and time lost are the caller's (it knows the run).
  TimeScalingMetrics result() const noexcept;

 private:
  long steps_ = 0, slowed_ = 0, saturated_ = 0, holding_ = 0;
  double min_speed_ = 1.0, max_us_ = 0.0;
  LogHistogram compute_us_;
};

//! The distance of a position from the path's translation: Newton's method on
//! |p(σ) − position|² from σ (updated to the nearest point found), kept within `window` of
//! path time of the start and inside the path. An upper bound on the exact distance (a local
//! minimum, or the start where the path rests), exact where the path is smooth and near [m].
double path_distance(const Reference& path, const Vec3& position, double& sigma, double window) noexcept;

}  // namespace veloce
