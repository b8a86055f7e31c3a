#include "urbanflight/wind/dryden.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {
namespace {

constexpr double kFt_m = 0.3048;
constexpr double kSqrt3 = 1.7320508075688772;

double clamped_altitude_ft(double altitude_m) noexcept {
  return std::clamp(altitude_m / kFt_m, 10.0, 1000.0);  // MIL-F-8785C low altitude band
}

// 1 - exp(-x) (1 + x + x^2/2) without cancellation: the regularised incomplete
// gamma P(3, x) = exp(-x) sum_{k>=3} x^k / k!, summed directly for small x.
double one_minus_exp_poly2(double x) noexcept {
  if (x > 1.0) return 1.0 - std::exp(-x) * (1.0 + x + 0.5 * x * x);
  double term = x * x * x / 6.0, sum = 0.0;
  for (int k = 3; k < 40 && term > 1e-18 * sum; ++k) {
    sum += term;
    term *= x / (k + 1);
  }
  return std::exp(-x) * sum;
}

// Exact discretisation of the normalised Dryden v/w filter over one step
// (docs/wind.md): tau = V dt / L, z_{k+1} = M z_k + chol(Q) n, Q = I - M M^T.
void second_order_step(double tau, double* m, double* l) noexcept {
  const double e = std::exp(-tau);
  m[0] = e * (1.0 + tau);
  m[1] = e * tau;
  m[2] = -e * tau;
  m[3] = e * (1.0 - tau);
  const double x = 2.0 * tau;
  const double ex = std::exp(-x);
  const double q11 = one_minus_exp_poly2(x);
  const double q12 = 0.5 * x * x * ex;
  const double q22 = -std::expm1(-x) + ex * (x - 0.5 * x * x);
  l[0] = std::sqrt(std::max(q11, 0.0));
  l[1] = l[0] > 0.0 ? q12 / l[0] : 0.0;
  l[2] = std::sqrt(std::max(q22 - l[1] * l[1], 0.0));
}

}  // namespace

Vec3 dryden_sigma_mps(double altitude_m, double wind_speed_20ft_mps) noexcept {
  const double h = clamped_altitude_ft(altitude_m);
  const double sigma_w = 0.1 * wind_speed_20ft_mps;
  const double sigma_uv = sigma_w / std::pow(0.177 + 0.000823 * h, 0.4);
  return Vec3(sigma_uv, sigma_uv, sigma_w);
}

Vec3 dryden_length_scale_m(double altitude_m) noexcept {
  const double h = clamped_altitude_ft(altitude_m);
  const double l_uv = h / std::pow(0.177 + 0.000823 * h, 1.2);
  return Vec3(l_uv, l_uv, h) * kFt_m;
}

Status DrydenParams::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("altitude_m", altitude_m));
  if (!(wind_speed_20ft_mps >= 0.0) || !std::isfinite(wind_speed_20ft_mps))
    return Status::invalid("wind_speed_20ft_mps", wind_speed_20ft_mps, "must be finite and >= 0");
  if (sigma_mps) {
    for (int i = 0; i < 3; ++i)
      if (!((*sigma_mps)[i] >= 0.0) || !std::isfinite((*sigma_mps)[i]))
        return Status::invalid("sigma_mps", (*sigma_mps)[i], "every component must be finite and >= 0");
  }
  if (length_scale_m) {
    for (int i = 0; i < 3; ++i)
      if (!((*length_scale_m)[i] > 0.0) || !std::isfinite((*length_scale_m)[i]))
        return Status::invalid("length_scale_m", (*length_scale_m)[i],
                               "every component must be finite and > 0");
  }
  if (!all_finite(mean_wind_mps))
    return Status::invalid("mean_wind_mps", mean_wind_mps.norm(), "must be finite");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("airspeed_floor_mps", airspeed_floor_mps));
  if (!(dt_s >= 1e-6) || !(dt_s <= 10.0)) return Status::invalid("dt_s", dt_s, "must be in [1e-6, 10] s");
  return Status::ok();
}

DrydenWind::DrydenWind() : history_(kHistory, Vec3::Zero()) { (void)configure(DrydenParams{}); }

Status DrydenWind::configure(const DrydenParams& params) {
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  params_ = params;
  sigma_ =
      params.sigma_mps ? *params.sigma_mps : dryden_sigma_mps(params.altitude_m, params.wind_speed_20ft_mps);
  length_ = params.length_scale_m ? *params.length_scale_m : dryden_length_scale_m(params.altitude_m);
  const Vec3 horizontal(params.mean_wind_mps.x(), params.mean_wind_mps.y(), 0.0);
  e_u_ = horizontal.norm() > 1e-9 ? Vec3(horizontal.normalized()) : Vec3(Vec3::UnitX());
  e_v_ = Vec3::UnitZ().cross(e_u_);
  airspeed_ = std::max(params.mean_wind_mps.norm(), params.airspeed_floor_mps);
  disc_airspeed_ = -1.0;
  if (history_.size() != kHistory) history_.assign(kHistory, Vec3::Zero());
  reset();
  return Status::ok();
}

void DrydenWind::reset() noexcept {
  rng_.reseed(params_.seed);
  // Stationary start: the normalised states have unit covariance.
  z_u_ = rng_.normal();
  z_v_[0] = rng_.normal();
  z_v_[1] = rng_.normal();
  z_w_[0] = rng_.normal();
  z_w_[1] = rng_.normal();
  latest_ = 0;
  disc_airspeed_ = -1.0;  // recompute on the first step, as after configure()
  history_[0] = gust_from_state();
}

