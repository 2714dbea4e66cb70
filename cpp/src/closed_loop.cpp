#include <veloce/closed_loop.hpp>

namespace veloce {

FollowingErrorTrip following_error_trip(const PlantOptions& options, const Vec4& q_desired,
                                        const Vec4& q_measured) noexcept {
  FollowingErrorTrip trip;
  if (!options.trips()) return trip;
  Eigen::Index joint = 0;
  const double following = (q_desired - q_measured).cwiseAbs().maxCoeff(&joint);
  if (following > options.following_error_limit) {  // false for NaN: a bad reading is the controller's fault check's
    trip.joint = static_cast<int>(joint);
    trip.following_error = following;
    trip.limit = options.following_error_limit;
  }
  return trip;
}

}  // namespace veloce
