#include "urbanflight/control/reference.hpp"

#include <algorithm>
#include <cmath>

#include "urbanflight/core/rotation.hpp"

namespace urbanflight {
namespace {
constexpr int kStride = 20;
}

Status TabulatedReference::assign(double dt_s, int n, const double* position, const double* velocity,
                                  const double* acceleration, const double* jerk, const double* yaw,
                                  const double* yaw_rate, const double* euler, const double* body_rate) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return Status::invalid("reference.dt_s", dt_s, "must be > 0");
  if (n < 1) return Status::invalid("reference.n", n, "must be >= 1");
  if (!position || !velocity || !acceleration || !jerk || !yaw || !yaw_rate)
    return Status::make(StatusCode::kInvalidInput,
                        "reference: position, velocity, acceleration, "
                        "jerk, yaw and yaw_rate are required");
  std::vector<double> d(static_cast<std::size_t>(n) * kStride, 0.0);
  const bool att = euler != nullptr && body_rate != nullptr;
  double yaw_prev = 0.0;
  for (int k = 0; k < n; ++k) {
    double* row = d.data() + static_cast<std::size_t>(k) * kStride;
    for (int i = 0; i < 3; ++i) {
      row[i] = position[3 * k + i];
      row[3 + i] = velocity[3 * k + i];
      row[6 + i] = acceleration[3 * k + i];
      row[9 + i] = jerk[3 * k + i];
      if (att) {
        row[14 + i] = euler[3 * k + i];
        row[17 + i] = body_rate[3 * k + i];
      }
    }
    // Unwrap the yaw so that interpolation never crosses the +-pi cut the long way.
    const double y = (k == 0) ? yaw[0] : yaw_prev + wrap_angle(yaw[k] - yaw_prev);
    row[12] = y;
    row[13] = yaw_rate[k];
    yaw_prev = y;
    for (int i = 0; i < kStride; ++i)
      if (!std::isfinite(row[i]))
        return Status::make(StatusCode::kInvalidInput, "reference: sample %d is not finite", k);
  }
  data_.swap(d);
  dt_s_ = dt_s;
  n_ = n;
  has_attitude_ = att;
  return Status::ok();
}

void TabulatedReference::sample(double t_s, ReferenceSample* out) const noexcept {
  *out = ReferenceSample{};
  if (n_ == 0) return;
  double u = std::isfinite(t_s) ? t_s / dt_s_ : 0.0;
  u = std::clamp(u, 0.0, double(n_ - 1));
  int k = static_cast<int>(u);
  if (k >= n_ - 1) k = std::max(n_ - 2, 0);
  const double a = (n_ == 1) ? 0.0 : u - k;
  const double* r0 = data_.data() + static_cast<std::size_t>(k) * kStride;
  const double* r1 = (n_ == 1) ? r0 : r0 + kStride;
  auto lerp = [&](int i) { return (1.0 - a) * r0[i] + a * r1[i]; };
  auto lerp3 = [&](int i) { return Vec3(lerp(i), lerp(i + 1), lerp(i + 2)); };
  out->position_m = lerp3(0);
  out->velocity_mps = lerp3(3);
  out->acceleration_mps2 = lerp3(6);
  out->jerk_mps3 = lerp3(9);
  out->yaw_rad = wrap_angle(lerp(12));
  out->yaw_rate_radps = lerp(13);
  out->has_attitude = has_attitude_;
  if (has_attitude_) {
    out->euler_rad = lerp3(14);
    out->body_rate_radps = lerp3(17);
  }
}

}  // namespace urbanflight
