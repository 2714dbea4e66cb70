// The test helpers must be able to fail: the allocation counter sees a real allocation.
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "alloc_counter.hpp"

namespace {

TEST(AllocationCounter, SeesOperatorNewAndEigenDynamicMatrices) {
  veloce::testing::AllocationCounter counter;
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(counter.count(), 1);
  Eigen::MatrixXd m(8, 8);
  m.setZero();
  EXPECT_EQ(counter.count(), 2);
  std::vector<double> v(100);
  EXPECT_EQ(counter.count(), 3);
  EXPECT_EQ(*p + static_cast<int>(m(0, 0) + v[0]), 3);
}

TEST(AllocationCounter, CountsNothingForFixedSizeWork) {
  veloce::testing::AllocationCounter counter;
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d b = a * a + a;
  EXPECT_EQ(counter.count(), 0);
  EXPECT_DOUBLE_EQ(b(0, 0), 2.0);
}

}  // namespace
