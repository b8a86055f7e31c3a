// The one wind interface every field implements (paper Section III.B).
//
// A field gives, at time t and ENU position r:
//   velocity      w(t, r)             [m/s], ENU
//   velocity_rate dw/dt at fixed r    [m/s^2], ENU (the local time derivative)
//   angular       omega_c = curl(w)/2 [rad/s], ENU: the air angular velocity
//                 that enters omega_a = omega - omega_c (the paper's "vorticity")
//
// Stochastic fields (Dryden) hold state: advance() moves it to time t for an
// observer moving with velocity v (frozen turbulence is sampled along the
// flight path). sample() is const and cheap; neither allocates nor throws.
#pragma once

#include <cstddef>

#include "urbanflight/core/types.hpp"

namespace urbanflight {

struct WindSample {
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 velocity_rate_mps2 = Vec3::Zero();
  Vec3 angular_velocity_radps = Vec3::Zero();
};

// Thread safety: sample() is const. Fields without state (constant, urban, grid, sums of
// them) may be sampled concurrently; a field whose advance() changes state (Dryden, a sum
// holding one) must not be advanced or sampled from two threads at once.
class WindField {
 public:
  virtual ~WindField() = default;
  virtual WindSample sample(double t_s, const Vec3& position_m) const noexcept = 0;
  // Moves internal state (if any) to time t_s; observer_velocity_mps is the
  // inertial velocity of whoever samples the field. Deterministic fields ignore it.
  virtual void advance(double t_s, const Vec3& position_m, const Vec3& observer_velocity_mps) noexcept {
    (void)t_s;
    (void)position_m;
    (void)observer_velocity_mps;
  }
  // Back to the state at t = 0 (same seed, same realisation).
  virtual void reset() noexcept {}
  // For SumWind's bounds on a tree of sums, without RTTI (the core builds with -fno-rtti,
  // docs/build.md): the nesting depth of sums this field is (0: not a sum) and the plain
  // fields it reaches (1: itself).
  virtual int sum_depth() const noexcept { return 0; }
  virtual std::size_t sum_leaves() const noexcept { return 1; }
};

// Uniform, steady wind with an optional uniform air angular velocity.
class ConstantWind final : public WindField {
 public:
  ConstantWind() = default;
  explicit ConstantWind(const Vec3& velocity_mps, const Vec3& angular_velocity_radps = Vec3::Zero())
      : velocity_(velocity_mps), angular_velocity_(angular_velocity_radps) {}
  WindSample sample(double, const Vec3&) const noexcept override {
    WindSample s;
    s.velocity_mps = velocity_;
    s.angular_velocity_radps = angular_velocity_;
    return s;
  }
  const Vec3& velocity() const noexcept { return velocity_; }
  const Vec3& angular_velocity() const noexcept { return angular_velocity_; }

 private:
  Vec3 velocity_ = Vec3::Zero();
  Vec3 angular_velocity_ = Vec3::Zero();
};

}  // namespace urbanflight
