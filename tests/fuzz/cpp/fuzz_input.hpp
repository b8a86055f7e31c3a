// Decoding fuzz bytes into planner / vehicle / power inputs, and the checks the
// harnesses share. Each value is read as a mode byte plus payload: most modes
// give a value in the field's sane range (so the fuzzer reaches the numeric
// code behind validation), the rest give the edge cases validation must reject
// or survive (NaN, +-inf, 0, negative, huge, subnormal, raw bit patterns).
// Reading past the end gives zeros, so every byte string is a valid input.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight::fuzz {

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
    return v;
  }
  std::uint64_t u64() { return (static_cast<std::uint64_t>(u32()) << 32) | u32(); }
  // Uniform in [0, 1].
  double unit() { return u32() / 4294967295.0; }
  int int_in(int lo, int hi) { return lo + static_cast<int>(byte() % static_cast<unsigned>(hi - lo + 1)); }
  bool flag() { return (byte() & 1) != 0; }

  // A double that is usually in [lo, hi] and sometimes an edge case.
  double number(double lo, double hi) {
    const std::uint8_t mode = byte();
    if (mode < 200) return lo + (hi - lo) * unit();
    switch (mode % 11) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity();
      case 2:
        return -std::numeric_limits<double>::infinity();
      case 3:
        return 0.0;
      case 4:
        return -0.0;
      case 5:
        return -(lo + (hi - lo) * unit()) - 1e-3;
      case 6:
        return lo;
      case 7:
        return hi;
      case 8:
        return std::numeric_limits<double>::denorm_min();
      case 9:
        return (unit() - 0.5) * 1e12;
      default: {
        const std::uint64_t bits = u64();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
    }
  }
  Vec3 vec(double lo, double hi) {
    const double x = number(lo, hi);
    const double y = number(lo, hi);
    const double z = number(lo, hi);
    return Vec3(x, y, z);
  }
  std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A property the harness checks failed: print it and abort (libFuzzer records the
// input as a crash; the corpus replay test fails).
[[noreturn]] inline void fail(const char* what, const char* detail = "") {
  std::fprintf(stderr, "fuzz property violated: %s %s\n", what, detail);
  std::abort();
}
inline void check(bool ok, const char* what, const char* detail = "") {
  if (!ok) fail(what, detail);
}

// A non-ok Status must be one of the documented error codes with a message.
inline void check_error_status(const Status& s) {
  check(s.code() == StatusCode::kInvalidInput || s.code() == StatusCode::kInfeasible ||
            s.code() == StatusCode::kNotConverged || s.code() == StatusCode::kNumerical,
        "error status has an unknown code", s.message());
  check(std::strlen(s.message()) > 0, "error status has an empty message");
}

}  // namespace urbanflight::fuzz
