// Predictor-based adaptive estimation of the drag (paper Section VII, ref. [16]),
// drag-coefficient identification, and wind / air angular velocity recovered
// from the drag estimate (ERRATA 18). Derivations: docs/control.md.
//
// Translational (ENU), v_tilde = v_hat - v:
//   v_hat' = (f_T/m) R e3 + g + s_v_hat - a_v v_tilde
//   s_v_hat' = -g_v v_tilde                 (projected onto |s_v_hat,i| <= bound)
// so for a constant drag s_v the error obeys s^2 + a_v s + g_v (a_v = 2 zeta w_n,
// g_v = w_n^2) and s_v_hat = g_v / (s^2 + a_v s + g_v) s_v. The rate of the
// estimate is the adaptive law itself, not a numerical derivative.
// Rotational (FLU) likewise with
//   w_hat' = J^-1(-w x J w + J_m w_m wbar + tau) + s_w_hat - a_w (w_hat - w).
//
// Drag coefficients: scalar recursive least squares per body axis with
// forgetting, run only while the air-relative velocity (rate) is known, e.g.
// in still air (v_a = R^T v) or with an airspeed sensor; held otherwise.
//
// Wind, per body axis, from s_i = -(c_i/m) v_a,i |v_a,i| (ERRATA 18):
//   v_a,i = -sgn_eps(s_i) sqrt(m |s_i| / c_i),  w = v - R v_a^B,
// regularised as v_a,i = -sqrt(m/c_i) s_i / (s_i^2 + eps_i^2)^(1/4), whose
// derivative is finite at s_i = 0; axes with |v_a,i| below a threshold are
// flagged weakly observable. Air angular velocity likewise from J s_w and c_tau.
//
// Air angular velocity and drag torque (docs/control.md, section 1, "Air angular velocity
// observer"): the drag torque -c_tau o omega_a |omega_a| of the air-relative rate
// omega_a = omega - R^T omega_c is mostly the vehicle's own rotation, which the gyro
// measures; only the air's angular velocity omega_c (world) is unknown and slow. A second
// rotational predictor with the drag model,
//   w_m' = J^-1(-w x J w + J_m w_m wbar + tau + tau_D(omega_c_hat)) - a_w (w_m - w),
// adapts omega_c_hat by the gradient of its error through the model's sensitivity
// d tau_D / d omega_c = D R^T, D = diag(2 c_tau |omega_a|):
//   omega_c_hat' = -gamma_c R D J^-1 (w_m - w)
// (with the exact secant D this is the Lyapunov gradient of V = |e|^2/2 +
// |omega_c_tilde|^2/(2 gamma_c), V' = -a_w |e|^2; |omega_a| is floored smoothly at
// observable_air_rate_radps, since at omega_a_hat = 0 the slope vanishes and the estimate
// could never leave it: the drag is monotone, so the floored D still descends). The rotor
// torque is extrapolated over the step (1.5 tau_k - 0.5 tau_k-1: the rotors move during it).
// The drag torque estimate is the model at omega_c_hat: no inversion of a torque, so no
// square-root or sign-function spikes. omega_c is observable along a body axis only while
// |omega_a,i| is not small (the drag's slope vanishes at zero air rate: in coordinated
// flight with the vehicle turning with the air, nothing is seen); there the estimate is
// held and air_rate_observable[i] is false.
//
// Weight error (docs/power.md, section 6): a mass or thrust-coefficient error enters
// the predictor as s_m = eps (f_T/m) R e3 with eps = m_model / m_true - 1, along the
// thrust axis, where in hover it is indistinguishable from a body-z drag: inverted as
// drag it reads as a strong vertical wind. eps_hat is a running average (window
// weight_error_time_constant_s) of the body-z drag not explained by the drag model at
// the last wind estimate with its vertical part removed, i.e. a vertical wind that
// persists longer than the window is taken for a weight error (the observability
// limit). The wind inversion uses s_body - eps_hat (f_T/m) e3; s_v_hat itself (what the
// controller and the planner's thrust use) keeps the whole drag.
//
// update() is noexcept, allocates nothing and rejects non-finite input by
// holding the last good output (flag input_rejected) and returning kInvalidInput.
#pragma once

#include <array>

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

struct DragEstimatorParams {
  // Error dynamics s^2 + 2 zeta w_n s + w_n^2 of each filter.
  double translational_natural_freq_radps = 12.0;
  double translational_damping = 0.9;
  double rotational_natural_freq_radps = 15.0;
  double rotational_damping = 0.9;
  // Projection bounds |s_i| <= bound on the adapted drag accelerations.
  double drag_accel_bound_mps2 = 25.0;
  double drag_angular_accel_bound_radps2 = 25.0;
  // Drag-coefficient identification (RLS per axis) and its projection bounds.
  double rls_forgetting = 0.9995;  // per update (1 kHz: ~2 s memory)
  double rls_initial_covariance = 10.0;
  double rls_min_airspeed_mps = 1.0;  // no update below this per-axis air speed
  double rls_min_air_rate_radps = 0.2;
  double drag_coeff_min = 1e-3;  // N/(m/s)^2 and N m/(rad/s)^2
  double drag_coeff_max = 10.0;
  // Wind recovery: eps of the smooth sign as an air speed, and the observability threshold.
  double regularisation_airspeed_mps = 0.3;
  double observable_airspeed_mps = 1.0;
  double regularisation_air_rate_radps = 0.05;
  double observable_air_rate_radps = 0.2;
  // Air angular velocity observer: learning rate gamma_c and bound on |omega_c_hat,i|.
  double air_rate_learning_rate = 30000.0;
  double air_rate_bound_radps = 5.0;
  // Weight-error estimate: averaging window (0: off) and bound on |eps|; updated only while
  // the thrust acceleration is above half of g (the rotors carry the vehicle).
  double weight_error_time_constant_s = 10.0;
  double weight_error_bound = 0.5;

