// Adaptive outer-loop augmentation of the baseline PID (paper Section VI,
// eqs. (29)-(41)) as corrected by ERRATA 13-17. Derivations: docs/control.md.
//
// Altitude, phi = [e, e_i, e_v], c = cos(phi) cos(theta), baseline u_bl = -k.phi:
//   u_a = k_hat.phi - k*.phi / c + (g + a_z,com - s_vz_hat) / c - u_ff,bl      (eq. 33 corrected)
// so that e_v' = -c k_tilde.phi - k*.phi + (s_vz - s_vz_hat): once k_hat = k the
// error obeys s^3 + k_d* s^2 + k_p* s + k_i* whatever the baseline gains (ERRATA 16).
// Predictor (eq. 31 with +lambda, ERRATA 14), prediction error e_tilde = e - e_hat:
//   e_v_hat' = (-k_hat.phi + u_ff,bl + u_a) c - g + s_vz_hat - a_z,com + lambda e_v_tilde
//   => e_v_tilde' = -c k_tilde.phi - lambda e_v_tilde
// and the gradient law (eq. 32 with our sign) k_hat' = -gamma e_v_tilde phi c, projected.
//
// Attitude (eqs. 34-41, ERRATA 17), per axis j with phi_j = [e_E, e_iE, e_E']_j:
//   omega_com = H^-1 (-c_1 e_iE - c_2 e_E + E_com')                          (35)
//   tau_a = w x J w - J_m w_m wbar + K_hat.phi + J (omega_com' - s_w_hat - c_w e_w)   (41)
//   e_w' = -J^-1 K_tilde.phi - c_w e_w; predictor e_w_hat' = -c_w e_w + lambda_w e_w_tilde
//   K_hat_j' = -gamma_w (J^-1 e_w_tilde)_j phi_j                               (40)
// Actuator lag: the rotors follow their command through a first-order lag
// tau_m (known from the vehicle), so the predictors use lag-filtered
// regressors and inputs (the lag is linear and the gains constant, so
// lag(k.phi) = k.lag(phi)); without this the lag biases the gain estimates.
// Gain identification (docs/control.md, "Gain identification"): when the input carries
// the actuator output the rotors actually produce (applied_known), the gain estimates
// come from concurrent learning on recorded data (gain_identification.hpp) with
//   y = applied - lag(u_ff + u_a) = -k . lag(phi)  (altitude; per axis for the attitude),
// which converges once the recorded data has rank 3, without persistent excitation;
// otherwise from the predictor's gradient law above (converges only with excitation).
// omega_com' is computed analytically from E_com', E_com'' (command filter) and
// dH^-1/dt; no numerical differentiation. Adaptation is frozen while the
// actuators saturate; gain estimates are kept in [min_scale, max_scale] x nominal.
#pragma once

#include <array>

#include "urbanflight/control/baseline_pid.hpp"
#include "urbanflight/control/gain_identification.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

struct AugmentationParams {
  // Desired altitude error dynamics s^3 + k_d* s^2 + k_p* s + k_i* (triple pole at 2 rad/s).
  double desired_kp_per_s2 = 12.0;
  double desired_ki_per_s3 = 8.0;
  double desired_kd_per_s = 6.0;
  double altitude_lambda_per_s = 5.0;  // predictor gain lambda
  double altitude_gamma = 60.0;        // learning rate gamma
  // Attitude: Euler error loop (36) and rate loop.
  Vec3 c1_per_s2 = Vec3(4.0, 4.0, 1.0);  // c_1E
  Vec3 c2_per_s = Vec3(5.0, 5.0, 2.5);   // c_2E
  Vec3 c_omega_per_s = Vec3(12.0, 12.0, 6.0);
  double attitude_lambda_per_s = 10.0;  // lambda_w
  double attitude_gamma = 2.0;          // gamma_w
  // Projection bounds on every gain estimate, relative to the nominal gains.
  double gain_min_scale = 0.1;
  double gain_max_scale = 5.0;
  double min_cos_tilt = 0.5;  // floor of cos(phi) cos(theta) in divisions
  // First-order actuator lag in the prediction models; < 0: take the vehicle's
  // motor_time_constant_s, 0: no lag model.
  double actuator_time_constant_s = -1.0;
  // Concurrent learning of the baseline's gains from the applied actuator output.
  GainIdentifierParams identification{};
  // After a saturation, no pair is recorded for this many actuator time constants (the
  // lagged output still carries the clipped command).
  double identification_holdoff_lags = 5.0;

  Status validate() const noexcept;
};

