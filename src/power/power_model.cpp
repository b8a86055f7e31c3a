#include "urbanflight/power/power_model.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {
namespace power {
namespace {

// Figure of merit and motor efficiency: a ratio to the ideal power. Below 1 % it is no
// rotor or motor (a typo or a unit slip), and a tiny (e.g. subnormal) value made the
// electrical power infinite from finite inputs.
constexpr double kMinEfficiency = 0.01;
Status efficiency(const char* field, double v) noexcept {
  if (!std::isfinite(v) || v < kMinEfficiency || v > 1.0)
    return Status::invalid(field, v, "must be in [0.01, 1]");
  return Status::ok();
}

// Per-call constants, computed once per profile.
struct Context {
  double mass_kg;
  double inv_rotor_count;
  double inv_sqrt_2_rho_area;  // v_h = sqrt(T) / sqrt(2 rho A), A the mean disc area
  double inv_fm;
  double inv_eta;
  double profile_power_w;
  double avionics_power_w;
};

double mean_disc_area_m2(const VehicleParams& v) noexcept {
  double sum = 0.0;
  for (int i = 0; i < v.rotor_count; ++i) sum += v.disc_area_m2(i);
  return v.rotor_count > 0 ? sum / v.rotor_count : 0.0;
}

Context make_context(const VehicleParams& v, const PowerModel& m) noexcept {
  const double area = mean_disc_area_m2(v);
  return Context{v.mass_kg,
                 1.0 / v.rotor_count,
                 1.0 / std::sqrt(2.0 * m.air_density_kgm3 * area),
                 1.0 / m.figure_of_merit,
                 1.0 / m.motor_efficiency,
                 m.profile_power_w,
                 m.avionics_power_w};
}

inline PowerSample sample(const Context& c, const DisturbanceEstimate& d, double tau_s,
                          const Vec3& v, const Vec3& a) noexcept {
  PowerSample s;
  // Eq. (23) corrected (ERRATA 10): s_v_hat is an acceleration, so it is scaled by m.
  const double dt = tau_s - d.time_s;
  const Vec3 thrust =
      c.mass_kg * (a - gravity_enu() - d.drag_accel_mps2 - dt * d.drag_accel_rate_mps3);
  const Vec3 va = v - d.wind_mps - dt * d.wind_rate_mps2;
  const double t_norm = thrust.norm();
  const double v_norm = va.norm();
  // Eq. (27): the thrust direction at the same forward time tau.
  double sin_alpha = 0.0;
  const double tv = thrust.dot(va);
  if (t_norm > 0.0 && v_norm > 0.0) sin_alpha = std::clamp(tv / (t_norm * v_norm), -1.0, 1.0);
  // Induced velocity of the mean rotor (induced_velocity_unchecked with v_h's constant
  // factor hoisted into the context).
  double vi = 0.0;
  RotorRegime regime = RotorRegime::kNormal;
  const double t_rotor = t_norm * c.inv_rotor_count;
  if (t_rotor > 0.0) {
    const double vh = std::sqrt(t_rotor) * c.inv_sqrt_2_rho_area;
    if (vh > 0.0) {
      const double cos_alpha = std::sqrt(std::max(0.0, (1.0 - sin_alpha) * (1.0 + sin_alpha)));
      const double inv_vh = 1.0 / vh;
      const InducedVelocityResult n =
          induced_velocity_normalized(v_norm * cos_alpha * inv_vh, v_norm * sin_alpha * inv_vh);
      vi = n.lambda * vh;
      regime = n.regime;
    }
  }
  // Eq. (28): climb/parasitic power plus induced power, summed over the rotors.
  const double ideal = tv + t_norm * vi;
  s.ideal_power_w = ideal;
  // ERRATA 12: battery power. No regeneration: negative ideal power (windmilling) draws nothing.
  s.electrical_power_w =
      (std::max(ideal, 0.0) * c.inv_fm + c.profile_power_w) * c.inv_eta + c.avionics_power_w;
  s.thrust_n = t_norm;
  s.induced_velocity_mps = vi;
  s.airspeed_mps = v_norm;
  s.sin_alpha = sin_alpha;
  s.regime = regime;
  return s;
}

}  // namespace

Status PowerModel::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("air_density_kgm3", air_density_kgm3));
  URBANFLIGHT_RETURN_IF_ERROR(efficiency("figure_of_merit", figure_of_merit));
  URBANFLIGHT_RETURN_IF_ERROR(efficiency("motor_efficiency", motor_efficiency));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("profile_power_w", profile_power_w));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("avionics_power_w", avionics_power_w));
  return Status::ok();
}

