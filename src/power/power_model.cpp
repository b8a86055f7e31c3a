#include "urbanflight/power/power_model.hpp"

#include "time_series.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {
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
  Vec3 drag_coeff;  // airframe c_D, body axes
  double c_perp;    // (c_x + c_y) / 2, the yaw-free in-plane drag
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
                 0.5 * (v.drag_coeff_n_per_mps2.x() + v.drag_coeff_n_per_mps2.y()),
                 m.drag_source};
}

struct RotorPower {
  double electrical_w;
  double ideal_w;    // eq. (24): T (e3 . v_a + v_i)
  double profile_w;  // P_0 (1 + k mu^2)
  double vi;
  double lambda;  // v_i / v_h
  RotorRegime regime;
};

// One rotor of thrust t >= 0 with axial free stream v_ax = e3 . v_a (+ into the disc from
// above) and edgewise speed v_perp >= 0 (docs/power.md, section 4).
// lambda_guess: a start for the momentum root (0: none), e.g. the previous sample's.
inline RotorPower rotor_power(const Context& c, double t, double v_ax, double v_perp,
                              double lambda_guess = 0.0) noexcept {
  RotorPower r{0.0, 0.0, 0.0, 0.0, 0.0, RotorRegime::kNormal};
  if (t > 0.0) {
    const double vh = std::sqrt(t) * c.inv_sqrt_2_rho_area;
    if (vh > 0.0) {
      const double inv_vh = 1.0 / vh;
      const InducedVelocityResult n =
          induced_velocity_normalized(v_perp * inv_vh, v_ax * inv_vh, lambda_guess);
      r.lambda = n.lambda;
      r.vi = n.lambda * vh;
      r.regime = n.regime;
    }
    const double sqrt_t = std::sqrt(t);
    // Blade profile power, growing with the advance ratio mu = v_perp / (Omega R),
    // Omega = sqrt(T / k_t): P_0 (1 + k mu^2) with P_0 = (1/FM - kappa) T v_h.
    r.profile_w =
        c.profile_coeff * t * sqrt_t + c.profile_coeff * c.profile_mu2_coeff * v_perp * v_perp * sqrt_t;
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
//
// With h = (v_x, v_y, 0) and b = e3 . h, the body axes are x_b = (h - b e3) / n_h and
// y_b = e3 x x_b = (e3 x h) / n_h, n_h = |h - b e3| = sqrt(|h|^2 - b^2), so the components
// along them are v_x = (h . v_a - b (e3 . v_a)) / n_h and v_y = e3 . (h x v_a) / n_h: dot
// products with vectors fixed for the sample (DragSample), no per-pass frame to build.
struct DragSample {
  Vec3 va;        // free stream
  Vec3 h;         // horizontal ground velocity (heading)
  Vec3 h_x_va;    // h x v_a
  Vec3 inertial;  // m (a - g)
  double hh;      // |h|^2
  double h_va;    // h . v_a
  double w;       // weight of the heading axes: 1 from 1 m/s of horizontal speed, |h| below
};

inline DragSample drag_sample(const Vec3& va, const Vec3& v, const Vec3& inertial) noexcept {
  DragSample s;
  s.va = va;
  s.h = Vec3(v.x(), v.y(), 0.0);
  s.h_x_va = s.h.cross(va);
  s.inertial = inertial;
  s.hh = s.h.squaredNorm();
  s.h_va = s.h.dot(va);
  s.w = s.hh >= 1.0 ? 1.0 : std::sqrt(s.hh);
  return s;
}

// The disc normal e3 = T / |T| (up when T = 0) into *e3 and the airframe drag there. The
// two square roots |T| and |T| n_h are independent and share one division.
inline Vec3 airframe_drag_at(const Context& c, const DragSample& s, const Vec3& thrust,
                             Vec3* e3_out) noexcept {
  double t2 = thrust.squaredNorm();
  const bool up = !(t2 > 0.0);
  const Vec3 t = up ? Vec3(0.0, 0.0, 1.0) : thrust;
  if (up) t2 = 1.0;
  const double th = t.dot(s.h);
  const double q = s.hh * t2 - th * th;  // (|T| n_h)^2
  const bool axes = s.hh > 0.0 && q > 1e-18 * s.hh * t2;
  double inv_t = 0.0, inv_n = 0.0;
  if (axes) {
    const double s1 = std::sqrt(t2), s2 = std::sqrt(q);
    const double inv = 1.0 / (s1 * s2);
    inv_t = inv * s2;  // 1 / |T|
    inv_n = inv * t2;  // 1 / n_h = |T| / (|T| n_h)
  } else {
    inv_t = 1.0 / std::sqrt(t2);
  }
  const Vec3 e3 = t * inv_t;
  *e3_out = e3;
  const double v_par = e3.dot(s.va);
  const Vec3 axial = -(c.drag_coeff.z() * v_par * std::abs(v_par)) * e3;
  Vec3 lumped = Vec3::Zero();
  if (s.w < 1.0 || !axes) {
    const Vec3 v_perp = s.va - v_par * e3;
    lumped = -(c.c_perp * v_perp.norm()) * v_perp;
    if (!axes) return axial + lumped;
  }
  const double b = th * inv_t;
  const double vx = (s.h_va - b * v_par) * inv_n;
  const double vy = e3.dot(s.h_x_va) * inv_n;
  const double fx = c.drag_coeff.x() * vx * std::abs(vx) * inv_n;
  const double fy = c.drag_coeff.y() * vy * std::abs(vy) * inv_n;
  const Vec3 heading = -fx * (s.h - b * e3) - fy * e3.cross(s.h);
  if (s.w >= 1.0) return axial + heading;
  return axial + s.w * heading + (1.0 - s.w) * lumped;
}

// The free stream at forward time tau and the inertial force m (a - g) the thrust and the
// drag balance (eq. 23 without the drag).
inline void stream_and_inertial(const Context& c, const DisturbanceEstimate& d, double tau_s, const Vec3& v,
                                const Vec3& a, Vec3* va, Vec3* inertial) noexcept {
  const double dt = tau_s - d.time_s;
  *va = v - d.wind_mps - dt * d.wind_rate_mps2;
  *inertial = c.mass_kg * (a - gravity_enu());
}

// Eq. (23) with the estimated drag (ERRATA 10): s_v_hat is an acceleration, so it is
// scaled by m.
inline Vec3 thrust_with_estimate(const Context& c, const DisturbanceEstimate& d, double tau_s,
                                 const Vec3& inertial) noexcept {
  const double dt = tau_s - d.time_s;
  return inertial - c.mass_kg * (d.drag_accel_mps2 + dt * d.drag_accel_rate_mps3);
}

// The airframe's drag depends on the disc normal, which depends on the thrust: a fixed
// point from the drag-free direction, contracting by about |D| / |T| a pass, stopped when
// the direction moves by less than 1e-5 rad (a few passes below 12 m/s of air speed), at
// most kDragPasses drag evaluations: enough for the contraction near 0.7 a pass where the
// drag exceeds the weight (28 m/s for the S1000; test
// PowerModel.AirframeDragFixedPointMatchesTheLevelCruiseBalanceUpToHighAirspeed). The
// tolerance was 1e-4 rad; it is 1e-5 rad since power_profile warm-starts the fixed point
// (block_thrust_with_airframe_drag): a warm and a cold start then end within r^2 / (1 - r)
// x 1e-5 rad of the fixed point (r the contraction), and a profile's energy no longer
// depends on its sampling through where each sample's iteration stopped (test
// PowerModel.EnergyIntegrationConvergesWithSampling fails at 1e-4 rad with the warm start).
constexpr int kDragPasses = 32;
constexpr double kDragTolerance2 = 1e-10;  // (1e-5 rad)^2, on the squared move
inline Vec3 thrust_with_airframe_drag(const Context& c, const DragSample& s) noexcept {
  Vec3 e3;
  Vec3 thrust = s.inertial - airframe_drag_at(c, s, s.inertial, &e3);
  for (int pass = 1; pass < kDragPasses; ++pass) {
    Vec3 e3_next;
    const Vec3 drag = airframe_drag_at(c, s, thrust, &e3_next);
    const double moved = (e3_next - e3).squaredNorm();
    e3 = e3_next;
    thrust = s.inertial - drag;
    if (moved < kDragTolerance2) break;
  }
  return thrust;
}

// The rotor power of the thrust T_c in the free stream v_a (eqs. 25-28).
// lambda_guess: a start for the momentum root (0: none); *lambda_out (may be null) gets
// the mean rotor's lambda, the next sample's start along a profile.
inline PowerSample finish(const Context& c, const Vec3& thrust, const Vec3& va, double lambda_guess = 0.0,
                          double* lambda_out = nullptr) noexcept {
  PowerSample s;
  const double t_norm = thrust.norm();
  const double v_norm = va.norm();
  // Eq. (27): the thrust direction at the same forward time tau.
  double sin_alpha = 0.0;
  const double tv = thrust.dot(va);
  if (t_norm > 0.0 && v_norm > 0.0) sin_alpha = std::clamp(tv / (t_norm * v_norm), -1.0, 1.0);
  const double cos_alpha = std::sqrt(std::max(0.0, (1.0 - sin_alpha) * (1.0 + sin_alpha)));
  // The mean rotor (the plan gives the total thrust only, paper after eq. 25).
  const RotorPower r =
      rotor_power(c, t_norm * c.inv_rotor_count, v_norm * sin_alpha, v_norm * cos_alpha, lambda_guess);
  if (lambda_out) *lambda_out = r.lambda;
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

inline PowerSample sample(const Context& c, const DisturbanceEstimate& d, double tau_s, const Vec3& v,
                          const Vec3& a) noexcept {
  Vec3 va, inertial;
  stream_and_inertial(c, d, tau_s, v, a, &va, &inertial);
  const Vec3 thrust = c.drag_source == DragSource::kEstimate
                          ? thrust_with_estimate(c, d, tau_s, inertial)
                          : thrust_with_airframe_drag(c, drag_sample(va, v, inertial));
  return finish(c, thrust, va);
}

// The thrusts of kBlock consecutive samples with the airframe's drag: the same fixed point
// and stopping rule as thrust_with_airframe_drag, sample by sample, but pass-major, so that
// the samples' independent square-root and division chains overlap in the CPU instead of
// each waiting for the previous one. With drag_start null every lane starts from the
// drag-free direction (bit-identical to sample()). Otherwise lane j starts from the drag
// drag_start[j] (along a profile the drag of the same lane one and two blocks earlier,
// extrapolated in time: power_profile), which on a smooth flight is already within the
// tolerance of the fixed point, so a sample costs two drag evaluations (the benchmark
// fixture, benchmarks/bench_power.cpp: 2.00 a sample, 4.57 from the drag-free direction at
// the former 1e-4 rad); a lane that has not stopped after kWarmPasses is a poor start (a jump in the
// samples) and is redone from the drag-free direction, so that the warm start never changes
// where the iteration ends beyond its tolerance (test
// PowerProfile.BlockedProfileEqualsTheSampleBySampleModel). The loop ends when every lane
// has stopped. drag_out[j] gets the drag the returned thrust balances (the next start).
constexpr int kBlock = 8;
constexpr int kWarmPasses = 4;
inline void block_thrust_with_airframe_drag(const Context& c, const DragSample* s, const Vec3* drag_start,
                                            int lanes, Vec3* thrust, Vec3* drag_out) noexcept {
  Vec3 e3[kBlock];
  bool done[kBlock];
  for (int j = 0; j < lanes; ++j) {
    const Vec3 start = drag_start ? Vec3(s[j].inertial - drag_start[j]) : s[j].inertial;
    drag_out[j] = airframe_drag_at(c, s[j], start, &e3[j]);
    thrust[j] = s[j].inertial - drag_out[j];
    done[j] = false;
  }
  const int passes = drag_start ? kWarmPasses : kDragPasses;
  bool all_done = false;
  for (int pass = 1; pass < passes && !all_done; ++pass) {
    all_done = true;
    for (int j = 0; j < lanes; ++j) {
      if (done[j]) continue;
      Vec3 e3_next;
      drag_out[j] = airframe_drag_at(c, s[j], thrust[j], &e3_next);
      const double moved = (e3_next - e3[j]).squaredNorm();
      e3[j] = e3_next;
      thrust[j] = s[j].inertial - drag_out[j];
      done[j] = moved < kDragTolerance2;
      all_done &= done[j];
    }
  }
  if (all_done || !drag_start) return;
  for (int j = 0; j < lanes; ++j) {
    if (done[j]) continue;
    thrust[j] = thrust_with_airframe_drag(c, s[j]);
    drag_out[j] = s[j].inertial - thrust[j];
  }
}

// The warm start of a lane: the drag d1 at tau1 extrapolated linearly through d2 at tau2 <
// tau1 to tau (tau >= tau1), the slope's reach capped at one step of the history (a
// non-uniform or jumping time axis falls back towards d1). Only a start: the fixed point
// still runs to its tolerance from it.
inline Vec3 drag_warm_start(const Vec3& d1, double tau1, const Vec3& d2, double tau2, double tau) noexcept {
  const double span = tau1 - tau2;
  if (!(span > 0.0)) return d1;
  const double f = std::min(1.0, (tau - tau1) / span);
  return d1 + f * (d1 - d2);
}

}  // namespace

Status PowerModel::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("air_density_kgm3", air_density_kgm3));
  URBANFLIGHT_RETURN_IF_ERROR(efficiency("figure_of_merit", figure_of_merit));
  URBANFLIGHT_RETURN_IF_ERROR(efficiency("motor_efficiency", motor_efficiency));
  if (!std::isfinite(induced_power_factor) || induced_power_factor < 1.0 || induced_power_factor > 3.0)
    return Status::invalid("induced_power_factor", induced_power_factor, "must be in [1, 3]");
  if (!std::isfinite(profile_advance_factor) || profile_advance_factor < 0.0 || profile_advance_factor > 20.0)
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
    case DragSource::kAirframe:
      return "airframe";
    case DragSource::kEstimate:
      return "estimate";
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
                              const DisturbanceEstimate& disturbance, double tau_s, const Vec3& velocity_mps,
                              const Vec3& acceleration_mps2) noexcept {
  return sample(make_context(vehicle, model), disturbance, tau_s, velocity_mps, acceleration_mps2);
}

