#pragma once
//! EXPECT_EIGEN_NEAR: compares two Eigen objects coefficient-wise and prints both on failure.

#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace veloce::testing {

template <class A, class B>
::testing::AssertionResult eigen_near(const char* a_expr, const char* b_expr, const char*,
                                      const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << a_expr << " and " << b_expr << " differ in size: "
                                         << a.rows() << "x" << a.cols() << " vs " << b.rows()
                                         << "x" << b.cols();
  }
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol && a.allFinite() && b.allFinite()) return ::testing::AssertionSuccess();
  std::ostringstream msg;
  msg << a_expr << " and " << b_expr << " differ by " << err << " > " << tol << "\n"
      << a_expr << " =\n" << a << "\n" << b_expr << " =\n" << b;
  return ::testing::AssertionFailure() << msg.str();
}

}  // namespace veloce::testing

#define EXPECT_EIGEN_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::veloce::testing::eigen_near, a, b, tol)
#define ASSERT_EIGEN_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::veloce::testing::eigen_near, a, b, tol)
