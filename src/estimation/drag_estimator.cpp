#include "urbanflight/estimation/drag_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {
namespace {

// Projection onto |x_i| <= bound: clamp, and stop a rate pushing further out.
inline void project(Vec3* x, Vec3* rate, double bound) noexcept {
  for (int i = 0; i < 3; ++i) {
    if ((*x)(i) >= bound) {
      (*x)(i) = bound;
      if ((*rate)(i) > 0.0) (*rate)(i) = 0.0;
    } else if ((*x)(i) <= -bound) {
      (*x)(i) = -bound;
      if ((*rate)(i) < 0.0) (*rate)(i) = 0.0;
    }
  }
}

// Regularised inverse of s = -(c/m) v |v| (ERRATA 18): v = -k s / (s^2 + eps^2)^(1/4),
// k = sqrt(m / c); equals -sign(s) sqrt(m |s| / c) for |s| >> eps. Returns dv/ds too.
inline double inverse_quadratic_drag(double s, double k, double eps, double* dv_ds) noexcept {
  const double q = s * s + eps * eps;
  const double q14 = std::sqrt(std::sqrt(q));
  *dv_ds = -k * (0.5 * s * s + eps * eps) / (q * q14);
  return -k * s / q14;
}

}  // namespace

Status DragEstimatorParams::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(
      require_positive("translational_natural_freq_radps", translational_natural_freq_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("translational_damping", translational_damping));
  URBANFLIGHT_RETURN_IF_ERROR(
      require_positive("rotational_natural_freq_radps", rotational_natural_freq_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rotational_damping", rotational_damping));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("drag_accel_bound_mps2", drag_accel_bound_mps2));
  URBANFLIGHT_RETURN_IF_ERROR(
      require_positive("drag_angular_accel_bound_radps2", drag_angular_accel_bound_radps2));
  if (!(rls_forgetting > 0.0 && rls_forgetting <= 1.0))
    return Status::invalid("rls_forgetting", rls_forgetting, "must be in (0, 1]");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rls_initial_covariance", rls_initial_covariance));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rls_min_airspeed_mps", rls_min_airspeed_mps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rls_min_air_rate_radps", rls_min_air_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("drag_coeff_min", drag_coeff_min));
  if (!(std::isfinite(drag_coeff_max) && drag_coeff_max > drag_coeff_min))
    return Status::invalid("drag_coeff_max", drag_coeff_max, "must be finite and > drag_coeff_min");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("regularisation_airspeed_mps", regularisation_airspeed_mps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("observable_airspeed_mps", observable_airspeed_mps));
  URBANFLIGHT_RETURN_IF_ERROR(
      require_positive("regularisation_air_rate_radps", regularisation_air_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("observable_air_rate_radps", observable_air_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("air_rate_learning_rate", air_rate_learning_rate));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("air_rate_bound_radps", air_rate_bound_radps));
  URBANFLIGHT_RETURN_IF_ERROR(
      require_nonnegative("weight_error_time_constant_s", weight_error_time_constant_s));
  if (!std::isfinite(weight_error_bound) || weight_error_bound < 0.0 || weight_error_bound > 0.9)
    return Status::invalid("weight_error_bound", weight_error_bound, "must be in [0, 0.9]");
  return Status::ok();
}

Status DragEstimator::configure(const VehicleParams& vehicle, const DragEstimatorParams& params,
                                double dt_s) noexcept {
  configured_ = false;
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || dt_s > 0.02)
    return Status::invalid("dt_s", dt_s, "must be in (0, 0.02] s");
  // Forward Euler on s^2 + a s + g is stable for w_n dt well below 1; keep a margin.
  const double wmax = std::max(params.translational_natural_freq_radps, params.rotational_natural_freq_radps);
  if (wmax * dt_s > 0.2)
    return Status::make(StatusCode::kInvalidInput,
                        "natural frequency %.6g rad/s too high for dt_s = %.6g s (need w_n dt <= 0.2)", wmax,
                        dt_s);
  vehicle_ = vehicle;
  params_ = params;
  dt_s_ = dt_s;
  inertia_inv_ = vehicle.inertia_kgm2.inverse();
  a_v_ = 2.0 * params.translational_damping * params.translational_natural_freq_radps;
  g_v_ = params.translational_natural_freq_radps * params.translational_natural_freq_radps;
  a_w_ = 2.0 * params.rotational_damping * params.rotational_natural_freq_radps;
  g_w_ = params.rotational_natural_freq_radps * params.rotational_natural_freq_radps;
  const auto clamp_c = [&](const Vec3& c) {
    return c.cwiseMax(params.drag_coeff_min).cwiseMin(params.drag_coeff_max).eval();
  };
  c_hat_ = clamp_c(vehicle.drag_coeff_n_per_mps2);
  c_tau_hat_ = clamp_c(vehicle.rot_drag_coeff_nm_per_radps2);
  configured_ = true;
  reset(Vec3::Zero(), Vec3::Zero());
  return Status::ok();
}

void DragEstimator::set_drag_coefficients(const Vec3& drag_coeff, const Vec3& rot_drag_coeff) noexcept {
  if (!all_finite(drag_coeff) || !all_finite(rot_drag_coeff)) return;
  c_hat_ = drag_coeff.cwiseMax(params_.drag_coeff_min).cwiseMin(params_.drag_coeff_max);
  c_tau_hat_ = rot_drag_coeff.cwiseMax(params_.drag_coeff_min).cwiseMin(params_.drag_coeff_max);
  p_c_.setConstant(params_.rls_initial_covariance);
  p_tau_.setConstant(params_.rls_initial_covariance);
}

void DragEstimator::reset(const Vec3& velocity_mps, const Vec3& body_rate_radps, double time_s) noexcept {
  time_s_ = time_s;
  v_hat_ = all_finite(velocity_mps) ? velocity_mps : Vec3::Zero();
  w_hat_ = all_finite(body_rate_radps) ? body_rate_radps : Vec3::Zero();
  w_model_hat_ = w_hat_;
  wc_hat_.setZero();
  have_prev_torque_ = false;
  s_v_hat_.setZero();
  s_w_hat_.setZero();
  eps_hat_ = 0.0;
  eps_time_s_ = 0.0;
  since_reset_s_ = 0.0;
  p_c_.setConstant(params_.rls_initial_covariance);
  p_tau_.setConstant(params_.rls_initial_covariance);
  out_ = EstimatorOutput{};
  out_.disturbance.time_s = time_s;
  out_.drag_coeff_hat = c_hat_;
  out_.rot_drag_coeff_hat = c_tau_hat_;
}

void DragEstimator::resync(const Vec3& velocity_mps, const Vec3& body_rate_radps) noexcept {
  if (velocity_mps.allFinite()) v_hat_ = velocity_mps;
  if (body_rate_radps.allFinite()) {
    w_hat_ = body_rate_radps;
    w_model_hat_ = body_rate_radps;
  }
  have_prev_torque_ = false;
}

void DragEstimator::identify(const EstimatorMeasurement& m, const Vec3& s_body, const Vec3& sw) noexcept {
  const double lam = params_.rls_forgetting;
  const double pmax = params_.rls_initial_covariance;
  // One scalar RLS per axis: y = phi c, with forgetting; P capped against wind-up.
  auto rls = [&](double y, double phi, double* c, double* p) {
    const double k = (*p) * phi / (lam + phi * phi * (*p));
    *c = std::clamp(*c + k * (y - phi * (*c)), params_.drag_coeff_min, params_.drag_coeff_max);
    *p = std::min((*p - k * phi * (*p)) / lam, pmax);
  };
  if (m.air_velocity_known) {
    for (int i = 0; i < 3; ++i) {
      const double va = m.air_velocity_body_mps(i);
      if (std::abs(va) < params_.rls_min_airspeed_mps) continue;
      rls(s_body(i), -va * std::abs(va) / vehicle_.mass_kg, &c_hat_(i), &p_c_(i));
    }
  }
  if (m.air_rate_known) {
    const Vec3 tau_d = vehicle_.inertia_kgm2 * sw;
    for (int i = 0; i < 3; ++i) {
      const double wa = m.air_rate_body_radps(i);
      if (std::abs(wa) < params_.rls_min_air_rate_radps) continue;
      rls(tau_d(i), -wa * std::abs(wa), &c_tau_hat_(i), &p_tau_(i));
    }
  }
}

Status DragEstimator::update(const EstimatorMeasurement& m, EstimatorOutput* out) noexcept {
  if (!configured_) {
    if (out != nullptr) *out = out_;
    return Status::make(StatusCode::kInvalidInput, "drag estimator: not configured");
  }
  const bool finite =
      all_finite(m.velocity_mps) && all_finite(m.body_rate_radps) && all_finite(m.attitude.coeffs()) &&
      std::isfinite(m.thrust_n) && all_finite(m.torque_nm) && std::isfinite(m.rotor_speed_sum_radps) &&
      (!m.air_velocity_known || all_finite(m.air_velocity_body_mps)) &&
      (!m.air_rate_known || all_finite(m.air_rate_body_radps)) && m.attitude.squaredNorm() > 0.25;
  if (!finite) {
    out_.input_rejected = true;
    if (out != nullptr) *out = out_;
    return Status::make(StatusCode::kInvalidInput, "drag estimator: measurement must be finite");
  }
  const Mat3 r = m.attitude.normalized().toRotationMatrix();
  const Vec3& w = m.body_rate_radps;
  const double mass = vehicle_.mass_kg;
  const Mat3& jm = vehicle_.inertia_kgm2;

  // Translational predictor and adaptive law (Section VII, ref. [16]).
  const Vec3 v_tilde = v_hat_ - m.velocity_mps;
  const Vec3 accel_model = r.col(2) * (m.thrust_n / mass) + gravity_enu();
  const Vec3 v_hat_rate = accel_model + s_v_hat_ - a_v_ * v_tilde;
  Vec3 s_v_rate = -g_v_ * v_tilde;
  // Rotational predictor and adaptive law, FLU.
  const Vec3 w_tilde = w_hat_ - w;
  const Vec3 gyro = vehicle_.rotor_inertia_kgm2 * m.rotor_speed_sum_radps * Vec3(-w.y(), w.x(), 0.0);
  const Vec3 w_model = inertia_inv_ * (-w.cross(jm * w) + gyro + m.torque_nm);
  const Vec3 w_hat_rate = w_model + s_w_hat_ - a_w_ * w_tilde;
  Vec3 s_w_rate = -g_w_ * w_tilde;

  // Air angular velocity observer (header): the predictor with the drag-torque model at
  // omega_c_hat, and the gradient law through the model's sensitivity D R^T.
  const Vec3 wa_model = w - r.transpose() * wc_hat_;
  const Vec3 tau_model = -c_tau_hat_.cwiseProduct(wa_model.cwiseProduct(wa_model.cwiseAbs()));
  const Vec3 e_m = w_model_hat_ - w;
  // The rotor torque over the coming step, not at its start: the rotors follow their
  // command through the motor lag, so the torque moves during the step; extrapolated from
  // the last two measurements (second order). At 1 kHz the difference is ~1 % of the
  // torque's change per 50 ms lag, comparable to a yaw drag torque of a few mN m.
  const Vec3 torque_step = have_prev_torque_ ? Vec3(1.5 * m.torque_nm - 0.5 * prev_torque_) : m.torque_nm;
  prev_torque_ = m.torque_nm;
  have_prev_torque_ = true;
  const Vec3 w_model_step = inertia_inv_ * (-w.cross(jm * w) + gyro + torque_step);
  const Vec3 w_model_hat_rate = w_model_step + inertia_inv_ * tau_model - a_w_ * e_m;
  // D with |omega_a| floored smoothly at the observability threshold: at omega_a_hat = 0
  // the model's slope vanishes and an estimate started there would never move although the
  // true air rate (and its torque) is large; the drag is monotone in omega_a, so any
  // positive D keeps the step a descent direction of the torque error.
  const double floor2 = params_.observable_air_rate_radps * params_.observable_air_rate_radps;
  const Vec3 sens = 2.0 * c_tau_hat_.cwiseProduct((wa_model.array().square() + floor2).sqrt().matrix());
  Vec3 wc_rate = -params_.air_rate_learning_rate * (r * sens.cwiseProduct(inertia_inv_ * e_m));
  w_model_hat_ += dt_s_ * w_model_hat_rate;
  wc_hat_ += dt_s_ * wc_rate;
  project(&wc_hat_, &wc_rate, params_.air_rate_bound_radps);

  v_hat_ += dt_s_ * v_hat_rate;
  w_hat_ += dt_s_ * w_hat_rate;
  s_v_hat_ += dt_s_ * s_v_rate;
  s_w_hat_ += dt_s_ * s_w_rate;
  project(&s_v_hat_, &s_v_rate, params_.drag_accel_bound_mps2);
  project(&s_w_hat_, &s_w_rate, params_.drag_angular_accel_bound_radps2);
  time_s_ += dt_s_;

  // Drag in the body frame and its rate: d/dt (R^T s) = R^T s' - w x R^T s.
  const Vec3 s_body = r.transpose() * s_v_hat_;
  const Vec3 s_body_rate = r.transpose() * s_v_rate - w.cross(s_body);
  identify(m, s_body, s_w_hat_);

  // Weight error (header): the body-z drag the model does not explain at the last wind
  // estimate without its vertical part, over the thrust acceleration, averaged.
  const double f_accel = m.thrust_n / mass;
  const double tau_eps = params_.weight_error_time_constant_s;
  // Averaged only once the predictor has settled after a reset (5 / (zeta w_n)): the
  // transient of s_v_hat from zero would bias the mean.
  since_reset_s_ += dt_s_;
  const double settle = 5.0 / (params_.translational_damping * params_.translational_natural_freq_radps);
  if (tau_eps > 0.0 && f_accel > 0.5 * kGravity && since_reset_s_ > settle) {
    Vec3 w_h = out_.disturbance.wind_mps;
    w_h.z() = 0.0;
    const double va_z = r.col(2).dot(m.velocity_mps - w_h);
    const double s_model_z = -(c_hat_(2) * (1.0 + eps_hat_) / mass) * va_z * std::abs(va_z);
    const double y = (s_body.z() - s_model_z) / f_accel;
    eps_time_s_ = std::min(eps_time_s_ + dt_s_, tau_eps);
    eps_hat_ += (dt_s_ / eps_time_s_) * (y - eps_hat_);
    eps_hat_ = std::clamp(eps_hat_, -params_.weight_error_bound, params_.weight_error_bound);
  }
  Vec3 s_air = s_body;
  s_air.z() -= eps_hat_ * f_accel;
  // The drag acceleration is the force over the true mass m / (1 + eps).
  const double mass_air = mass / (1.0 + eps_hat_);

  // Wind from the drag (ERRATA 18), per body axis; w = v - R v_a^B.
  Vec3 va, dva_ds;
  for (int i = 0; i < 3; ++i) {
    const double c = c_hat_(i);
    const double eps =
        c * params_.regularisation_airspeed_mps * params_.regularisation_airspeed_mps / mass_air;
    va(i) = inverse_quadratic_drag(s_air(i), std::sqrt(mass_air / c), eps, &dva_ds(i));
    out_.wind_observable[static_cast<std::size_t>(i)] = std::abs(va(i)) >= params_.observable_airspeed_mps;
  }
  const Vec3 va_rate = dva_ds.cwiseProduct(s_body_rate);
  const Vec3 wind = m.velocity_mps - r * va;
  // w' = v' - R (w x v_a + v_a'), with v' the predictor's own rate.
  const Vec3 wind_rate = v_hat_rate - r * (w.cross(va) + va_rate);

  // Air angular velocity from the observer (header), FLU and world, and the drag torque
  // of the model there. An axis is observable while the drag's slope there is not small.
  const Vec3 tau_d = tau_model;
  for (int i = 0; i < 3; ++i)
    out_.air_rate_observable[static_cast<std::size_t>(i)] =
        std::abs(wa_model(i)) >= params_.observable_air_rate_radps;
  const Vec3 wc = wc_hat_;
  const Vec3 wc_body = r.transpose() * wc;
  DisturbanceEstimate& d = out_.disturbance;
  d.time_s = time_s_;
  d.drag_accel_mps2 = s_v_hat_;
  d.drag_accel_rate_mps3 = s_v_rate;
  d.wind_mps = wind;
  d.wind_rate_mps2 = wind_rate;
  d.air_angular_velocity_radps = wc;
  d.air_angular_velocity_rate_radps2 = wc_rate;
  out_.drag_accel_body_mps2 = s_body;
  out_.drag_angular_accel_radps2 = s_w_hat_;
  out_.drag_angular_accel_rate_radps3 = s_w_rate;
  out_.drag_force_n = mass * s_v_hat_;
  out_.drag_torque_nm = tau_d;
  out_.air_angular_velocity_body_radps = wc_body;
  out_.drag_coeff_hat = c_hat_;
  out_.rot_drag_coeff_hat = c_tau_hat_;
  out_.weight_error_ratio = eps_hat_;
  out_.input_rejected = false;
  if (out != nullptr) *out = out_;
  return Status::ok();
}

}  // namespace urbanflight
