#pragma once
//! Quintic rest-to-rest point-to-point trajectories and the paper's scenario (MODEL.md §6).

#include <vector>

#include <veloce/model.hpp>
#include <veloce/reference.hpp>

namespace veloce {

//! Timing of a point-to-point sequence.
struct PointToPointTiming {
  double move_time = 0.5;  //!< duration of each motion [s]
  double dwell = 0.5;      //!< rest after each motion [s]
};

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
  double duration() const noexcept override { return duration_; }

  const std::vector<Vec4>& waypoints() const noexcept { return waypoints_; }
  const PointToPointTiming& timing() const noexcept { return timing_; }

 private:
  Model model_;
  std::vector<Vec4> waypoints_;
  PointToPointTiming timing_;
  double duration_ = 0.0;
};

//! The waypoints of MODEL.md §6: S0 → W1, then W1 → … → W6 → W1 twice (13 motions).
std::vector<Vec4> paper_scenario_waypoints();

//! The paper's scenario: 13 motions of 0.5 s, each followed by 0.5 s of dwell (13 s).
PointToPointTrajectory paper_scenario(const Model& model = Model{});

}  // namespace veloce
