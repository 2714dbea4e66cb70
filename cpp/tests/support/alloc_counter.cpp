#include "alloc_counter.hpp"

#include <cstddef>
#include <cstdlib>

// glibc's own entry points, exported for exactly this kind of interposition.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* ptr);
}

namespace {
thread_local int active_counters = 0;
thread_local long allocations = 0;

inline void note_allocation() noexcept {
  if (active_counters > 0) ++allocations;
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* ptr, std::size_t size) {
  note_allocation();
  return __libc_realloc(ptr, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* ptr) { __libc_free(ptr); }
}

namespace veloce::testing {

AllocationCounter::AllocationCounter() noexcept : start_(allocations) { ++active_counters; }
AllocationCounter::~AllocationCounter() { --active_counters; }
long AllocationCounter::count() const noexcept { return allocations - start_; }
long counted_allocations() noexcept { return allocations; }

}  // namespace veloce::testing
