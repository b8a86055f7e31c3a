// Private to src/power: the check a sampled time axis must pass (discharge, drawn power).
#pragma once

#include <cmath>

#include "urbanflight/core/status.hpp"

namespace urbanflight::detail {

// time_s[k] finite and non-decreasing; the first bad sample is named. Allocation-free.
inline Status check_time_series(const double* time_s, int n) noexcept {
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(time_s[k]))
      return Status::make(StatusCode::kInvalidInput, "time_s[%d] = %g: must be finite", k, time_s[k]);
    if (k > 0 && time_s[k] < time_s[k - 1])
      return Status::make(StatusCode::kInvalidInput, "time_s[%d] = %g: must be non-decreasing (previous %g)",
                          k, time_s[k], time_s[k - 1]);
  }
  return Status::ok();
}

}  // namespace urbanflight::detail