double ideal_hover_power_w(const VehicleParams& vehicle, double rho_kgm3, double mass_kg) noexcept {
  if (vehicle.rotor_count <= 0) return 0.0;
  const double t = mass_kg * kGravity / vehicle.rotor_count;
  double p = 0.0;
  for (int i = 0; i < vehicle.rotor_count; ++i)
    p += t * std::sqrt(t / (2.0 * rho_kgm3 * vehicle.disc_area_m2(i)));
  return p;
}

PowerModel s1000_power_model(double hover_power_target_w, double calibration_mass_kg,
                             double figure_of_merit) noexcept {
  // Declared out of line to avoid a power -> presets header cycle; the geometry is the
  // S1000's: 8 discs of 0.381 m diameter.
  VehicleParams v;
  v.rotor_count = 8;
  for (int i = 0; i < 8; ++i) v.rotors[i].radius_m = 0.5 * 0.381;
  PowerModel m;
  m.air_density_kgm3 = kAirDensitySeaLevel;
  m.figure_of_merit = figure_of_merit;
  const double ideal = ideal_hover_power_w(v, m.air_density_kgm3, calibration_mass_kg);
  // About 601.5 W ideal against 1500 W quoted: FM * eta = 0.401, eta = 0.729 with FM = 0.55.
  m.motor_efficiency = ideal / (figure_of_merit * hover_power_target_w);
  return m;
}

PowerSample required_power_at(const VehicleParams& vehicle, const PowerModel& model,
                              const DisturbanceEstimate& disturbance, double tau_s,
                              const Vec3& velocity_mps, const Vec3& acceleration_mps2) noexcept {
  return sample(make_context(vehicle, model), disturbance, tau_s, velocity_mps, acceleration_mps2);
}

double trapezoid_energy_wh(const double* time_s, const double* power_w, int n) noexcept {
  double e = 0.0;
  for (int k = 1; k < n; ++k) e += 0.5 * (power_w[k] + power_w[k - 1]) * (time_s[k] - time_s[k - 1]);
  return e / 3600.0;
}

