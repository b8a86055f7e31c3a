// Counting allocator for real-time tests: the test binary replaces the global
// operator new/delete (alloc_counter.cpp) and counts calls made on this thread
// while an AllocationScope is alive.
#pragma once

#include <cstddef>

namespace urbanflight::testing {

std::size_t allocation_count() noexcept;

class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  // Heap allocations made on this thread since the scope began.
  std::size_t allocations() const noexcept;

 private:
  std::size_t start_;
};

}  // namespace urbanflight::testing
