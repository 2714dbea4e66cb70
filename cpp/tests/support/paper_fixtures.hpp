#pragma once
//! The nominal model and the paper's scenario, built once per test binary and shared by the
//! controller tests (building the scenario samples its whole path, so once is enough).

#include <veloce/model.hpp>
#include <veloce/trajectory.hpp>

namespace veloce::testing {

inline const Model& model() {
  static const Model m;
  return m;
}

inline const PointToPointTrajectory& scenario() {
  static const PointToPointTrajectory t = paper_scenario(model());
  return t;
}

}  // namespace veloce::testing
