#include "urbanflight/control/adaptive_augmentation.hpp"

#include <algorithm>
#include <cmath>

#include "urbanflight/core/rotation.hpp"

namespace urbanflight {
namespace {

// Projection onto [lo, hi] of a gain estimate: clamp after the update.
inline double project(double x, double lo, double hi) noexcept { return std::clamp(x, lo, hi); }

// d/dt H^-1(E) for E' given (H^-1 printed under eq. (35)).
Mat3 euler_rate_matrix_inverse_dot(const Vec3& e, const Vec3& e_dot) noexcept {
  const double sp = std::sin(e(0)), cp = std::cos(e(0));
  const double st = std::sin(e(1)), ct = std::cos(e(1));
  const double pd = e_dot(0), td = e_dot(1);
  Mat3 d;
  d << 0.0, 0.0, -ct * td, 0.0, -sp * pd, cp * ct * pd - sp * st * td, 0.0, -cp * pd,
      -sp * ct * pd - cp * st * td;
  return d;
}

}  // namespace

Status AugmentationParams::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("desired_kp_per_s2", desired_kp_per_s2));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("desired_ki_per_s3", desired_ki_per_s3));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("desired_kd_per_s", desired_kd_per_s));
  // Routh-Hurwitz for s^3 + k_d s^2 + k_p s + k_i.
  if (desired_kd_per_s * desired_kp_per_s2 <= desired_ki_per_s3)
    return Status::invalid("desired_ki_per_s3", desired_ki_per_s3,
                           "must be < desired_kd_per_s * desired_kp_per_s2 (Hurwitz)");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("altitude_lambda_per_s", altitude_lambda_per_s));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("altitude_gamma", altitude_gamma));
  for (int i = 0; i < 3; ++i) {
    URBANFLIGHT_RETURN_IF_ERROR(require_positive("c1_per_s2", c1_per_s2(i)));
    URBANFLIGHT_RETURN_IF_ERROR(require_positive("c2_per_s", c2_per_s(i)));
    URBANFLIGHT_RETURN_IF_ERROR(require_positive("c_omega_per_s", c_omega_per_s(i)));
  }
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("attitude_lambda_per_s", attitude_lambda_per_s));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("attitude_gamma", attitude_gamma));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("gain_min_scale", gain_min_scale));
  if (!(std::isfinite(gain_max_scale) && gain_max_scale > gain_min_scale))
    return Status::invalid("gain_max_scale", gain_max_scale, "must be > gain_min_scale");
  if (!std::isfinite(actuator_time_constant_s))
    return Status::invalid("actuator_time_constant_s", actuator_time_constant_s, "must be finite");
  if (!(min_cos_tilt > 0.0 && min_cos_tilt <= 1.0))
    return Status::invalid("min_cos_tilt", min_cos_tilt, "must be in (0, 1]");
  URBANFLIGHT_RETURN_IF_ERROR(identification.validate());
  URBANFLIGHT_RETURN_IF_ERROR(
      require_nonnegative("identification_holdoff_lags", identification_holdoff_lags));
  return Status::ok();
}

Status AdaptiveAugmentation::configure(const VehicleParams& vehicle, const BaselineGains& nominal,
                                       const AugmentationParams& params, double dt_s) noexcept {
  configured_ = false;
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  URBANFLIGHT_RETURN_IF_ERROR(nominal.validate());
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return Status::invalid("dt_s", dt_s, "must be > 0");
  vehicle_ = vehicle;
  nominal_ = nominal;
  params_ = params;
  dt_s_ = dt_s;
  inertia_inv_ = vehicle.inertia_kgm2.inverse();
  const double tau_m =
      params.actuator_time_constant_s < 0.0 ? vehicle.motor_time_constant_s : params.actuator_time_constant_s;
  lag_alpha_ = tau_m > 0.0 ? 1.0 - std::exp(-dt_s / tau_m) : 1.0;
  const Vec3 k0(nominal.altitude_kp_per_s2, nominal.altitude_ki_per_s3, nominal.altitude_kd_per_s);
  k_min_ = params.gain_min_scale * k0;
  k_max_ = params.gain_max_scale * k0;
  GainIdentifierParams idp = params.identification;
  idp.min_scale = params.gain_min_scale;
  idp.max_scale = params.gain_max_scale;
  // A zero nominal gain (a loop without that term) cannot be scaled: identified about 1.
  const auto positive = [](const Vec3& k) { return k.cwiseMax(1e-9).eval(); };
  URBANFLIGHT_RETURN_IF_ERROR(altitude_id_.configure(positive(k0), idp, dt_s));
  for (int i = 0; i < 3; ++i)
    URBANFLIGHT_RETURN_IF_ERROR(attitude_id_[static_cast<std::size_t>(i)].configure(
        positive(Vec3(nominal.attitude_kp_nm_per_rad(i), nominal.attitude_ki_nm_per_rad_s(i),
                      nominal.attitude_kd_nm_s_per_rad(i))),
        idp, dt_s));
  holdoff_s_ = params.identification_holdoff_lags * std::max(tau_m, dt_s);
  configured_ = true;
  reset();
  return Status::ok();
}

