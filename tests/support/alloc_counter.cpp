#include "alloc_counter.hpp"

#include <cerrno>
#include <cstdlib>
#include <new>

// Counting every heap allocation made on the calling thread while an AllocationScope is active.
//
// In normal builds the C allocator itself is interposed (malloc, calloc, realloc, memalign,
// posix_memalign, aligned_alloc, forwarding to glibc's __libc_* entry points), so allocations that
// bypass operator new are counted too: Eigen's aligned_malloc calls std::malloc. Under
// AddressSanitizer and ThreadSanitizer the sanitizer owns malloc (interposing it again crashes the
// program before main), so only operator new is counted there; the zero-allocation tests get their
// full strength from the normal build.

namespace {
thread_local int g_depth = 0;
thread_local std::size_t g_count = 0;
inline void count_one() {
  if (g_depth > 0) ++g_count;
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HOV_COUNT_IN_OPERATOR_NEW 1
#else
#define HOV_COUNT_IN_OPERATOR_NEW 0
extern "C" {
void* __libc_malloc(std::size_t);
void __libc_free(void*);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  count_one();
  return __libc_malloc(size);
}
void free(void* p) { __libc_free(p); }
void* calloc(std::size_t n, std::size_t size) {
  count_one();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_one();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_one();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace {
void* counted_alloc(std::size_t size) {
  if (HOV_COUNT_IN_OPERATOR_NEW) count_one();
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void* counted_aligned_alloc(std::size_t size, std::align_val_t align) {
  if (HOV_COUNT_IN_OPERATOR_NEW) count_one();
  const std::size_t a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return counted_alloc(size); }
void* operator new[](std::size_t size) { return counted_alloc(size); }
void* operator new(std::size_t size, std::align_val_t align) { return counted_aligned_alloc(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) { return counted_aligned_alloc(size, align); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (HOV_COUNT_IN_OPERATOR_NEW) count_one();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  if (HOV_COUNT_IN_OPERATOR_NEW) count_one();
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace hov::test {
AllocationScope::AllocationScope() : start_(g_count) { ++g_depth; }
AllocationScope::~AllocationScope() { --g_depth; }
std::size_t AllocationScope::count() const { return g_count - start_; }
std::size_t allocations_while_counting() { return g_count; }
bool counts_malloc() { return HOV_COUNT_IN_OPERATOR_NEW == 0; }
}  // namespace hov::test
