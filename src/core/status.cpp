#include "urbanflight/core/status.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace urbanflight {

const char* to_string(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidInput:
      return "invalid input";
    case StatusCode::kInfeasible:
      return "infeasible";
    case StatusCode::kNotConverged:
      return "not converged";
    case StatusCode::kNumerical:
      return "numerical";
  }
  return "unknown";
}

Status Status::make(StatusCode code, const char* fmt, ...) noexcept {
  Status s;
  s.code_ = code;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(s.message_.data(), s.message_.size(), fmt, args);
  va_end(args);
  return s;
}

Status Status::invalid(const char* field, double value, const char* requirement) noexcept {
  return make(StatusCode::kInvalidInput, "%s = %.9g: %s", field, value, requirement);
}

Status require_positive(const char* field, double value) noexcept {
  if (std::isfinite(value) && value > 0.0) return Status::ok();
  return Status::invalid(field, value, "must be finite and > 0");
}

Status require_nonnegative(const char* field, double value) noexcept {
  if (std::isfinite(value) && value >= 0.0) return Status::ok();
  return Status::invalid(field, value, "must be finite and >= 0");
}

}  // namespace urbanflight
