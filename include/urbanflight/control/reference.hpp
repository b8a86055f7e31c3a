// The reference the tracking controller follows: a plain sample struct, an
// interface any trajectory can implement, and a tabulated form (uniform time
// grid, linear interpolation) through which Python hands over any trajectory.
#pragma once

#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight {

struct ReferenceSample {
  Vec3 position_m = Vec3::Zero();  // ENU
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 acceleration_mps2 = Vec3::Zero();
  Vec3 jerk_mps3 = Vec3::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  // Optional attitude reference from the planner (logged; the controller
  // derives its attitude command from the position loop).
  bool has_attitude = false;
  Vec3 euler_rad = Vec3::Zero();
  Vec3 body_rate_radps = Vec3::Zero();
};

// Thread safety: sample() is const; the implementations here keep no state between calls,
// so it may run concurrently once the reference is built.
class ReferenceTrajectory {
 public:
  virtual ~ReferenceTrajectory() = default;
  virtual double duration() const = 0;
  // Sample at t (clamped to [0, duration]); must not allocate or throw.
  virtual void sample(double t_s, ReferenceSample* out) const noexcept = 0;
};

// Samples on t_k = k dt, k = 0..n-1. Rows are N x 3 (row-major arrays of 3 n
// doubles); yaw and yaw rate n values. Construction allocates; sample() does not.
class TabulatedReference final : public ReferenceTrajectory {
 public:
  TabulatedReference() = default;
  // euler / body_rate may be null (no attitude reference).
  Status assign(double dt_s, int n, const double* position, const double* velocity,
                const double* acceleration, const double* jerk, const double* yaw, const double* yaw_rate,
                const double* euler = nullptr, const double* body_rate = nullptr);
  double duration() const override { return n_ > 1 ? (n_ - 1) * dt_s_ : 0.0; }
  void sample(double t_s, ReferenceSample* out) const noexcept override;
  int size() const noexcept { return n_; }
  double dt_s() const noexcept { return dt_s_; }

 private:
  double dt_s_ = 0.0;
  int n_ = 0;
  bool has_attitude_ = false;
  std::vector<double> data_;  // per sample: p v a j (12), yaw, yaw rate, euler (3), body rate (3)
};

// Constant hover reference at a point with a yaw.
class HoverReference final : public ReferenceTrajectory {
 public:
  HoverReference(const Vec3& position_m, double yaw_rad, double duration_s)
      : position_(position_m), yaw_(yaw_rad), duration_(duration_s) {}
  double duration() const override { return duration_; }
  void sample(double, ReferenceSample* out) const noexcept override {
    *out = ReferenceSample{};
    out->position_m = position_;
    out->yaw_rad = yaw_;
  }

 private:
  Vec3 position_;
  double yaw_;
  double duration_;
};

}  // namespace urbanflight