void AdaptiveAugmentation::reset() noexcept {
  k_hat_ = Vec3(nominal_.altitude_kp_per_s2, nominal_.altitude_ki_per_s3, nominal_.altitude_kd_per_s);
  kp_hat_ = nominal_.attitude_kp_nm_per_rad;
  ki_hat_ = nominal_.attitude_ki_nm_per_rad_s;
  kd_hat_ = nominal_.attitude_kd_nm_s_per_rad;
  e_iz_ = 0.0;
  e_hat_z_.setZero();
  e_iE_.setZero();
  e_w_hat_.setZero();
  phi_z_f_.setZero();
  u_z_f_ = 0.0;
  phi_p_f_.setZero();
  phi_i_f_.setZero();
  phi_d_f_.setZero();
  tau_a_f_.setZero();
  altitude_id_.reset();
  for (GainIdentifier& id : attitude_id_) id.reset();
  since_saturated_s_ = 0.0;
  first_ = true;
  out_ = AugmentationOutput{};
  out_.altitude_gains = k_hat_;
  out_.attitude_kp = kp_hat_;
  out_.attitude_ki = ki_hat_;
  out_.attitude_kd = kd_hat_;
  copy_confidence();
}

void AdaptiveAugmentation::copy_confidence() noexcept {
  const GainIdentification& a = altitude_id_.last();
  out_.altitude_gains_std = a.gains_std;
  out_.altitude_gains_identified = a.identified;
  for (int i = 0; i < 3; ++i) {
    const GainIdentification& g = attitude_id_[static_cast<std::size_t>(i)].last();
    out_.attitude_kp_std(i) = g.gains_std(0);
    out_.attitude_ki_std(i) = g.gains_std(1);
    out_.attitude_kd_std(i) = g.gains_std(2);
    out_.attitude_gains_identified[static_cast<std::size_t>(i)] = g.identified;
  }
}

