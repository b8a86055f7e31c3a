// Status results: errors are values in C++ (ruckig/PX4 style), exceptions in Python.
//
// A Status carries a code and a short message that names the offending field
// and its value. The message lives in a fixed buffer so that creating, copying
// and returning a Status never allocates: real-time paths may return one.
#pragma once

#include <array>
#include <cstddef>

namespace urbanflight {

enum class StatusCode : int {
  kOk = 0,
  kInvalidInput = -1,  // a field is out of its domain (non-finite, wrong sign, bad shape, ...)
  kInfeasible = -2,    // the request is valid but cannot be met within the limits
  kNotConverged = -3,  // an iteration hit its bound
  kNumerical = -4,     // a numerical failure (singular matrix, NaN produced internally)
};

const char* to_string(StatusCode code) noexcept;

class Status {
 public:
  static constexpr std::size_t kMessageCapacity = 224;

  constexpr Status() noexcept : code_(StatusCode::kOk), message_{} {}

  static Status ok() noexcept { return Status(); }
  // printf-style message; truncated to kMessageCapacity - 1 characters.
  static Status make(StatusCode code, const char* fmt, ...) noexcept
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;
  // "<field> = <value>: <requirement>", the form every validate() uses.
  static Status invalid(const char* field, double value, const char* requirement) noexcept;

  bool is_ok() const noexcept { return code_ == StatusCode::kOk; }
  explicit operator bool() const noexcept { return is_ok(); }
  StatusCode code() const noexcept { return code_; }
  const char* message() const noexcept { return message_.data(); }

 private:
  StatusCode code_;
  std::array<char, kMessageCapacity> message_;
};

// The two field checks every validate() needs: "<field> = <value>: must be finite and > 0 (>= 0)".
Status require_positive(const char* field, double value) noexcept;
Status require_nonnegative(const char* field, double value) noexcept;

// Early return of a non-ok Status from a function that returns Status.
#define URBANFLIGHT_RETURN_IF_ERROR(expr)       \
  do {                                          \
    ::urbanflight::Status uf_status_ = (expr);  \
    if (!uf_status_.is_ok()) return uf_status_; \
  } while (false)

}  // namespace urbanflight
