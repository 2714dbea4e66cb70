#pragma once
//! Counts heap allocations made by the current thread, to prove a call allocates nothing.
//!
//! Linking alloc_counter.cpp interposes malloc, calloc, realloc, the aligned allocators
//! and thereby operator new (libstdc++ calls malloc) for the whole executable, so the
//! count covers Eigen, the standard library and our own code alike.

namespace veloce::testing {

//! Allocations seen on this thread while at least one counter is alive.
class AllocationCounter {
 public:
  AllocationCounter() noexcept;
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  //! Allocations made on this thread since construction.
  long count() const noexcept;

 private:
  long start_;
};

//! Total allocations counted on this thread while any counter was alive.
long counted_allocations() noexcept;

}  // namespace veloce::testing
