// The test helpers must be able to fail: the allocation counter sees every kind of allocation,
// in every build (plain, ASan, UBSan), so "zero allocations" is evidence.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "alloc_counter.hpp"

namespace {

// Keeps the compiler from eliding a new/delete pair (allowed since C++14).
template <class T>
T* escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
  return p;
}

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
  EXPECT_EQ(counter.deallocations(), 0);
  EXPECT_DOUBLE_EQ(b(0, 0), 2.0);
}

struct alignas(64) Wide {
  double x[8];
};

TEST(AllocationCounter, SeesEveryFormOfOperatorNewAndDelete) {
  veloce::testing::AllocationCounter counter;
  delete escape(new int(1));                                    // plain (sized delete)
  delete[] escape(new int[5]);                                  // array
  delete escape(new (std::nothrow) int(2));                     // nothrow
  delete[] escape(new (std::nothrow) int[3]);                   // nothrow array
  delete escape(new Wide());                                    // aligned (sized, aligned delete)
  delete[] escape(new Wide[2]);                                 // aligned array
  Wide* w = escape(new (std::nothrow) Wide());                  // aligned nothrow
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(w) % 64, 0U);
  delete w;
  void* raw = ::operator new(16, std::align_val_t{128});        // explicit aligned form
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(raw) % 128, 0U);
  ::operator delete(raw, std::align_val_t{128});
  ::operator delete(escape(::operator new(24)), std::size_t{24});  // explicit sized delete
  EXPECT_EQ(counter.count(), 9);
  EXPECT_EQ(counter.deallocations(), 9);
}

TEST(AllocationCounter, SeesTheCAllocator) {
  veloce::testing::AllocationCounter counter;
  void* a = escape(std::malloc(32));
  void* b = escape(std::calloc(4, 8));
  a = escape(std::realloc(a, 4096));
  void* c = escape(std::aligned_alloc(64, 128));
  std::free(a);
  std::free(b);
  std::free(c);
  EXPECT_EQ(counter.count(), 4);
  EXPECT_GE(counter.deallocations(), 3);  // ASan reports realloc as a free and a malloc
}

TEST(AllocationCounter, SeesStandardLibraryAllocations) {
  veloce::testing::AllocationCounter counter;
  std::string s(200, 'x');  // beyond the small-string buffer
  auto shared = std::make_shared<std::vector<int>>(10);
  EXPECT_GE(counter.count(), 3);
  EXPECT_EQ(s.size() + shared->size(), 210U);
}

TEST(AllocationCounter, CountsOnlyThisThreadWhileAlive) {
  const long before = veloce::testing::counted_allocations();
  delete escape(new int(7));  // no counter alive: not counted
  EXPECT_EQ(veloce::testing::counted_allocations(), before);
}

}  // namespace
