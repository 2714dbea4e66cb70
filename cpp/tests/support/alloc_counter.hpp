#pragma once
//! Counts heap allocations made by the current thread, to prove a call allocates nothing.
//!
//! Linking alloc_counter.cpp replaces every form of operator new and delete (plain, array,
//! nothrow, aligned, sized) with counting versions, and counts the C allocator too: in a plain
//! build by interposing malloc, calloc, realloc and the aligned allocators; under
//! AddressSanitizer (which must keep its own malloc) through its allocation hooks. The count
//! thus covers Eigen, the standard library and our own code alike, in every build.

namespace veloce::testing {

//! Allocations (and deallocations) seen on this thread while at least one counter is alive.
class AllocationCounter {
 public:
  AllocationCounter() noexcept;
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  //! Allocations made on this thread since construction.
  long count() const noexcept;
  //! Deallocations (free, operator delete of a non-null pointer) on this thread since construction.
  long deallocations() const noexcept;

 private:
  long start_;
  long start_free_;
};

//! Total allocations counted on this thread while any counter was alive.
long counted_allocations() noexcept;

//! True when the C allocator is counted through the sanitizer's hooks (an ASan build).
bool counts_through_sanitizer_hooks() noexcept;

}  // namespace veloce::testing