struct AugmentationInput {
  double altitude_error_m = 0.0;           // e = z - z_com
  double vertical_speed_error_mps = 0.0;   // e_v
  double vertical_accel_com_mps2 = 0.0;    // a_z,com
  double baseline_feedforward_mps2 = 0.0;  // u_ff,bl, the baseline's known feedforward
  double drag_accel_z_mps2 = 0.0;          // s_vz_hat (ENU)
  Vec3 euler_rad = Vec3::Zero();
  Vec3 euler_error_rad = Vec3::Zero();         // E - E_com (yaw wrapped)
  Vec3 euler_com_rate_radps = Vec3::Zero();    // E_com'
  Vec3 euler_com_accel_radps2 = Vec3::Zero();  // E_com''
  Vec3 body_rate_radps = Vec3::Zero();
  Vec3 drag_angular_accel_radps2 = Vec3::Zero();  // s_w_hat (FLU)
  double rotor_speed_sum_radps = 0.0;             // omega_m
  bool saturated = false;
  // The actuator output the rotors produce now (from rotor speeds), for gain
  // identification: total thrust over the model mass and the body torque (FLU).
  bool applied_known = false;
  double applied_thrust_accel_mps2 = 0.0;
  Vec3 applied_torque_nm = Vec3::Zero();
};

struct AugmentationOutput {
  double thrust_accel_mps2 = 0.0;      // u_z,a
  Vec3 torque_nm = Vec3::Zero();       // tau_a
  Vec3 altitude_gains = Vec3::Zero();  // k_hat = [k_p k_i k_d]
  Vec3 attitude_kp = Vec3::Zero();     // diag K_hat_p, K_hat_i, K_hat_d
  Vec3 attitude_ki = Vec3::Zero();
  Vec3 attitude_kd = Vec3::Zero();
  // Confidence of the estimates: one standard deviation per gain (same units) and whether
  // the recorded data met the rank condition (GainIdentification); attitude per axis.
  Vec3 altitude_gains_std = Vec3::Zero();
  Vec3 attitude_kp_std = Vec3::Zero();
  Vec3 attitude_ki_std = Vec3::Zero();
  Vec3 attitude_kd_std = Vec3::Zero();
  bool altitude_gains_identified = false;
  std::array<bool, 3> attitude_gains_identified{};
  double altitude_prediction_error_mps = 0.0;       // e_v_tilde
  Vec3 rate_prediction_error_radps = Vec3::Zero();  // e_w_tilde
  Vec3 body_rate_com_radps = Vec3::Zero();          // omega_com
  bool adaptation_frozen = false;
};

// Thread safety: not safe to share; step() updates the adaptive gains and filters. One
// instance per control loop.
class AdaptiveAugmentation {
 public:
  // nominal: the gains the augmentation starts from (its prior; the true
  // baseline gains may differ). The integrator limits are the baseline's
  // (known structure), mirrored so that both integrate the same e_i.
  Status configure(const VehicleParams& vehicle, const BaselineGains& nominal,
                   const AugmentationParams& params, double dt_s) noexcept;
  // Gain estimates back to nominal, predictors and integrals to zero.
  void reset() noexcept;
  Status step(const AugmentationInput& in, AugmentationOutput* out) noexcept;
  const AugmentationOutput& last() const noexcept { return out_; }
  const AugmentationParams& params() const noexcept { return params_; }

 private:
  void copy_confidence() noexcept;

  VehicleParams vehicle_{};
  BaselineGains nominal_{};
  AugmentationParams params_{};
  Mat3 inertia_inv_ = Mat3::Identity();
  double dt_s_ = 0.001;
  bool configured_ = false;
  Vec3 k_hat_ = Vec3::Zero(), k_min_ = Vec3::Zero(), k_max_ = Vec3::Zero();
  Vec3 kp_hat_ = Vec3::Zero(), ki_hat_ = Vec3::Zero(), kd_hat_ = Vec3::Zero();
  double e_iz_ = 0.0;
  Vec3 e_hat_z_ = Vec3::Zero();  // [e_iz_hat, e_z_hat, e_vz_hat]
  Vec3 e_iE_ = Vec3::Zero();
  Vec3 e_w_hat_ = Vec3::Zero();
  double lag_alpha_ = 1.0;                                                         // 1 - exp(-dt / tau_m)
  Vec3 phi_z_f_ = Vec3::Zero();                                                    // lag(phi) altitude
  double u_z_f_ = 0.0;                                                             // lag(u_ff,bl + u_a)
  Vec3 phi_p_f_ = Vec3::Zero(), phi_i_f_ = Vec3::Zero(), phi_d_f_ = Vec3::Zero();  // attitude
  Vec3 tau_a_f_ = Vec3::Zero();                                                    // lag(tau_a)
  GainIdentifier altitude_id_{};
  std::array<GainIdentifier, 3> attitude_id_{};  // per axis: [K_p, K_i, K_d]
  double holdoff_s_ = 0.0;
  double since_saturated_s_ = 0.0;
  bool first_ = true;
  AugmentationOutput out_{};
};

}  // namespace urbanflight
