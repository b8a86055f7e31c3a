#include "alloc_counter.hpp"

#include <Eigen/Core>

#include <cstdlib>
#include <new>

#if defined(URBANFLIGHT_WRAP_MALLOC)
// The linker (-Wl,--wrap=malloc ...) sends every malloc call in the objects of this binary
// to __wrap_malloc and makes __real_malloc the C library's (or a sanitizer's) malloc.
extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t n);
void* __real_aligned_alloc(std::size_t alignment, std::size_t n);
int __real_posix_memalign(void** p, std::size_t alignment, std::size_t n);
void* __real_memalign(std::size_t alignment, std::size_t n);
}
#endif

namespace {
thread_local std::size_t g_new_calls = 0;
thread_local std::size_t g_malloc_calls = 0;

void* raw_malloc(std::size_t n) noexcept {
#if defined(URBANFLIGHT_WRAP_MALLOC)
  return __real_malloc(n);
#else
  return std::malloc(n);
#endif
}

void* counted_new(std::size_t n) {
  ++g_new_calls;
  if (void* p = raw_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}

void* counted_aligned_new(std::size_t n, std::align_val_t al) {
  ++g_new_calls;
  const std::size_t a =
      static_cast<std::size_t>(al) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(al);
  void* p = nullptr;
#if defined(URBANFLIGHT_WRAP_MALLOC)
  const int rc = __real_posix_memalign(&p, a, n == 0 ? 1 : n);
#else
  const int rc = posix_memalign(&p, a, n == 0 ? 1 : n);
#endif
  if (rc == 0 && p != nullptr) return p;
  throw std::bad_alloc();
}
}  // namespace

#if defined(URBANFLIGHT_WRAP_MALLOC)
extern "C" {
void* __wrap_malloc(std::size_t n) {
  ++g_malloc_calls;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  ++g_malloc_calls;
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t n) {
  ++g_malloc_calls;
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t n) {
  ++g_malloc_calls;
  return __real_aligned_alloc(alignment, n);
}
int __wrap_posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  ++g_malloc_calls;
  return __real_posix_memalign(p, alignment, n);
}
void* __wrap_memalign(std::size_t alignment, std::size_t n) {
  ++g_malloc_calls;
  return __real_memalign(alignment, n);
}
}
#endif

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, std::align_val_t al) { return counted_aligned_new(n, al); }
void* operator new[](std::size_t n, std::align_val_t al) { return counted_aligned_new(n, al); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace urbanflight::testing {

std::size_t allocation_count() noexcept { return g_new_calls; }
std::size_t malloc_call_count() noexcept { return g_malloc_calls; }

std::size_t eigen_forbidden_count() noexcept {
#if defined(URBANFLIGHT_EIGEN_MALLOC_GUARD)
  return ::urbanflight_eigen_guard::forbidden_allocations;
#else
  return 0;
#endif
}

bool eigen_guard_enabled() noexcept {
#if defined(URBANFLIGHT_EIGEN_MALLOC_GUARD) && defined(EIGEN_RUNTIME_NO_MALLOC)
  return true;
#else
  return false;
#endif
}

bool malloc_wrapped() noexcept {
#if defined(URBANFLIGHT_WRAP_MALLOC)
  return true;
#else
  return false;
#endif
}

AllocationScope::AllocationScope() noexcept
    : new_start_(g_new_calls),
      malloc_start_(g_malloc_calls),
      eigen_start_(eigen_forbidden_count()),
      eigen_was_allowed_(true) {
#if defined(EIGEN_RUNTIME_NO_MALLOC)
  eigen_was_allowed_ = Eigen::internal::is_malloc_allowed();
  Eigen::internal::set_is_malloc_allowed(false);
#endif
}

AllocationScope::~AllocationScope() {
#if defined(EIGEN_RUNTIME_NO_MALLOC)
  Eigen::internal::set_is_malloc_allowed(eigen_was_allowed_);
#endif
}

std::size_t AllocationScope::new_calls() const noexcept { return g_new_calls - new_start_; }
std::size_t AllocationScope::malloc_calls() const noexcept { return g_malloc_calls - malloc_start_; }
std::size_t AllocationScope::eigen_forbidden() const noexcept {
  return eigen_forbidden_count() - eigen_start_;
}
std::size_t AllocationScope::allocations() const noexcept {
  return new_calls() + malloc_calls() + eigen_forbidden();
}

}  // namespace urbanflight::testing