void DrydenWind::update_discretisation() noexcept {
  const double dt = params_.dt_s;
  const double tau_u = airspeed_ * dt / length_.x();
  phi_u_ = std::exp(-tau_u);
  q_u_ = std::sqrt(-std::expm1(-2.0 * tau_u));  // sqrt(1 - phi^2)
  second_order_step(airspeed_ * dt / length_.y(), m_v_, l_v_);
  second_order_step(airspeed_ * dt / length_.z(), m_w_, l_w_);
  disc_airspeed_ = airspeed_;
}

Vec3 DrydenWind::gust_from_state() const noexcept {
  // y = K/a^2 (x + sqrt3 a x') in normalised coordinates: sigma (z1 + sqrt3 z2) / 2.
  const double u = sigma_.x() * z_u_;
  const double v = sigma_.y() * 0.5 * (z_v_[0] + kSqrt3 * z_v_[1]);
  const double w = sigma_.z() * 0.5 * (z_w_[0] + kSqrt3 * z_w_[1]);
  return u * e_u_ + v * e_v_ + w * Vec3::UnitZ();
}

void DrydenWind::step() noexcept {
  // The coefficients depend smoothly on V; refreshing them only when V moved
  // by more than 0.5 % keeps the time constants within 0.5 % and saves eight
  // exponentials per step of a vehicle whose airspeed changes continuously.
  if (std::abs(airspeed_ - disc_airspeed_) > 5e-3 * disc_airspeed_) update_discretisation();
  const double nu = rng_.normal();
  const double nv1 = rng_.normal(), nv2 = rng_.normal();
  const double nw1 = rng_.normal(), nw2 = rng_.normal();
  z_u_ = phi_u_ * z_u_ + q_u_ * nu;
  const double v0 = m_v_[0] * z_v_[0] + m_v_[1] * z_v_[1] + l_v_[0] * nv1;
  const double v1 = m_v_[2] * z_v_[0] + m_v_[3] * z_v_[1] + l_v_[1] * nv1 + l_v_[2] * nv2;
  z_v_[0] = v0;
  z_v_[1] = v1;
  const double w0 = m_w_[0] * z_w_[0] + m_w_[1] * z_w_[1] + l_w_[0] * nw1;
  const double w1 = m_w_[2] * z_w_[0] + m_w_[3] * z_w_[1] + l_w_[1] * nw1 + l_w_[2] * nw2;
  z_w_[0] = w0;
  z_w_[1] = w1;
  ++latest_;
  history_[static_cast<std::size_t>(latest_) % kHistory] = gust_from_state();
}

void DrydenWind::advance(double t_s, const Vec3& position_m, const Vec3& observer_velocity_mps) noexcept {
  (void)position_m;  // frozen turbulence: only the path length matters, via the airspeed
  if (!std::isfinite(t_s)) return;
  const double airspeed = (observer_velocity_mps - params_.mean_wind_mps).norm();
  airspeed_ =
      std::isfinite(airspeed) ? std::max(airspeed, params_.airspeed_floor_mps) : params_.airspeed_floor_mps;
  const double u = std::clamp(t_s / params_.dt_s, 0.0, 9.0e15);
  const auto k_lo = static_cast<std::int64_t>(std::floor(u));
  // One sample past t so that t on the grid still has a forward slope.
  const std::int64_t k_hi = k_lo + 1;
  const std::int64_t oldest = std::max<std::int64_t>(0, latest_ - static_cast<std::int64_t>(kHistory) + 1);
  if (k_lo < oldest) reset();  // replay: same seed, deterministic in t
  if (k_hi - latest_ > kMaxCatchUpSteps) {
    // Far ahead (a query minutes or hours later): the state has long forgotten
    // its past (correlation times are seconds), so restart from a fresh
    // stationary draw just before t instead of stepping through every sample.
    // Still deterministic for a given query history; bounds the work per call.
    z_u_ = rng_.normal();
    z_v_[0] = rng_.normal();
    z_v_[1] = rng_.normal();
    z_w_[0] = rng_.normal();
    z_w_[1] = rng_.normal();
    latest_ = k_hi - static_cast<std::int64_t>(kHistory);
    history_[static_cast<std::size_t>(latest_) % kHistory] = gust_from_state();
  }
  while (latest_ < k_hi) step();
}

WindSample DrydenWind::sample(double t_s, const Vec3& position_m) const noexcept {
  (void)position_m;
  WindSample s;
  if (!std::isfinite(t_s)) return s;
  const double u = std::clamp(t_s / params_.dt_s, 0.0, 9.0e15);
  const auto k = static_cast<std::int64_t>(std::floor(u));
  const std::int64_t oldest = std::max<std::int64_t>(0, latest_ - static_cast<std::int64_t>(kHistory) + 1);
  // Outside the generated window (advance() not called up to t): hold the nearest sample.
  if (k >= latest_) {
    s.velocity_mps = at(latest_);
    return s;
  }
  if (k < oldest) {
    s.velocity_mps = at(oldest);
    return s;
  }
  const double f = u - static_cast<double>(k);
  const Vec3& a = at(k);
  const Vec3& b = at(k + 1);
  s.velocity_mps = (1.0 - f) * a + f * b;
  s.velocity_rate_mps2 = (b - a) / params_.dt_s;
  return s;
}

}  // namespace urbanflight
