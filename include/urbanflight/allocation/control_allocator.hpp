// Control allocation: total thrust and body torques to rotor thrusts for any
// layout (the paper's ref. [15] step), with priorities under saturation and
// failed rotors (PX4 control_allocator style: saturation is a reported value).
//
// Unsaturated: f = B_a^+ w, the minimum-norm solution over the active rotors
// (B_a: allocation matrix with failed columns removed), so B f = w exactly.
// Saturated, in priority order:
//   1. roll and pitch torque, scaled by the largest s in [0, 1] for which some
//      collective thrust keeps every rotor in range;
//   2. total thrust, as close to the command as the range left allows;
//   3. yaw torque, scaled by the largest k in [0, 1] that keeps the range.
// The part of the wrench that could not be produced is reported.
#pragma once

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

struct AllocationResult {
  RotorVector rotor_thrust_n;       // per rotor; failed rotors get 0
  Vec4 allocated = Vec4::Zero();    // [f_T, tau_x, tau_y, tau_z] that B f produces
  Vec4 unallocated = Vec4::Zero();  // commanded minus allocated
  bool saturated = false;           // a rotor limit was active
  double roll_pitch_scale = 1.0;    // s of step 1
  double yaw_scale = 1.0;           // k of step 3
  bool yaw_controllable = true;     // false when the active rotors cannot produce yaw torque
};

// Thread safety: not safe to share; set_rotor_failed() rebuilds the mixer that allocate()
// reads. One allocator per control loop.
class ControlAllocator {
 public:
  ControlAllocator() = default;

  Status configure(const VehicleParams& vehicle) noexcept;

  // Marks rotor i failed (its thrust forced to 0) or healthy again. Returns
  // kInfeasible (and keeps the change) when the remaining rotors cannot give
  // four independent axes; yaw is then given up first. With fewer still (thrust,
  // roll and pitch not independent) the allocation is the minimum-norm least-squares
  // one: finite, in range, the rest reported as unallocated.
  Status set_rotor_failed(int rotor, bool failed) noexcept;
  bool rotor_failed(int rotor) const noexcept { return failed_[rotor]; }
  int active_rotor_count() const noexcept;

  // Allocates the wrench. Non-finite input: returns kInvalidInput and leaves
  // `out` holding the last good result (held output). No allocation, no throw.
  Status allocate(double thrust_n, const Vec3& torque_nm, AllocationResult* out) noexcept;

  const AllocationResult& last() const noexcept { return last_; }
  const AllocationMatrix& matrix() const noexcept { return b_; }

  // The largest total thrust [N] the active rotors give with zero roll and pitch torque
  // (and zero yaw torque while yaw is controllable) along the
  // allocator's collective direction u (the thrust column of the pseudo-inverse over the
  // active rotors): min over active rotors with u_i > 0 of rotor_thrust_max_n / u_i. Up to
  // it allocate(T, 0) is unsaturated; beyond it a rotor exceeds its range. 0 when no
  // active rotor lifts (or before configure()). What a mission derates its thrust limit
  // to after a rotor failure.
  double max_balanced_thrust_n() const noexcept;
  // False when the active rotors cannot produce yaw torque (yaw is given up).
  bool yaw_controllable() const noexcept { return yaw_controllable_; }

 private:
  void rebuild() noexcept;

  VehicleParams vehicle_{};
  AllocationMatrix b_;                                               // full 4 x n
  Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxRotors, 4> pinv_;  // n x 4, zero rows for failed rotors
  std::array<bool, kMaxRotors> failed_{};
  bool yaw_controllable_ = true;
  bool roll_pitch_controllable_ = true;
  // Thrust, roll/pitch (norm) and yaw magnitudes beyond which a command is limited
  // before the allocation (1e3 times what the rotors can produce).
  double command_bound_[3] = {1e150, 1e150, 1e150};
  bool configured_ = false;
  AllocationResult last_{};
};

}  // namespace urbanflight