Status drawn_power_profile(const VehicleParams& vehicle, const PowerModel& model, const double* time_s,
                           const double* rotor_thrust_n, const Vec3* disc_normal,
                           const Vec3* air_velocity_mps, int n, double* electrical_power_w,
                           double* energy_wh) noexcept {
  if (n < 1) return Status::make(StatusCode::kInvalidInput, "time_s: n = %d samples, needs at least one", n);
  if (time_s == nullptr || rotor_thrust_n == nullptr || disc_normal == nullptr || air_velocity_mps == nullptr)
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
        return Status::make(StatusCode::kInvalidInput, "rotor_thrust_n[%d, %d] = %g: must be finite and >= 0",
                            k, j, t);
    }
    const double nn = disc_normal[k].norm();
    if (!all_finite(disc_normal[k]) || std::abs(nn - 1.0) > 1e-3)
      return Status::make(StatusCode::kInvalidInput,
                          "disc_normal[%d]: must be a finite unit vector (|n| = %g)", k, nn);
    if (!all_finite(air_velocity_mps[k]) || air_velocity_mps[k].norm() > 1e6)
      return Status::make(StatusCode::kInvalidInput, "air_velocity_mps[%d]: must be finite, below 1e6 m/s",
                          k);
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
                     const DisturbanceEstimate& disturbance, const double* tau_s, const Vec3* velocity_mps,
                     const Vec3* acceleration_mps2, int n, PowerProfileView out,
                     PowerSummary* summary) noexcept {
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
      return Status::make(StatusCode::kInvalidInput, "time_s[%d] = %g: must be non-decreasing (previous %g)",
                          k, tau_s[k], tau_s[k - 1]);
    if (!all_finite(velocity_mps[k]))
      return Status::make(StatusCode::kInvalidInput, "velocity_mps[%d]: must be finite", k);
    if (!all_finite(acceleration_mps2[k]))
      return Status::make(StatusCode::kInvalidInput, "acceleration_mps2[%d]: must be finite", k);
  }
  const Context c = make_context(vehicle, model);
  PowerSummary sum;
  double prev_p = 0.0;
  bool outputs_finite = true;
  Vec3 va[kBlock], inertial[kBlock], thrust[kBlock];
  DragSample lane[kBlock];
  // Per lane: the drag of the same lane one (d1, at t1) and two (d2, at t2) blocks earlier,
  // the fixed point's warm start (the first block starts drag-free).
  Vec3 d1[kBlock], d2[kBlock], start[kBlock], drag[kBlock];
  double t1[kBlock], t2[kBlock];
  int blocks_done = 0;
  double lambda_prev = 0.0;
  for (int k = 0; k < n; ++k) {
    const int j = k % kBlock;
    if (j == 0) {
      const int lanes = std::min(kBlock, n - k);
      for (int i = 0; i < lanes; ++i)
        stream_and_inertial(c, disturbance, tau_s[k + i], velocity_mps[k + i], acceleration_mps2[k + i],
                            &va[i], &inertial[i]);
      if (c.drag_source == DragSource::kEstimate) {
        for (int i = 0; i < lanes; ++i)
          thrust[i] = thrust_with_estimate(c, disturbance, tau_s[k + i], inertial[i]);
      } else {
        for (int i = 0; i < lanes; ++i) {
          lane[i] = drag_sample(va[i], velocity_mps[k + i], inertial[i]);
          if (blocks_done > 0)
            start[i] = blocks_done == 1 ? d1[i] : drag_warm_start(d1[i], t1[i], d2[i], t2[i], tau_s[k + i]);
        }
        block_thrust_with_airframe_drag(c, lane, blocks_done > 0 ? start : nullptr, lanes, thrust, drag);
        for (int i = 0; i < lanes; ++i) {
          d2[i] = d1[i];
          t2[i] = t1[i];
          d1[i] = drag[i];
          t1[i] = tau_s[k + i];
        }
        ++blocks_done;
      }
    }
    // The previous sample's inflow starts the momentum root (consecutive samples are close).
    const PowerSample s = finish(c, thrust[j], va[j], lambda_prev, &lambda_prev);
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

}  // namespace urbanflight
