#pragma once
//! What the controller tracks in the harness: the paper's scenario, its periodic part
//! repeated so that a long run never settles into a hold (which would flatter the TET).

#include <veloce/model.hpp>
#include <veloce/trajectory.hpp>

namespace veloce::harness {

//! S0 → W1, then W1 → W2 → … → W6 → W1 repeated until the trajectory lasts at least
//! duration_s (0.5 s moves, 0.5 s dwells, as paper_scenario()).
PointToPointTrajectory harness_scenario(const Model& model, double duration_s);

}  // namespace veloce::harness