Status AdaptiveAugmentation::step(const AugmentationInput& in, AugmentationOutput* out) noexcept {
  const bool finite = std::isfinite(in.altitude_error_m) && std::isfinite(in.vertical_speed_error_mps) &&
                      std::isfinite(in.vertical_accel_com_mps2) &&
                      std::isfinite(in.baseline_feedforward_mps2) && std::isfinite(in.drag_accel_z_mps2) &&
                      all_finite(in.euler_rad) && all_finite(in.euler_error_rad) &&
                      all_finite(in.euler_com_rate_radps) && all_finite(in.euler_com_accel_radps2) &&
                      all_finite(in.body_rate_radps) && all_finite(in.drag_angular_accel_radps2) &&
                      std::isfinite(in.rotor_speed_sum_radps) &&
                      (!in.applied_known ||
                       (std::isfinite(in.applied_thrust_accel_mps2) && all_finite(in.applied_torque_nm)));
  if (!configured_ || !finite) {
    if (out != nullptr) *out = out_;
    return Status::make(StatusCode::kInvalidInput,
                        configured_ ? "augmentation: input must be finite" : "augmentation: not configured");
  }
  const AugmentationParams& p = params_;
  const BaselineGains& nb = nominal_;
  const bool frozen = in.saturated;
  const double dt = dt_s_;
  since_saturated_s_ = frozen ? 0.0 : since_saturated_s_ + dt;
  // Pairs are recorded only from the applied output of unsaturated, settled actuators.
  const bool record = in.applied_known && !frozen && since_saturated_s_ > holdoff_s_;

  // ---- altitude, eqs. (29)-(33) corrected ------------------------------------
  const double e = in.altitude_error_m, ev = in.vertical_speed_error_mps;
  e_iz_ = integrate_clamped(e_iz_, e, dt, nb.altitude_integral_limit_m_s, frozen);
  const Vec3 phi(e, e_iz_, ev);
  const double c = std::max(std::cos(in.euler_rad(0)) * std::cos(in.euler_rad(1)), p.min_cos_tilt);
  const Vec3 k_star(p.desired_kp_per_s2, p.desired_ki_per_s3, p.desired_kd_per_s);
  if (first_) {
    e_hat_z_ = Vec3(e_iz_, e, ev);
    phi_z_f_ = phi;
  }
  const Vec3 e_tilde = Vec3(e_iz_, e, ev) - e_hat_z_;
  const double u_a = k_hat_.dot(phi) - k_star.dot(phi) / c +
                     (kGravity + in.vertical_accel_com_mps2 - in.drag_accel_z_mps2) / c -
                     in.baseline_feedforward_mps2;
  if (first_) u_z_f_ = in.baseline_feedforward_mps2 + u_a;
  // Predictor (31) with +lambda e_tilde; rows: e_iz, e_z, e_vz. The thrust
  // acting now is the lagged command: lag(-k.phi + u_ff + u_a).
  const double lam = p.altitude_lambda_per_s;
  const double ev_hat_rate = (-k_hat_.dot(phi_z_f_) + u_z_f_) * c - kGravity + in.drag_accel_z_mps2 -
                             in.vertical_accel_com_mps2 + lam * e_tilde(2);
  e_hat_z_ += dt * Vec3(e + lam * e_tilde(0), ev + lam * e_tilde(1), ev_hat_rate);
  const Vec3 phi_used = phi_z_f_;
  // The thrust the rotors produce now is lag(u_bl + u_ff + u_a): its baseline part is
  // y = applied - lag(u_ff + u_a) = -k . lag(phi).
  if (record) altitude_id_.record(phi_used, in.applied_thrust_accel_mps2 - u_z_f_);
  phi_z_f_ += lag_alpha_ * (phi - phi_z_f_);
  u_z_f_ += lag_alpha_ * (in.baseline_feedforward_mps2 + u_a - u_z_f_);
  if (in.applied_known) {
    if (!frozen) k_hat_ = altitude_id_.update().gains;
  } else if (!frozen) {
    // (32) with the sign of our convention, then projection.
    const Vec3 k_rate = -p.altitude_gamma * e_tilde(2) * c * phi_used;
    for (int i = 0; i < 3; ++i) k_hat_(i) = project(k_hat_(i) + dt * k_rate(i), k_min_(i), k_max_(i));
  }

  // ---- attitude, eqs. (34)-(41) corrected ------------------------------------
  const Vec3& w = in.body_rate_radps;
  const Mat3& jm = vehicle_.inertia_kgm2;
  const Vec3& eE = in.euler_error_rad;
  for (int i = 0; i < 3; ++i)
    e_iE_(i) = integrate_clamped(e_iE_(i), eE(i), dt, nb.attitude_integral_limit_rad_s(i), frozen);
  const Mat3 h = euler_rate_matrix(in.euler_rad);
  const Mat3 h_inv = euler_rate_matrix_inverse(in.euler_rad);
  const Vec3 euler_rate = h * w;                              // E' = H w, eq. (34)
  const Vec3 eE_rate = euler_rate - in.euler_com_rate_radps;  // e_E'
  const Vec3 nu = -p.c1_per_s2.cwiseProduct(e_iE_) - p.c2_per_s.cwiseProduct(eE) + in.euler_com_rate_radps;
  const Vec3 w_com = h_inv * nu;  // (35)
  const Vec3 nu_rate =
      -p.c1_per_s2.cwiseProduct(eE) - p.c2_per_s.cwiseProduct(eE_rate) + in.euler_com_accel_radps2;
  const Vec3 w_com_rate = euler_rate_matrix_inverse_dot(in.euler_rad, euler_rate) * nu + h_inv * nu_rate;
  const Vec3 e_w = w - w_com;
  if (first_) {
    e_w_hat_ = e_w;
    phi_p_f_ = eE;
    phi_i_f_ = e_iE_;
    phi_d_f_ = eE_rate;
  }
  const Vec3 e_w_tilde = e_w - e_w_hat_;
  const Vec3 gyro = vehicle_.rotor_inertia_kgm2 * in.rotor_speed_sum_radps * Vec3(-w.y(), w.x(), 0.0);
  const Vec3 k_phi = kp_hat_.cwiseProduct(eE) + ki_hat_.cwiseProduct(e_iE_) + kd_hat_.cwiseProduct(eE_rate);
  const Vec3 tau_a =
      w.cross(jm * w) - gyro + k_phi +
      jm * (w_com_rate - in.drag_angular_accel_radps2 - p.c_omega_per_s.cwiseProduct(e_w));  // (41)
  if (first_) tau_a_f_ = tau_a;
  // Predictor (38) with +lambda_w, on the lagged torque lag(-K.phi + tau_a).
  const Vec3 k_phi_f =
      kp_hat_.cwiseProduct(phi_p_f_) + ki_hat_.cwiseProduct(phi_i_f_) + kd_hat_.cwiseProduct(phi_d_f_);
  const Vec3 e_w_hat_rate = inertia_inv_ * (-w.cross(jm * w) + gyro - k_phi_f + tau_a_f_) +
                            in.drag_angular_accel_radps2 - w_com_rate + p.attitude_lambda_per_s * e_w_tilde;
  e_w_hat_ += dt * e_w_hat_rate;
  const Vec3 pp = phi_p_f_, pi = phi_i_f_, pd = phi_d_f_;
  if (record) {
    for (int i = 0; i < 3; ++i)
      attitude_id_[static_cast<std::size_t>(i)].record(Vec3(pp(i), pi(i), pd(i)),
                                                       in.applied_torque_nm(i) - tau_a_f_(i));
  }
  phi_p_f_ += lag_alpha_ * (eE - phi_p_f_);
  phi_i_f_ += lag_alpha_ * (e_iE_ - phi_i_f_);
  phi_d_f_ += lag_alpha_ * (eE_rate - phi_d_f_);
  tau_a_f_ += lag_alpha_ * (tau_a - tau_a_f_);
  if (in.applied_known) {
    if (!frozen) {
      for (int i = 0; i < 3; ++i) {
        const Vec3 k = attitude_id_[static_cast<std::size_t>(i)].update().gains;
        kp_hat_(i) = k(0);
        ki_hat_(i) = k(1);
        kd_hat_(i) = k(2);
      }
    }
  } else if (!frozen) {
    const Vec3 g = -p.attitude_gamma * (inertia_inv_ * e_w_tilde);  // (40), diagonal part
    for (int i = 0; i < 3; ++i) {
      kp_hat_(i) = project(kp_hat_(i) + dt * g(i) * pp(i), p.gain_min_scale * nb.attitude_kp_nm_per_rad(i),
                           p.gain_max_scale * nb.attitude_kp_nm_per_rad(i));
      ki_hat_(i) = project(ki_hat_(i) + dt * g(i) * pi(i), p.gain_min_scale * nb.attitude_ki_nm_per_rad_s(i),
                           p.gain_max_scale * nb.attitude_ki_nm_per_rad_s(i));
      kd_hat_(i) = project(kd_hat_(i) + dt * g(i) * pd(i), p.gain_min_scale * nb.attitude_kd_nm_s_per_rad(i),
                           p.gain_max_scale * nb.attitude_kd_nm_s_per_rad(i));
    }
  }
  first_ = false;

  out_.thrust_accel_mps2 = u_a;
  out_.torque_nm = tau_a;
  out_.altitude_gains = k_hat_;
  out_.attitude_kp = kp_hat_;
  out_.attitude_ki = ki_hat_;
  out_.attitude_kd = kd_hat_;
  out_.altitude_prediction_error_mps = e_tilde(2);
  out_.rate_prediction_error_radps = e_w_tilde;
  out_.body_rate_com_radps = w_com;
  out_.adaptation_frozen = frozen;
  copy_confidence();
  if (out != nullptr) *out = out_;
  return Status::ok();
}

}  // namespace urbanflight
