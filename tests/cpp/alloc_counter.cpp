#include "alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace {
thread_local std::size_t g_allocations = 0;

void* counted_alloc(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace urbanflight::testing {

std::size_t allocation_count() noexcept { return g_allocations; }
AllocationScope::AllocationScope() noexcept : start_(g_allocations) {}
AllocationScope::~AllocationScope() = default;
std::size_t AllocationScope::allocations() const noexcept { return g_allocations - start_; }

}  // namespace urbanflight::testing
