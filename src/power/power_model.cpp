#include "urbanflight/power/power_model.hpp"

#include "time_series.hpp"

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
  int rotor_count;
  double inv_rotor_count;
  double inv_sqrt_2_rho_area;  // v_h = sqrt(T) / sqrt(2 rho A), A the mean disc area
  double kappa;                // induced power factor, capped at 1/FM
  double profile_coeff;        // (1/FM - kappa) / sqrt(2 rho A): P_0 = coeff T^1.5 at mu = 0
  double profile_mu2_coeff;    // k k_t / R^2: k mu^2 T^1.5 = coeff * v_perp^2 * T^0.5
  double inv_eta;
  double regen;
  double extra_shaft_per_rotor_w;
  double avionics_power_w;
  Vec3 drag_coeff;             // airframe c_D, body axes
  DragSource drag_source;
};

double mean_disc_area_m2(const VehicleParams& v) noexcept {
  double sum = 0.0;
  for (int i = 0; i < v.rotor_count; ++i) sum += v.disc_area_m2(i);
  return v.rotor_count > 0 ? sum / v.rotor_count : 0.0;
}

Context make_context(const VehicleParams& v, const PowerModel& m) noexcept {
  const double area = mean_disc_area_m2(v);
  const double radius = std::sqrt(area / kPi);
  const double inv_s = 1.0 / std::sqrt(2.0 * m.air_density_kgm3 * area);
  const double inv_fm = 1.0 / m.figure_of_merit;
  const double kappa = std::min(m.induced_power_factor, inv_fm);
  return Context{v.mass_kg,
                 v.rotor_count,
                 1.0 / v.rotor_count,
                 inv_s,
                 kappa,
                 (inv_fm - kappa) * inv_s,
                 m.profile_advance_factor * v.thrust_coeff_n_per_radps2 / (radius * radius),
                 1.0 / m.motor_efficiency,
                 m.regeneration_efficiency,
                 m.profile_power_w / v.rotor_count,
                 m.avionics_power_w,
                 v.drag_coeff_n_per_mps2,
                 m.drag_source};
}

struct RotorPower {
  double electrical_w;
  double ideal_w;    // eq. (24): T (e3 . v_a + v_i)
  double profile_w;  // P_0 (1 + k mu^2)
  double vi;
  RotorRegime regime;
};

// One rotor of thrust t >= 0 with axial free stream v_ax = e3 . v_a (+ into the disc from
// above) and edgewise speed v_perp >= 0 (docs/power.md, section 4).
inline RotorPower rotor_power(const Context& c, double t, double v_ax, double v_perp) noexcept {
  RotorPower r{0.0, 0.0, 0.0, 0.0, RotorRegime::kNormal};
  if (t > 0.0) {
    const double vh = std::sqrt(t) * c.inv_sqrt_2_rho_area;
    if (vh > 0.0) {
      const double inv_vh = 1.0 / vh;
      const InducedVelocityResult n = induced_velocity_normalized(v_perp * inv_vh, v_ax * inv_vh);
      r.vi = n.lambda * vh;
      r.regime = n.regime;
    }
    const double sqrt_t = std::sqrt(t);
    // Blade profile power, growing with the advance ratio mu = v_perp / (Omega R),
    // Omega = sqrt(T / k_t): P_0 (1 + k mu^2) with P_0 = (1/FM - kappa) T v_h.
    r.profile_w = c.profile_coeff * t * sqrt_t +
                  c.profile_coeff * c.profile_mu2_coeff * v_perp * v_perp * sqrt_t;
  }
  r.ideal_w = t * (v_ax + r.vi);
  const double induced = t * (v_ax + c.kappa * r.vi);
  // No regeneration unless configured: the ESC never returns the windmilling power, so
  // the shaft power never drops below the profile power while the rotor turns.
  double shaft = (induced > 0.0 ? induced : c.regen * induced) + r.profile_w + c.extra_shaft_per_rotor_w;
  r.electrical_w = shaft >= 0.0 ? shaft * c.inv_eta : shaft * c.regen;
  return r;
}