  Status validate() const noexcept;
};

struct EstimatorMeasurement {
  Vec3 velocity_mps = Vec3::Zero();     // ENU, inertial
  Quat attitude = Quat::Identity();     // world_q_body
  Vec3 body_rate_radps = Vec3::Zero();  // FLU (gyro)
  double thrust_n = 0.0;                // total rotor thrust applied (from rotor speeds)
  Vec3 torque_nm = Vec3::Zero();        // rotor torque applied, FLU
  double rotor_speed_sum_radps = 0.0;   // omega_m = sum_i spin_i Omega_i
  // Optional truth for drag-coefficient identification (still air or air data).
  bool air_velocity_known = false;
  Vec3 air_velocity_body_mps = Vec3::Zero();  // v_a^B
  bool air_rate_known = false;
  Vec3 air_rate_body_radps = Vec3::Zero();  // omega_a
};

struct EstimatorOutput {
  DisturbanceEstimate disturbance;                // ENU, for the planner
  Vec3 drag_accel_body_mps2 = Vec3::Zero();       // R^T s_v_hat
  Vec3 drag_angular_accel_radps2 = Vec3::Zero();  // s_w_hat, FLU
  Vec3 drag_angular_accel_rate_radps3 = Vec3::Zero();
  Vec3 drag_force_n = Vec3::Zero();                     // m s_v_hat, ENU
  Vec3 drag_torque_nm = Vec3::Zero();                   // -c_tau o omega_a|omega_a| at omega_c_hat, FLU
  Vec3 air_angular_velocity_body_radps = Vec3::Zero();  // omega_c_hat, FLU
  Vec3 drag_coeff_hat = Vec3::Zero();                   // c_D_hat
  Vec3 rot_drag_coeff_hat = Vec3::Zero();               // c_tau_hat
  std::array<bool, 3> wind_observable{};                // per body axis
  std::array<bool, 3> air_rate_observable{};
  double weight_error_ratio = 0.0;  // eps_hat = m_model / m_true - 1
  bool input_rejected = false;
};

// Thread safety: not safe to share; update() advances the predictor and filter states. One
// estimator per vehicle.
class DragEstimator {
 public:
  DragEstimator() = default;

  // The vehicle gives m, J, J_m and the initial drag coefficients.
  Status configure(const VehicleParams& vehicle, const DragEstimatorParams& params, double dt_s) noexcept;
  // Starts the predictors at the measured state, estimates at zero (coefficients kept).
  void reset(const Vec3& velocity_mps, const Vec3& body_rate_radps, double time_s = 0.0) noexcept;
  // Restarts the predictors at the measured state, keeping the drag estimates: after an
  // outage (estimator dropout) the frozen predictor is off by the motion since, and the
  // adaptive law would turn that error into a drag spike (a tilt overshoot).
  void resync(const Vec3& velocity_mps, const Vec3& body_rate_radps) noexcept;
  void set_drag_coefficients(const Vec3& drag_coeff, const Vec3& rot_drag_coeff) noexcept;

  // One step of dt_s from the measurement at the start of the step.
  Status update(const EstimatorMeasurement& m, EstimatorOutput* out) noexcept;

  const EstimatorOutput& last() const noexcept { return out_; }
  const DragEstimatorParams& params() const noexcept { return params_; }
  double dt_s() const noexcept { return dt_s_; }

 private:
  void identify(const EstimatorMeasurement& m, const Vec3& s_body, const Vec3& sw) noexcept;

  VehicleParams vehicle_{};
  DragEstimatorParams params_{};
  Mat3 inertia_inv_ = Mat3::Identity();
  double dt_s_ = 0.001;
  double a_v_ = 0.0, g_v_ = 0.0, a_w_ = 0.0, g_w_ = 0.0;
  bool configured_ = false;
  double time_s_ = 0.0;
  Vec3 v_hat_ = Vec3::Zero();
  Vec3 s_v_hat_ = Vec3::Zero();
  Vec3 w_hat_ = Vec3::Zero();
  Vec3 s_w_hat_ = Vec3::Zero();
  Vec3 w_model_hat_ = Vec3::Zero();  // predictor with the drag-torque model
  Vec3 wc_hat_ = Vec3::Zero();       // omega_c_hat, world
  Vec3 prev_torque_ = Vec3::Zero();  // the previous measurement's rotor torque
  bool have_prev_torque_ = false;
  Vec3 c_hat_ = Vec3::Zero();
  Vec3 c_tau_hat_ = Vec3::Zero();
  Vec3 p_c_ = Vec3::Zero();  // RLS covariances
  Vec3 p_tau_ = Vec3::Zero();
  double eps_hat_ = 0.0;     // weight error ratio
  double eps_time_s_ = 0.0;  // time averaged so far (the running average's weight)
  double since_reset_s_ = 0.0;
  EstimatorOutput out_{};
};

}  // namespace urbanflight
