// Trajectory tracking: position loop -> attitude command -> command filter ->
// baseline PID (+ adaptive augmentation) -> thrust and torque for the allocator.
//
// Position loop (beyond the paper, which commands attitude open loop):
//   f_des = a_ref - K_p e_p - K_d e_v - K_i e_ip - g - s_v_hat      [m/s^2, ENU]
// (s_v_hat only in adaptive mode; the baseline autopilot knows no drag
// estimate). Attitude command: e3 = f_des/|f_des| tilt-limited to max_tilt,
// x_b = (y_c x e3)/|.| with y_c = [-sin psi_ref, cos psi_ref, 0] so that the
// ZYX yaw equals the reference yaw (no side-slip as planned), y_b = e3 x x_b.
// The Euler command passes a 2nd-order command filter whose states give
// E_com' and E_com'' exactly. Total thrust from the altitude loop.
// step() is noexcept, allocates nothing and holds the last output on bad input.
#pragma once

#include "urbanflight/control/adaptive_augmentation.hpp"
#include "urbanflight/control/baseline_pid.hpp"
#include "urbanflight/control/reference.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

enum class ControlMode : int { kBaseline = 0, kAdaptive = 1 };

struct PositionLoopParams {
  double kp_per_s2 = 1.0;   // horizontal position gain
  double kd_per_s = 1.8;    // horizontal velocity gain (zeta 0.9)
  double ki_per_s3 = 0.15;  // horizontal integral (both modes, like a typical autopilot)
  double integral_limit_m_s = 5.0;
  // Limit of the tilt *command* (the angle of f_des from the vertical). The vehicle's
  // attitude overshoots a saturated command by a few degrees (slow baseline gains,
  // allocator saturation scaling the roll/pitch torque), so default_tracking_params sets
  // it kTiltCommandMargin below the vehicle's max_tilt_rad: the flown tilt stays within
  // the vehicle's limit. When the limit binds, the horizontal part of f_des is scaled
  // down and the vertical part kept (altitude first).
  double max_tilt_rad = 0.7853981633974483;  // 45 deg
  double command_filter_natural_freq_radps = 20.0;
  double command_filter_damping = 1.0;
  Status validate() const noexcept;
};

struct TrackingControllerParams {
  ControlMode mode = ControlMode::kAdaptive;
  PositionLoopParams position{};
  BaselineGains baseline_true{};     // what the autopilot really has (simulation truth)
  BaselineGains baseline_nominal{};  // what the augmentation assumes at start
  AugmentationParams augmentation{};
};

// Margin of the tilt command below the vehicle's tilt limit (docs/control.md): the
// overshoot of the attitude loop at a saturated command measured in the Monte Carlo
// campaigns (up to ~3 deg at 0.5x baseline gains with allocator saturation) plus 1 deg.
inline constexpr double kTiltCommandMargin = 4.0 * kPi / 180.0;

// The default set for a vehicle: nominal baseline gains, true = scale x nominal, tilt
// command limited to vehicle.max_tilt_rad - kTiltCommandMargin (at least half the limit).
TrackingControllerParams default_tracking_params(const VehicleParams& vehicle, ControlMode mode,
                                                 double baseline_gain_scale = 1.0) noexcept;

struct ControllerInput {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  Quat attitude = Quat::Identity();
  Vec3 body_rate_radps = Vec3::Zero();
  double rotor_speed_sum_radps = 0.0;
  Vec3 drag_accel_mps2 = Vec3::Zero();            // s_v_hat, ENU
  Vec3 drag_angular_accel_radps2 = Vec3::Zero();  // s_w_hat, FLU
  ReferenceSample reference{};
  bool saturated = false;  // AllocationResult.saturated of the previous step
  // The thrust and torque the rotors produce now (from rotor speeds, as ESC telemetry
  // gives them), for the augmentation's gain identification; unknown: the gradient law.
  bool applied_known = false;
  double applied_thrust_n = 0.0;
  Vec3 applied_torque_nm = Vec3::Zero();
};

struct ControllerOutput {
  double thrust_n = 0.0;
  Vec3 torque_nm = Vec3::Zero();
  Vec3 euler_rad = Vec3::Zero();
  Vec3 euler_com_rad = Vec3::Zero();       // filtered command the attitude loop tracks
  Vec3 euler_com_raw_rad = Vec3::Zero();   // from the position loop, before the filter
  Vec3 desired_accel_mps2 = Vec3::Zero();  // f_des
  bool tilt_limited = false;
  bool input_rejected = false;
  BaselineOutput baseline{};
  AugmentationOutput augmentation{};
};

// Thread safety: not safe to share; step() updates the position loop, the baseline, the
// augmentation and the allocator it owns. One instance per control loop.
class TrackingController {
 public:
  Status configure(const VehicleParams& vehicle, const TrackingControllerParams& params,
                   double dt_s) noexcept;
  void reset() noexcept;
  Status step(const ControllerInput& in, ControllerOutput* out) noexcept;
  const ControllerOutput& last() const noexcept { return out_; }
  const TrackingControllerParams& params() const noexcept { return params_; }

 private:
  VehicleParams vehicle_{};
  TrackingControllerParams params_{};
  BaselineController baseline_{};
  AdaptiveAugmentation augmentation_{};
  double dt_s_ = 0.001;
  bool configured_ = false;
  bool first_ = true;
  Vec3 e_ip_ = Vec3::Zero();
  Vec3 filt_e_ = Vec3::Zero();  // command filter state: E_f, E_f'
  Vec3 filt_rate_ = Vec3::Zero();
  ControllerOutput out_{};
};

}  // namespace urbanflight
