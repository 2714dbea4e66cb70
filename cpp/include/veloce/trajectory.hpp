#pragma once
//! Quintic rest-to-rest point-to-point trajectories and the scenarios: the paper's (docs/model.md
//! §7), pick-and-place cycles and a sampled contour (docs/scenarios.md).

#include <cmath>
#include <string>
#include <vector>

#include <veloce/model.hpp>
#include <veloce/reference.hpp>
#include <veloce/sampled_trajectory.hpp>

namespace veloce {

//! Timing of a point-to-point sequence.
struct PointToPointTiming {
  double move_time = 0.5;  //!< duration of each motion [s]
  double dwell = 0.5;      //!< rest after each motion [s]
};

//! The joint part of a Cartesian sample by the model: q = IK(X), q̇ = J_m Ẋ, q̈ = J_m Ẍ + J̇_m Ẋ.
//! A trajectory checks its points at construction, so this succeeds on them; on a failure the
//! joint part stays zero rather than NaN. With acceleration false, q̈ is left as it is (zero
//! in a Cartesian sample): Reference::sample_without_qdd.
ReferenceSample with_joint_part(const Model& model, ReferenceSample sample, bool acceleration = true) noexcept;

//! Straight-line Cartesian motions through waypoints[0] → waypoints[1] → …, each with the
//! quintic profile s(u) = 10u³ − 15u⁴ + 6u⁵ (zero velocity and acceleration at both ends),
//! followed by a dwell. Joint-space samples come from the model: q = IK(X), q̇ = J_m Ẋ,
//! q̈ = J_m Ẍ + J̇_m Ẋ. The robot is meant to start at rest at waypoints[0].
class PointToPointTrajectory final : public Reference {
 public:
  //! Throws InvalidArgument when there are fewer than two waypoints, a timing is not
  //! positive, or a waypoint or a point of a segment is unreachable or singular.
  PointToPointTrajectory(const Model& model, std::vector<Vec4> waypoints,
                         const PointToPointTiming& timing = PointToPointTiming{});

  ReferenceSample sample(double t) const noexcept override;
  ReferenceSample sample_cartesian(double t) const noexcept override;
  ReferenceSample sample_without_qdd(double t) const noexcept override;
  double duration() const noexcept override { return duration_; }

  const std::vector<Vec4>& waypoints() const noexcept { return waypoints_; }
  const PointToPointTiming& timing() const noexcept { return timing_; }

 private:
  Model model_;
  std::vector<Vec4> waypoints_;
  PointToPointTiming timing_;
  double duration_ = 0.0;
};

//! The waypoints of docs/model.md §7: S0 → W1, then W1 → … → W6 → W1 twice (13 motions).
std::vector<Vec4> paper_scenario_waypoints();

//! The paper's scenario: 13 motions of 0.5 s, each followed by 0.5 s of dwell (13 s).
PointToPointTrajectory paper_scenario(const Model& model = Model{});

//! The geometry of the pick-and-place cycle (docs/scenarios.md). Defaults: the classic
//! delta-robot cycle (up, across, down) scaled to the paper scenario's workspace.
struct PickAndPlaceOptions {
  double width = 0.200;             //!< pick-to-place distance along x, centred on the axis [m]
  double height = 0.050;            //!< lift above the pick and place height [m]
  double z = -0.650;                //!< pick and place height [m]
  double rotation = M_PI / 6.0;     //!< tool rotation α during the across move, there and back [rad]
  int cycles = 3;                   //!< pick → place → pick repetitions
  double dwell = 0.05;              //!< rest after each move [s]

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! Pick-and-place cycles: from rest at the pick point P = (−w/2, 0, z, 0), up by the height,
//! across to the place point while the tool turns by the rotation, down; then back the same
//! way; `cycles` times. Each of the 6 moves per cycle lasts move_time (the speed knob: the
//! peak acceleration grows as 1/move_time²). Throws InvalidArgument for a bad move_time or
//! options, or an unreachable or singular pose.
PointToPointTrajectory pick_and_place(const Model& model, double move_time,
                                      const PickAndPlaceOptions& options = PickAndPlaceOptions{});

//! A closed contour: an ellipse in x, y around the axis, with z and α varying along it.
struct ContourOptions {
  double radius_x = 0.080;            //!< semi-axis along x [m]
  double radius_y = 0.060;            //!< semi-axis along y [m]
  double z_center = -0.625;           //!< mean height [m]
  double z_amplitude = 0.020;         //!< z = z_center + z_amplitude sin(2θ) [m]
  double rotation_amplitude = M_PI / 6.0;  //!< α = rotation_amplitude sin θ [rad]
  int laps = 2;                       //!< times round the contour
  double lap_time = 2.0;              //!< mean duration of one lap [s]
  int samples_per_lap = 48;           //!< sampled points per lap handed to the spline

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The contour scenario: the ellipse of ContourOptions sampled at samples_per_lap points a
//! lap and passed through SampledTrajectory (rest end conditions). The angle θ(t) runs from
//! 0 to 2π laps with the quintic rest-to-rest profile over the whole duration laps·lap_time,
//! so the motion starts and ends at rest at (radius_x, 0, z_center, 0).
SampledTrajectory contour_scenario(const Model& model = Model{},
                                   const ContourOptions& options = ContourOptions{});

//! The peak Cartesian acceleration |(ẍ, ÿ, z̈)| of a reference, in units of g = 9.80665 m/s²,
//! sampled every `step` seconds over [0, duration]. Throws InvalidArgument for a step that is
//! not positive and finite or that gives more than 10⁸ samples.
double peak_acceleration_g(const Reference& reference, double step = 1e-4);

//! Standard gravity [m/s²].
inline constexpr double kStandardGravity = 9.80665;

}  // namespace veloce