// Airframe drag force [N] at the free stream v_a with the disc normal e3, per body axis
// -c_i v_i |v_i| as in the dynamics. The body x axis is the heading of the ground
// velocity v projected into the disc plane (the planner flies coordinated: yaw along the
// path); below 1 m/s of horizontal speed the heading fades into the yaw-free lumped
// in-plane drag -c_perp |v_perp| v_perp, c_perp = (c_x + c_y) / 2, which it equals at 0.
inline Vec3 airframe_drag(const Context& c, const Vec3& va, const Vec3& v, const Vec3& e3) noexcept {
  const double v_par = e3.dot(va);
  const Vec3 v_perp = va - v_par * e3;
  const Vec3 axial = -(c.drag_coeff.z() * v_par * std::abs(v_par)) * e3;
  const double c_perp = 0.5 * (c.drag_coeff.x() + c.drag_coeff.y());
  const Vec3 h(v.x(), v.y(), 0.0);
  const double speed_h2 = h.squaredNorm();
  Vec3 xb = h - h.dot(e3) * e3;
  const double nx2 = xb.squaredNorm();
  if (!(speed_h2 > 0.0) || !(nx2 > 1e-18 * speed_h2))
    return axial - (c_perp * v_perp.norm()) * v_perp;
  xb /= std::sqrt(nx2);
  const Vec3 yb = e3.cross(xb);
  const double vx = xb.dot(va), vy = yb.dot(va);
  const Vec3 axes = -(c.drag_coeff.x() * vx * std::abs(vx)) * xb - (c.drag_coeff.y() * vy * std::abs(vy)) * yb;
  if (speed_h2 >= 1.0) return axial + axes;
  const double w = std::sqrt(speed_h2);
  return axial + w * axes - ((1.0 - w) * c_perp * v_perp.norm()) * v_perp;
}

inline Vec3 unit_or_up(const Vec3& t) noexcept {
  const double n = t.norm();
  return n > 0.0 ? Vec3(t / n) : Vec3(0.0, 0.0, 1.0);
}

inline PowerSample sample(const Context& c, const DisturbanceEstimate& d, double tau_s,
                          const Vec3& v, const Vec3& a) noexcept {
  PowerSample s;
  const double dt = tau_s - d.time_s;
  const Vec3 va = v - d.wind_mps - dt * d.wind_rate_mps2;
  const Vec3 inertial = c.mass_kg * (a - gravity_enu());
  Vec3 thrust;
  if (c.drag_source == DragSource::kEstimate) {
    // Eq. (23) corrected (ERRATA 10): s_v_hat is an acceleration, so it is scaled by m.
    thrust = inertial - c.mass_kg * (d.drag_accel_mps2 + dt * d.drag_accel_rate_mps3);
  } else {
    // The airframe's drag depends on the disc normal, which depends on the thrust: a
    // fixed point from the drag-free direction, contracting by about |D| / |T| a pass;
    // two refinement passes at most (each one costs as much as the rest of the sample),
    // stopped early when the direction moves by less than 1e-4 rad.
    Vec3 e3 = unit_or_up(inertial);
    thrust = inertial - airframe_drag(c, va, v, e3);
    for (int pass = 0; pass < 2; ++pass) {
      const Vec3 e3_next = unit_or_up(thrust);
      const double moved = (e3_next - e3).squaredNorm();
      e3 = e3_next;
      thrust = inertial - airframe_drag(c, va, v, e3);
      if (moved < 1e-8) break;
    }
  }
  const double t_norm = thrust.norm();
  const double v_norm = va.norm();
  // Eq. (27): the thrust direction at the same forward time tau.
  double sin_alpha = 0.0;
  const double tv = thrust.dot(va);
  if (t_norm > 0.0 && v_norm > 0.0) sin_alpha = std::clamp(tv / (t_norm * v_norm), -1.0, 1.0);
  const double cos_alpha = std::sqrt(std::max(0.0, (1.0 - sin_alpha) * (1.0 + sin_alpha)));
  // The mean rotor (the plan gives the total thrust only, paper after eq. 25).
  const RotorPower r =
      rotor_power(c, t_norm * c.inv_rotor_count, v_norm * sin_alpha, v_norm * cos_alpha);
  const double n = c.rotor_count;
  s.ideal_power_w = n * r.ideal_w;  // eq. (28)
  s.profile_power_w = n * r.profile_w;
  s.electrical_power_w = n * r.electrical_w + c.avionics_power_w;
  s.thrust_n = t_norm;
  s.induced_velocity_mps = r.vi;
  s.airspeed_mps = v_norm;
  s.sin_alpha = sin_alpha;
  s.regime = r.regime;
  return s;
}

}  // namespace