Status power_profile(const VehicleParams& vehicle, const PowerModel& model,
                     const DisturbanceEstimate& disturbance, const double* tau_s,
                     const Vec3* velocity_mps, const Vec3* acceleration_mps2, int n,
                     PowerProfileView out, PowerSummary* summary) noexcept {
  if (n < 1)
    return Status::make(StatusCode::kInvalidInput,
                        "trajectory: n = %d samples, needs at least one (empty trajectory)", n);
  if (tau_s == nullptr || velocity_mps == nullptr || acceleration_mps2 == nullptr)
    return Status::make(StatusCode::kInvalidInput, "trajectory: null input array");
  if (vehicle.rotor_count < 1 || vehicle.rotor_count > kMaxRotors)
    return Status::make(StatusCode::kInvalidInput, "rotor_count = %d: must be in [1, %d]",
                        vehicle.rotor_count, kMaxRotors);
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  URBANFLIGHT_RETURN_IF_ERROR(model.validate());
  URBANFLIGHT_RETURN_IF_ERROR(disturbance.validate());
  // Fast screen: one branch-free pass over the seven inputs of each sample (std::isfinite,
  // not x - x: inf - inf raises FE_INVALID under FP traps); the field-by-field loop below
  // runs only to name a bad one.
  bool all_ok = true;
  for (int k = 0; k < n; ++k) {
    const Vec3& v = velocity_mps[k];
    const Vec3& a = acceleration_mps2[k];
    const int finite = std::isfinite(tau_s[k]) + std::isfinite(v.x()) + std::isfinite(v.y()) +
                       std::isfinite(v.z()) + std::isfinite(a.x()) + std::isfinite(a.y()) +
                       std::isfinite(a.z());
    all_ok &= finite == 7;
  }
  // Then the order (a comparison with NaN would raise FE_INVALID: only on finite times).
  for (int k = 1; all_ok && k < n; ++k) all_ok &= tau_s[k] >= tau_s[k - 1];
  for (int k = 0; !all_ok && k < n; ++k) {
    if (!std::isfinite(tau_s[k]))
      return Status::make(StatusCode::kInvalidInput, "time_s[%d] = %g: must be finite", k, tau_s[k]);
    if (k > 0 && tau_s[k] < tau_s[k - 1])
      return Status::make(StatusCode::kInvalidInput,
                          "time_s[%d] = %g: must be non-decreasing (previous %g)", k, tau_s[k],
                          tau_s[k - 1]);
    if (!all_finite(velocity_mps[k]))
      return Status::make(StatusCode::kInvalidInput, "velocity_mps[%d]: must be finite", k);
    if (!all_finite(acceleration_mps2[k]))
      return Status::make(StatusCode::kInvalidInput, "acceleration_mps2[%d]: must be finite", k);
  }
  const Context c = make_context(vehicle, model);
  PowerSummary sum;
  double prev_p = 0.0;
  bool outputs_finite = true;
  for (int k = 0; k < n; ++k) {
    const PowerSample s = sample(c, disturbance, tau_s[k], velocity_mps[k], acceleration_mps2[k]);
    outputs_finite &= std::isfinite(s.electrical_power_w) + std::isfinite(s.ideal_power_w) +
                          std::isfinite(s.thrust_n) + std::isfinite(s.induced_velocity_mps) +
                          std::isfinite(s.airspeed_mps) ==
                      5;
    if (out.electrical_power_w) out.electrical_power_w[k] = s.electrical_power_w;
    if (out.ideal_power_w) out.ideal_power_w[k] = s.ideal_power_w;
    if (out.thrust_n) out.thrust_n[k] = s.thrust_n;
    if (out.induced_velocity_mps) out.induced_velocity_mps[k] = s.induced_velocity_mps;
    if (out.airspeed_mps) out.airspeed_mps[k] = s.airspeed_mps;
    if (out.sin_alpha) out.sin_alpha[k] = s.sin_alpha;
    if (out.regime) out.regime[k] = static_cast<std::int8_t>(s.regime);
    if (k == 0) {
      sum.initial_power_w = s.electrical_power_w;
      sum.peak_power_w = s.electrical_power_w;
    } else {
      sum.energy_wh += 0.5 * (s.electrical_power_w + prev_p) * (tau_s[k] - tau_s[k - 1]);
      sum.peak_power_w = std::max(sum.peak_power_w, s.electrical_power_w);
    }
    if (s.regime == RotorRegime::kVortexRing) ++sum.vortex_ring_samples;
    if (s.regime == RotorRegime::kWindmillBrake) ++sum.windmill_brake_samples;
    prev_p = s.electrical_power_w;
  }
  sum.energy_wh /= 3600.0;
  sum.duration_s = tau_s[n - 1] - tau_s[0];
  // Finite inputs can still overflow (e.g. |v| ~ 1e160 m/s: |v|^2 is infinite): an error,
  // never an infinite or NaN power. `out` may already hold partial values.
  if (!outputs_finite || !std::isfinite(sum.energy_wh) || !std::isfinite(sum.duration_s)) {
    for (int k = 0; k < n; ++k) {
      const PowerSample s = sample(c, disturbance, tau_s[k], velocity_mps[k], acceleration_mps2[k]);
      if (!std::isfinite(s.electrical_power_w) || !std::isfinite(s.ideal_power_w) ||
          !std::isfinite(s.thrust_n) || !std::isfinite(s.induced_velocity_mps) ||
          !std::isfinite(s.airspeed_mps))
        return Status::make(StatusCode::kNumerical,
                            "sample %d: power not finite (electrical %g W, thrust %g N, airspeed %g "
                            "m/s): velocity_mps[%d] / acceleration_mps2[%d] too large for the model",
                            k, s.electrical_power_w, s.thrust_n, s.airspeed_mps, k, k);
    }
    return Status::make(StatusCode::kNumerical,
                        "energy / duration not finite (time_s span %g s): inputs too large",
                        tau_s[n - 1] - tau_s[0]);
  }
  if (summary) *summary = sum;
  return Status::ok();
}

}  // namespace power
}  // namespace urbanflight
