#include <veloce/harness/scenario.hpp>

#include <cmath>
#include <vector>

namespace veloce::harness {

PointToPointTrajectory harness_scenario(const Model& model, double duration_s) {
  // paper_scenario_waypoints() is S0, W1, then (W2 … W6, W1) twice: the loop is [2, 8).
  const std::vector<Vec4> paper = paper_scenario_waypoints();
  const PointToPointTiming timing{};
  const double motion = timing.move_time + timing.dwell;
  std::vector<Vec4> points(paper.begin(), paper.begin() + 2);
  while (static_cast<double>(points.size() - 1) * motion < duration_s || points.size() < paper.size()) {
    for (std::size_t i = 2; i < 8; ++i) points.push_back(paper[i]);
  }
  return PointToPointTrajectory(model, std::move(points), timing);
}

}  // namespace veloce::harness
