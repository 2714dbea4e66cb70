#include "alloc_counter.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

// Two layers, so that the count holds under every build:
//
// 1. Every replaceable form of operator new and delete (plain, array, nothrow, aligned, sized)
//    is defined here, counts, and allocates with malloc / aligned_alloc. Without this an
//    allocator that does not route operator new through malloc (AddressSanitizer's, which
//    the issue found reading 0) would escape the count.
// 2. The C allocation functions are counted: in a plain build by interposing malloc & co.
//    (glibc exports __libc_malloc for exactly this); under AddressSanitizer, whose malloc must
//    stay in place to check the heap, by its allocation hooks instead.
//
// operator new counts itself and then allocates through the uncounted raw_* functions, so
// each allocation counts once, whichever layer sees it first.

#if defined(__SANITIZE_ADDRESS__)
#define VELOCE_ALLOC_COUNTER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VELOCE_ALLOC_COUNTER_ASAN 1
#endif
#endif

#ifdef VELOCE_ALLOC_COUNTER_ASAN
// The sanitizer runtime's hook API (<sanitizer/allocator_interface.h>, which Debian's g++ does
// not install): called on every allocation and deallocation of its allocator.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

namespace {
thread_local int active_counters = 0;
thread_local long allocations = 0;
thread_local long frees = 0;
// Set while operator new/delete is inside the C allocator, so that ASan's hook does not count
// the same allocation a second time.
thread_local int in_operator = 0;

inline void note_allocation() noexcept {
  if (active_counters > 0) ++allocations;
}
inline void note_deallocation() noexcept {
  if (active_counters > 0) ++frees;
}
}  // namespace

#ifdef VELOCE_ALLOC_COUNTER_ASAN

namespace {
// Called through volatile pointers: the compiler knows malloc and free touch none of our
// variables and would otherwise move the in_operator guard's increment past them (or drop it),
// so that the hook would count operator new/delete's allocation a second time.
void* (*volatile asan_malloc)(std::size_t) = &std::malloc;
int (*volatile asan_memalign)(void**, std::size_t, std::size_t) = &posix_memalign;
void (*volatile asan_free)(void*) = &std::free;

void* raw_malloc(std::size_t size) noexcept { return asan_malloc(size); }
void* raw_aligned(std::size_t alignment, std::size_t size) noexcept {
  void* p = nullptr;
  return asan_memalign(&p, alignment < sizeof(void*) ? sizeof(void*) : alignment, size) == 0 ? p : nullptr;
}
void raw_free(void* p) noexcept { asan_free(p); }

void malloc_hook(const volatile void*, std::size_t) {
  if (in_operator == 0) note_allocation();
}
void free_hook(const volatile void* p) {
  if (p != nullptr && in_operator == 0) note_deallocation();
}

// Installed before main, ahead of any counter.
const int hooks_installed = __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook);
}  // namespace

#else  // a plain (or UBSan-only) build: interpose the C allocator

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* ptr);
}

namespace {
void* raw_malloc(std::size_t size) noexcept { return __libc_malloc(size); }
void* raw_aligned(std::size_t alignment, std::size_t size) noexcept { return __libc_memalign(alignment, size); }
void raw_free(void* p) noexcept { __libc_free(p); }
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
void free(void* ptr) {
  if (ptr != nullptr) note_deallocation();
  __libc_free(ptr);
}
}

#endif

// --- operator new / delete, every replaceable form ---------------------------------------

namespace {
struct InOperator {
  InOperator() noexcept { ++in_operator; }
  ~InOperator() { --in_operator; }
  InOperator(const InOperator&) = delete;
  InOperator& operator=(const InOperator&) = delete;
};

void* counted_new(std::size_t size, std::size_t alignment) noexcept {
  note_allocation();
  const InOperator guard;
  if (size == 0) size = 1;
  return alignment > alignof(std::max_align_t) ? raw_aligned(alignment, size) : raw_malloc(size);
}

void* counted_new_or_throw(std::size_t size, std::size_t alignment) {
  void* p = counted_new(size, alignment);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void counted_delete(void* p) noexcept {
  if (p == nullptr) return;
  note_deallocation();
  const InOperator guard;
  raw_free(p);
}
}  // namespace

void* operator new(std::size_t size) { return counted_new_or_throw(size, 0); }
void* operator new[](std::size_t size) { return counted_new_or_throw(size, 0); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size, 0); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size, 0); }
void* operator new(std::size_t size, std::align_val_t a) { return counted_new_or_throw(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) {
  return counted_new_or_throw(size, static_cast<std::size_t>(a));
}
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new(size, static_cast<std::size_t>(a));
}

void operator delete(void* p) noexcept { counted_delete(p); }
void operator delete[](void* p) noexcept { counted_delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }

namespace veloce::testing {

AllocationCounter::AllocationCounter() noexcept : start_(allocations), start_free_(frees) {
  ++active_counters;
}
AllocationCounter::~AllocationCounter() { --active_counters; }
long AllocationCounter::count() const noexcept { return allocations - start_; }
long AllocationCounter::deallocations() const noexcept { return frees - start_free_; }
long counted_allocations() noexcept { return allocations; }
bool counts_through_sanitizer_hooks() noexcept {
#ifdef VELOCE_ALLOC_COUNTER_ASAN
  return hooks_installed != 0;
#else
  return false;
#endif
}

}  // namespace veloce::testing
