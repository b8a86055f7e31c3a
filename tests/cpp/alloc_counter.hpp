// Counting allocator for real-time tests. Three independent counters, all per thread:
//  * operator new / new[] (plain and aligned) are replaced in the test binary;
//  * malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign are wrapped at
//    link time (-Wl,--wrap=..., tests/cpp/CMakeLists.txt) for every object linked into
//    urbanflight_tests, including the static library: Eigen's dynamic matrices and any
//    std::malloc in a real-time path are counted (glibc's malloc hooks are gone);
//  * Eigen's own guard (EIGEN_RUNTIME_NO_MALLOC, eigen_malloc_guard.hpp): while an
//    AllocationScope is alive Eigen::internal::set_is_malloc_allowed(false) is in force
//    and every dynamic Eigen allocation is counted as forbidden.
// AllocationScope::allocations() is the sum of the three, counted on this thread while
// the scope is alive. AllocationScopes nest; the Eigen flag is process-wide, so scopes
// are for single-threaded tests.
#pragma once

#include <cstddef>

namespace urbanflight::testing {

std::size_t allocation_count() noexcept;       // operator new calls on this thread
std::size_t malloc_call_count() noexcept;      // malloc-family calls on this thread (not via new)
std::size_t eigen_forbidden_count() noexcept;  // Eigen allocations while forbidden, this thread
bool eigen_guard_enabled() noexcept;           // built with URBANFLIGHT_EIGEN_MALLOC_GUARD
bool malloc_wrapped() noexcept;                // linked with the malloc wrappers

class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  // Heap allocations made on this thread since the scope began (all three counters).
  std::size_t allocations() const noexcept;
  std::size_t new_calls() const noexcept;
  std::size_t malloc_calls() const noexcept;
  std::size_t eigen_forbidden() const noexcept;

 private:
  std::size_t new_start_, malloc_start_, eigen_start_;
  bool eigen_was_allowed_;
};

}  // namespace urbanflight::testing
