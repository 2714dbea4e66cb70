#pragma once
//! Random poses and velocities inside the test workspace of the issue:
//! |x|, |y| <= 0.15 m, z in [-0.72, -0.52] m, |α| <= 45°.

#include <cmath>
#include <random>

#include <veloce/types.hpp>

namespace veloce::testing {

inline Vec4 random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-0.15, 0.15), z(-0.72, -0.52), a(-M_PI / 4, M_PI / 4);
  return Vec4(xy(rng), xy(rng), z(rng), a(rng));
}

inline Vec4 random_velocity(std::mt19937_64& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec4(u(rng), u(rng), u(rng), 5.0 * u(rng));
}

}  // namespace veloce::testing
