// Eigen's own heap guard for the real-time tests, force-included (-include) into
// every translation unit of the library and of urbanflight_tests when
// URBANFLIGHT_EIGEN_MALLOC_GUARD is ON (the default of a test build; CMakeLists.txt).
//
// EIGEN_RUNTIME_NO_MALLOC makes Eigen call check_that_malloc_is_allowed() before each
// heap allocation of a dynamic matrix; AllocationScope (alloc_counter.hpp) turns
// Eigen::internal::set_is_malloc_allowed(false) on for its lifetime. Eigen reports a
// forbidden allocation through eigen_assert, which NDEBUG (a Release build) compiles
// out, so eigen_assert is redefined here to count the forbidden allocations instead
// of aborting; every other Eigen assertion keeps its Release behaviour (ignored).
#pragma once

#include <cstddef>
#include <cstring>

#define EIGEN_RUNTIME_NO_MALLOC 1

namespace urbanflight_eigen_guard {
// Forbidden Eigen heap allocations seen on this thread (inline: one per program).
inline thread_local std::size_t forbidden_allocations = 0;
inline void record_failure(const char* expression) noexcept {
  if (std::strstr(expression, "heap allocation is forbidden") != nullptr) ++forbidden_allocations;
}
// constexpr: Eigen asserts inside constexpr functions; a passing check stays a constant expression.
constexpr void on_assert(bool ok, const char* expression) noexcept {
  if (!ok) record_failure(expression);
}
}  // namespace urbanflight_eigen_guard

#define eigen_assert(x) ::urbanflight_eigen_guard::on_assert(static_cast<bool>(x), #x)