Status PowerModel::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("air_density_kgm3", air_density_kgm3));
  URBANFLIGHT_RETURN_IF_ERROR(efficiency("figure_of_merit", figure_of_merit));
  URBANFLIGHT_RETURN_IF_ERROR(efficiency("motor_efficiency", motor_efficiency));
  if (!std::isfinite(induced_power_factor) || induced_power_factor < 1.0 || induced_power_factor > 3.0)
    return Status::invalid("induced_power_factor", induced_power_factor, "must be in [1, 3]");
  if (!std::isfinite(profile_advance_factor) || profile_advance_factor < 0.0 ||
      profile_advance_factor > 20.0)
    return Status::invalid("profile_advance_factor", profile_advance_factor, "must be in [0, 20]");
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("profile_power_w", profile_power_w));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("avionics_power_w", avionics_power_w));
  if (!std::isfinite(regeneration_efficiency) || regeneration_efficiency < 0.0 ||
      regeneration_efficiency > 1.0)
    return Status::invalid("regeneration_efficiency", regeneration_efficiency, "must be in [0, 1]");
  if (drag_source != DragSource::kAirframe && drag_source != DragSource::kEstimate)
    return Status::make(StatusCode::kInvalidInput, "drag_source = %d: must be airframe (0) or estimate (1)",
                        static_cast<int>(drag_source));
  return Status::ok();
}

const char* to_string(DragSource d) noexcept {
  switch (d) {
    case DragSource::kAirframe: return "airframe";
    case DragSource::kEstimate: return "estimate";
  }
  return "unknown";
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

Status drawn_power_profile(const VehicleParams& vehicle, const PowerModel& model,
                           const double* time_s, const double* rotor_thrust_n,
                           const Vec3* disc_normal, const Vec3* air_velocity_mps, int n,
                           double* electrical_power_w, double* energy_wh) noexcept {
  if (n < 1)
    return Status::make(StatusCode::kInvalidInput, "time_s: n = %d samples, needs at least one", n);
  if (time_s == nullptr || rotor_thrust_n == nullptr || disc_normal == nullptr ||
      air_velocity_mps == nullptr)
    return Status::make(StatusCode::kInvalidInput, "drawn power: null input array");
  if (vehicle.rotor_count < 1 || vehicle.rotor_count > kMaxRotors)
    return Status::make(StatusCode::kInvalidInput, "rotor_count = %d: must be in [1, %d]",
                        vehicle.rotor_count, kMaxRotors);
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  URBANFLIGHT_RETURN_IF_ERROR(model.validate());
  const int nr = vehicle.rotor_count;
  URBANFLIGHT_RETURN_IF_ERROR(detail::check_time_series(time_s, n));
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < nr; ++j) {
      const double t = rotor_thrust_n[static_cast<std::size_t>(k) * nr + j];
      if (!std::isfinite(t) || t < 0.0)
        return Status::make(StatusCode::kInvalidInput,
                            "rotor_thrust_n[%d, %d] = %g: must be finite and >= 0", k, j, t);
    }
    const double nn = disc_normal[k].norm();
    if (!all_finite(disc_normal[k]) || std::abs(nn - 1.0) > 1e-3)
      return Status::make(StatusCode::kInvalidInput, "disc_normal[%d]: must be a finite unit vector (|n| = %g)",
                          k, nn);
    if (!all_finite(air_velocity_mps[k]) || air_velocity_mps[k].norm() > 1e6)
      return Status::make(StatusCode::kInvalidInput,
                          "air_velocity_mps[%d]: must be finite, below 1e6 m/s", k);
  }
  const Context c = make_context(vehicle, model);
  double e = 0.0, prev = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec3& va = air_velocity_mps[k];
    const double v_ax = disc_normal[k].dot(va) / disc_normal[k].norm();
    const double v_perp = std::sqrt(std::max(0.0, va.squaredNorm() - v_ax * v_ax));
    double p = c.avionics_power_w;
    for (int j = 0; j < nr; ++j)
      p += rotor_power(c, rotor_thrust_n[static_cast<std::size_t>(k) * nr + j], v_ax, v_perp).electrical_w;
    if (electrical_power_w) electrical_power_w[k] = p;
    if (k > 0) e += 0.5 * (p + prev) * (time_s[k] - time_s[k - 1]);
    prev = p;
  }
  if (!std::isfinite(e))
    return Status::make(StatusCode::kNumerical, "drawn energy not finite: inputs too large");
  if (energy_wh) *energy_wh = e / 3600.0;
  return Status::ok();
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
    if (out.profile_power_w) out.profile_power_w[k] = s.profile_power_w;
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
