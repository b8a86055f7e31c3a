// Per-object locks of the binding layer (thread safety of the stateful objects).
//
// A call that releases the GIL and touches an object's state takes that object's own
// mutex (and the mutexes of the stateful wind fields it reads) after releasing the GIL,
// so concurrent calls on one object serialise and the result equals some sequential
// order, while calls on independent objects run in parallel: there is no global lock.
// Mutexes are always taken in address order (no lock-order deadlock), and no code holds
// one of them while it waits for the GIL.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <mutex>

#include "urbanflight/wind/sum.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight::bindings {

// Mixed into the binding-side class of each stateful object.
struct Lockable {
  mutable std::mutex mutex;
};

// The set of mutexes one call needs, locked together in address order.
class LockSet {
 public:
  // One object + every distinct stateful leaf of a Sum tree (at most SumWind::kMaxLeaves).
  static constexpr std::size_t kCapacity = SumWind::kMaxLeaves + 4;

  void add(const Lockable* l) noexcept {
    if (l == nullptr) return;
    for (std::size_t i = 0; i < n_; ++i)
      if (m_[i] == &l->mutex) return;
    if (n_ < kCapacity) m_[n_++] = &l->mutex;
  }
  // The stateful fields of `field` (itself, or the leaves of a Sum, recursively).
  void add_wind(const WindField* field) noexcept {
    if (field == nullptr) return;
    add(dynamic_cast<const Lockable*>(field));
    if (const auto* sum = dynamic_cast<const SumWind*>(field))
      for (std::size_t i = 0; i < sum->size(); ++i) add_wind(sum->field(i));
  }
  void lock() noexcept {
    std::sort(m_.begin(), m_.begin() + static_cast<std::ptrdiff_t>(n_));
    for (std::size_t i = 0; i < n_; ++i) m_[i]->lock();
  }
  void unlock() noexcept {
    for (std::size_t i = n_; i-- > 0;) m_[i]->unlock();
  }

 private:
  std::array<std::mutex*, kCapacity> m_{};
  std::size_t n_ = 0;
};

// Holds a LockSet locked for a scope (take it after releasing the GIL).
class ScopedLocks {
 public:
  explicit ScopedLocks(LockSet set) noexcept : set_(set) { set_.lock(); }
  ~ScopedLocks() { set_.unlock(); }
  ScopedLocks(const ScopedLocks&) = delete;
  ScopedLocks& operator=(const ScopedLocks&) = delete;

 private:
  LockSet set_;
};

}  // namespace urbanflight::bindings
