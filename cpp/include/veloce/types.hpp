#pragma once
//! Fixed-size Eigen types used throughout veloce-rt. Every hot path uses these, so no
//! call on the real-time path touches the heap.

#include <Eigen/Core>

namespace veloce {

constexpr double kDefaultPeriod = 1e-4;  //!< T_e of Table II [s]: 10 kHz

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat34 = Eigen::Matrix<double, 3, 4>;

template <class S>
using Vec3T = Eigen::Matrix<S, 3, 1>;
template <class S>
using Vec4T = Eigen::Matrix<S, 4, 1>;
template <class S>
using Mat4T = Eigen::Matrix<S, 4, 4>;

}  // namespace veloce
