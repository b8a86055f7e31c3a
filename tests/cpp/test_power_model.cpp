// Required power along a plan (eqs. 23-28 corrected): closed forms, calibration,
// energy integration, real-time discipline and input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "urbanflight/power/power_model.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight::power {
namespace {

// Ideal-power model: FM = eta = 1 (so kappa = 1 and no profile power), the drag of the
// estimate (the paper's eq. 23): electrical = ideal for non-negative ideal power.
PowerModel ideal_model() {
  PowerModel m;
  m.figure_of_merit = 1.0;
  m.motor_efficiency = 1.0;
  m.drag_source = DragSource::kEstimate;
  return m;
}

TEST(PowerModel, HoverIsNRotorsTimesTPow1p5OverSqrt2RhoA) {
  const VehicleParams v = s1000(9.5);
  const PowerSample s =
      required_power_at(v, ideal_model(), DisturbanceEstimate{}, 0.0, Vec3::Zero(), Vec3::Zero());
  const double t = v.mass_kg * kGravity / 8, a = v.disc_area_m2(0);
  EXPECT_NEAR(s.thrust_n, v.mass_kg * kGravity, 1e-9);
  EXPECT_NEAR(s.induced_velocity_mps, std::sqrt(t / (2 * kAirDensitySeaLevel * a)), 1e-12);
  EXPECT_NEAR(s.ideal_power_w, 8 * std::pow(t, 1.5) / std::sqrt(2 * kAirDensitySeaLevel * a), 1e-9);
  EXPECT_NEAR(s.ideal_power_w, 601.5, 0.5);  // REFERENCE_DATA: "about 600 W"
  EXPECT_EQ(s.regime, RotorRegime::kNormal);
}

TEST(PowerModel, HoverPowerScalesAsThrustToThe1p5) {
  const PowerModel m = ideal_model();
  VehicleParams v = s1000(6.0);
  const double p6 = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).ideal_power_w;
  for (double mass : {7.0, 9.5, 11.0, 20.0}) {
    v.mass_kg = mass;
    const double p = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).ideal_power_w;
    EXPECT_NEAR(p / p6, std::pow(mass / 6.0, 1.5), 1e-12);
  }
}

TEST(PowerModel, SteadyAxialClimbAddsTVcAndUsesClimbInflow) {
  const VehicleParams v = s1000(9.5);
  const double vc = 3.0;
  const PowerSample s = required_power_at(v, ideal_model(), {}, 0, Vec3(0, 0, vc), Vec3::Zero());
  const double t = v.mass_kg * kGravity / 8;
  const double vh = std::sqrt(t / (2 * kAirDensitySeaLevel * v.disc_area_m2(0)));
  const double vi = -vc / 2 + std::sqrt(vc * vc / 4 + vh * vh);
  EXPECT_NEAR(s.sin_alpha, 1.0, 1e-15);
  EXPECT_NEAR(s.induced_velocity_mps, vi, 1e-12);
  EXPECT_NEAR(s.ideal_power_w, 8 * t * (vc + vi), 1e-9);
}

TEST(PowerModel, DragEstimateIsMassNormalisedAndExtrapolatedInForwardTime) {
  // ERRATA 10: T_c = m a - m g - m s_v(tau) with s_v(tau) = s_v(t0) + (tau - t0) s_v_dot.
  const VehicleParams v = s1000(9.5);
  DisturbanceEstimate d;
  d.time_s = 2.0;
  d.drag_accel_mps2 = Vec3(-0.5, 0, 0);
  d.drag_accel_rate_mps3 = Vec3(-0.1, 0, 0);
  d.wind_mps = Vec3(1, 0, 0);
  d.wind_rate_mps2 = Vec3(0.5, 0, 0);
  const double tau = 6.0;
  const Vec3 vel(4, 0, 0);
  const PowerSample s = required_power_at(v, ideal_model(), d, tau, vel, Vec3::Zero());
  const Vec3 sv(-0.5 - 0.1 * 4.0, 0, 0), w(1 + 0.5 * 4.0, 0, 0);
  const Vec3 thrust = v.mass_kg * (Vec3(0, 0, kGravity) - sv);
  EXPECT_NEAR(s.thrust_n, thrust.norm(), 1e-9);
  EXPECT_NEAR(s.airspeed_mps, (vel - w).norm(), 1e-12);
  EXPECT_NEAR(s.sin_alpha, thrust.normalized().dot((vel - w).normalized()), 1e-12);
}

TEST(PowerModel, S1000PresetHitsItsHoverCalibrationTarget) {
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  ASSERT_TRUE(m.validate());
  const double p = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).electrical_power_w;
  EXPECT_NEAR(p, 1500.0, 0.05 * 1500.0);
  EXPECT_NEAR(p, 1500.0, 1e-6);                                     // calibrated exactly
  EXPECT_NEAR(m.figure_of_merit * m.motor_efficiency, 0.40, 0.01);  // REFERENCE_DATA
  // The target is a parameter.
  const PowerModel m2 = s1000_power_model(1300.0);
  EXPECT_NEAR(required_power_at(v, m2, {}, 0, Vec3::Zero(), Vec3::Zero()).electrical_power_w, 1300.0, 1e-6);
}

TEST(PowerModel, HoverIsIdealOverFmEtaAndConstantLoadsAddExactly) {
  // In hover kappa T v_i + (1/FM - kappa) T v_i = T v_i / FM, whatever kappa.
  const VehicleParams v = s1000(9.5);
  const double ideal = ideal_hover_power_w(v, kAirDensitySeaLevel, 9.5);
  for (double kappa : {1.0, 1.15, 1.5}) {
    PowerModel m;
    m.figure_of_merit = 0.6;
    m.motor_efficiency = 0.8;
    m.induced_power_factor = kappa;
    const PowerSample s = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero());
    EXPECT_NEAR(s.electrical_power_w, ideal / (0.6 * 0.8), 1e-9) << kappa;
    EXPECT_NEAR(s.profile_power_w, ideal * (1 / 0.6 - kappa), 1e-9) << kappa;
    m.profile_power_w = 40.0;
    m.avionics_power_w = 15.0;
    EXPECT_NEAR(required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).electrical_power_w,
                ideal / (0.6 * 0.8) + 40.0 / 0.8 + 15.0, 1e-9);
  }
}

// Level cruise along x at speed (the airframe's own drag, still air).
PowerSample cruise(double speed) {
  return required_power_at(s1000(9.5), s1000_power_model(), {}, 0, Vec3(speed, 0, 0), Vec3::Zero());
}

TEST(PowerModel, LevelFlightPowerIsABucket) {
  // Issue 15: a multirotor's power curve falls from hover (induced power drops with
  // edgewise flow) and rises again (parasite c V^3 and profile (1 + k mu^2)).
  const double hover = cruise(0.0).electrical_power_w, vmax = 16.0;  // REFERENCE_DATA max speed
  double p_min = hover, v_min = 0.0;
  for (double s = 0.25; s <= vmax; s += 0.25) {
    const double p = cruise(s).electrical_power_w;
    if (p < p_min) p_min = p, v_min = s;
  }
  EXPECT_GT(v_min, 0.0);
  EXPECT_LT(v_min, vmax);
  EXPECT_LT(p_min, 0.95 * hover);
  EXPECT_GT(cruise(vmax).electrical_power_w, p_min * 1.05);
  EXPECT_GT(cruise(15.0).electrical_power_w, cruise(10.0).electrical_power_w);
  // The parasite power is in T . v_a = -D . v_a: per body axis c_i |v_i|^3, with the free
  // stream split along the disc normal (V sin alpha) and in its plane (V cos alpha).
  const PowerSample s10 = cruise(10.0);
  const VehicleParams v = s1000(9.5);
  const double sa = s10.sin_alpha, ca = std::sqrt(1 - sa * sa);
  const double parasite = v.drag_coeff_n_per_mps2.x() * std::pow(10.0 * ca, 3) +
                          v.drag_coeff_n_per_mps2.z() * std::pow(10.0 * std::abs(sa), 3);
  EXPECT_NEAR(s10.thrust_n * sa * s10.airspeed_mps, parasite, 1e-3 * parasite);
  EXPECT_GT(parasite, 200.0);
}

TEST(PowerModel, AirframeDragFixedPointMatchesTheLevelCruiseBalanceUpToHighAirspeed) {
  // Independent oracle: in steady level flight along x in still air the disc tilts forward by
  // theta with e3 = (sin, 0, cos) and body x = (cos, 0, -sin); the air velocity splits into
  // V cos(theta) along body x and V sin(theta) along e3, so the force balance along body x is
  // m g sin(theta) = c_x V^2 cos^2(theta) (solved here by bisection) and the thrust is
  // T = m g cos(theta) + c_z V^2 sin^2(theta). Up to 28 m/s of air speed (15 m/s flight into a
  // 13 m/s headwind), where the drag exceeds the weight: a fixed point truncated after two
  // refinement passes was 9.7 % off there.
  const VehicleParams v = s1000(9.5);
  const double mg = v.mass_kg * kGravity, cx = v.drag_coeff_n_per_mps2.x(), cz = v.drag_coeff_n_per_mps2.z();
  for (double speed : {2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 28.0}) {
    double lo = 0.0, hi = 0.5 * M_PI;
    for (int i = 0; i < 200; ++i) {
      const double th = 0.5 * (lo + hi);
      (mg * std::sin(th) - cx * speed * speed * std::pow(std::cos(th), 2) > 0.0 ? hi : lo) = th;
    }
    const double th = 0.5 * (lo + hi);
    const double thrust = mg * std::cos(th) + cz * speed * speed * std::pow(std::sin(th), 2);
    const PowerSample s = cruise(speed);
    EXPECT_NEAR(s.thrust_n, thrust, 1e-4 * thrust) << "V = " << speed;
    EXPECT_NEAR(s.sin_alpha, std::sin(th), 1e-4) << "V = " << speed;
  }
}

TEST(PowerModel, DeceleratingRotorsStillPayProfilePower) {
  // Decelerating from 15 m/s the thrust tilts back against the free stream: eq. (28) is
  // negative (the air drives the discs), yet the ESCs draw the profile power.
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  const PowerSample s = required_power_at(v, m, {}, 0, Vec3(15, 0, 0), Vec3(-9, 0, 0));
  ASSERT_LT(s.ideal_power_w, 0.0);
  EXPECT_GT(s.thrust_n, 90.0);
  // Closed form of P_0 (1 + k mu^2) per rotor, mu = V cos(alpha) / (Omega R), Omega = sqrt(T / k_t).
  const double t = s.thrust_n / 8, a = v.disc_area_m2(0), r = v.rotors[0].radius_m;
  const double p0 = (1 / m.figure_of_merit - m.induced_power_factor) * std::pow(t, 1.5) /
                    std::sqrt(2 * m.air_density_kgm3 * a);
  const double mu = s.airspeed_mps * std::sqrt(1 - s.sin_alpha * s.sin_alpha) /
                    (std::sqrt(t / v.thrust_coeff_n_per_radps2) * r);
  const double profile = 8 * p0 * (1 + m.profile_advance_factor * mu * mu);
  EXPECT_NEAR(s.profile_power_w, profile, 1e-9 * profile);
  EXPECT_NEAR(s.electrical_power_w, profile / m.motor_efficiency, 1e-9 * profile);
  // Regeneration only when configured: then the draw falls below the profile power.
  PowerModel regen = m;
  regen.regeneration_efficiency = 0.5;
  EXPECT_LT(required_power_at(v, regen, {}, 0, Vec3(15, 0, 0), Vec3(-9, 0, 0)).electrical_power_w,
            profile / m.motor_efficiency);
}

TEST(PowerModel, NeverBelowProfilePowerWhileThrustCarriesTheVehicle) {
  // Random states (speeds to 20 m/s, accelerations to 8 m/s^2, winds to 10 m/s).
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  std::uint64_t x = 12345;
  auto uni = [&x](double lo, double hi) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(x >> 11) / 9007199254740992.0;
  };
  int negative_ideal = 0;
  for (int i = 0; i < 20000; ++i) {
    DisturbanceEstimate d;
    d.wind_mps = Vec3(uni(-10, 10), uni(-10, 10), uni(-2, 2));
    const Vec3 vel(uni(-20, 20), uni(-20, 20), uni(-5, 5)), acc(uni(-8, 8), uni(-8, 8), uni(-5, 5));
    const PowerSample s = required_power_at(v, m, d, 0, vel, acc);
    ASSERT_GT(s.thrust_n, 0.0);
    ASSERT_GT(s.profile_power_w, 0.0);
    ASSERT_GE(s.electrical_power_w, s.profile_power_w / m.motor_efficiency * (1 - 1e-12));
    negative_ideal += s.ideal_power_w < 0.0;
  }
  EXPECT_GT(negative_ideal, 100) << "the sweep must reach windmilling states";
}

TEST(PowerModel, DrawnPowerOfEqualRotorsInHoverIsTheCalibratedHover) {
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  const int n = 3;
  const double t[n] = {0.0, 1.0, 2.0};
  std::vector<double> thrust(n * 8, v.weight_n() / 8);
  const Vec3 up[n] = {Vec3::UnitZ(), Vec3::UnitZ(), Vec3::UnitZ()};
  const Vec3 still[n] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  double p[n], e = 0.0;
  ASSERT_TRUE(drawn_power_profile(v, m, t, thrust.data(), up, still, n, p, &e));
  for (double pk : p) EXPECT_NEAR(pk, 1500.0, 1e-6);
  EXPECT_NEAR(e, 1500.0 * 2.0 / 3600.0, 1e-9);
  // Unequal thrusts of the same total draw more (P ~ T^1.5 is convex).
  for (int j = 0; j < 8; ++j) thrust[j] *= (j % 2 ? 1.2 : 0.8);
  ASSERT_TRUE(drawn_power_profile(v, m, t, thrust.data(), up, still, n, p, nullptr));
  EXPECT_GT(p[0], 1500.0 * 1.001);
  EXPECT_NEAR(p[1], 1500.0, 1e-6);
  // A negative thrust names the element.
  thrust[9] = -1.0;
  const Status st = drawn_power_profile(v, m, t, thrust.data(), up, still, n, p, nullptr);
  EXPECT_NE(std::string(st.message()).find("rotor_thrust_n[1, 1]"), std::string::npos) << st.message();
}

// A smooth rest-to-rest move along x: s(t) = L (10 u^3 - 15 u^4 + 6 u^5), u = t / T.
void move_sample(double t, double len, double dur, Vec3* v, Vec3* a) {
  const double u = t / dur;
  *v = Vec3(len / dur * (30 * u * u - 60 * u * u * u + 30 * u * u * u * u), 0, 0);
  *a = Vec3(len / (dur * dur) * (60 * u - 180 * u * u + 120 * u * u * u), 0, 0);
}

double move_energy_wh(int n) {
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  std::vector<double> t(n), p(n);
  std::vector<Vec3> vel(n), acc(n);
  for (int k = 0; k < n; ++k) {
    t[k] = 20.0 * k / (n - 1);
    move_sample(t[k], 100.0, 20.0, &vel[k], &acc[k]);
  }
  PowerProfileView out;
  out.electrical_power_w = p.data();
  PowerSummary sum;
  EXPECT_TRUE(power_profile(v, m, {}, t.data(), vel.data(), acc.data(), n, out, &sum));
  EXPECT_NEAR(sum.energy_wh, trapezoid_energy_wh(t.data(), p.data(), n), 1e-12);
  return sum.energy_wh;
}

TEST(PowerModel, EnergyIntegrationConvergesWithSampling) {
  const double e1 = move_energy_wh(51), e2 = move_energy_wh(101), e3 = move_energy_wh(201);
  const double e_fine = move_energy_wh(20001);
  // Trapezoid: error at least O(h^2), so halving the step divides the error by >= 4
  // (here ~16: the power has equal end slopes at rest-to-rest, so the h^2 term cancels).
  EXPECT_LT(std::abs(e3 - e_fine), std::abs(e2 - e_fine));
  EXPECT_LT(std::abs(e2 - e_fine), std::abs(e1 - e_fine));
  EXPECT_GT(std::abs(e1 - e_fine) / std::abs(e2 - e_fine), 3.5);
  EXPECT_NEAR(e3, e_fine, 1e-4 * e_fine);
  // No drag estimate: forward speed (peak 9.4 m/s) lowers induced power (translational
  // lift), so the move costs less than 20 s of hover (8.33 Wh) but more than half of it.
  EXPECT_LT(e_fine, 1500.0 * 20 / 3600);
  EXPECT_GT(e_fine, 0.5 * 1500.0 * 20 / 3600);
}

TEST(PowerModel, ProfileSummaryReportsInitialPeakAndRegimes) {
  const VehicleParams v = s1000(9.5);
  // The estimate's drag (none): at 20 m/s the airframe's own drag would exceed the weight.
  PowerModel m = s1000_power_model();
  m.drag_source = DragSource::kEstimate;
  // Hover, then a slow axial descent (vortex ring), then a fast one (windmill brake).
  const double t[3] = {0.0, 1.0, 2.0};
  const Vec3 vel[3] = {Vec3::Zero(), Vec3(0, 0, -3.0), Vec3(0, 0, -20.0)};
  const Vec3 acc[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  double p[3];
  std::int8_t regime[3];
  PowerProfileView out;
  out.electrical_power_w = p;
  out.regime = regime;
  PowerSummary sum;
  ASSERT_TRUE(power_profile(v, m, {}, t, vel, acc, 3, out, &sum));
  EXPECT_EQ(regime[0], static_cast<std::int8_t>(RotorRegime::kNormal));
  EXPECT_EQ(regime[1], static_cast<std::int8_t>(RotorRegime::kVortexRing));
  EXPECT_EQ(regime[2], static_cast<std::int8_t>(RotorRegime::kWindmillBrake));
  EXPECT_EQ(sum.vortex_ring_samples, 1);
  EXPECT_EQ(sum.windmill_brake_samples, 1);
  EXPECT_NEAR(sum.initial_power_w, 1500.0, 1e-6);
  EXPECT_DOUBLE_EQ(sum.peak_power_w, std::max({p[0], p[1], p[2]}));
  EXPECT_DOUBLE_EQ(sum.duration_s, 2.0);
  for (double x : p) EXPECT_GE(x, 0.0);
}

TEST(PowerModel, PerSampleAndProfileAllocateNothing) {
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  DisturbanceEstimate d;
  d.wind_mps = Vec3(3, 1, 0);
  constexpr int n = 64;
  double t[n], p[n];
  Vec3 vel[n], acc[n];
  for (int k = 0; k < n; ++k) {
    t[k] = 0.1 * k;
    vel[k] = Vec3(0.2 * k, 0, -0.05 * k);
    acc[k] = Vec3(0.3, 0, 0.1);
  }
  PowerProfileView out;
  out.electrical_power_w = p;
  PowerSummary sum;
  double acc_p = 0;
  testing::AllocationScope scope;
  for (int k = 0; k < n; ++k) acc_p += required_power_at(v, m, d, t[k], vel[k], acc[k]).electrical_power_w;
  const Status s = power_profile(v, m, d, t, vel, acc, n, out, &sum);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(s);
  EXPECT_GT(acc_p, 0.0);
}

// Profile against per-sample agreement. With the estimated drag both evaluate the same
// operations (bit for bit but for the warm-started momentum root): 1e-11 relative. With the
// airframe's drag both stop the disc-normal fixed point when the direction moves by less
// than 1e-5 rad, the profile from the previous blocks' drag, the per-sample call from the
// drag-free direction, so each is within r^2 / (1 - r) x 1e-5 rad (r <= 0.7 the contraction
// up to 28 m/s of air speed) of the converged direction, not bit-identical: the direction
// (sin alpha) within 4e-5, the thrust within 4e-5 of itself plus of the drag scale
// c |v_a|^2, the powers within the thrust times the air speed times that angle (the
// parasite and climb terms T . v_a) plus the thrust's tolerance times the power per newton,
// over eta.
struct ProfileAgreement {
  double worst_sin_alpha = 0.0, worst_thrust = 0.0, worst_power = 0.0;  // fraction of the bound
};

void expect_profile_matches_samples(const VehicleParams& v, const PowerModel& m, const DisturbanceEstimate& d,
                                    const std::vector<double>& t, const std::vector<Vec3>& vel,
                                    const std::vector<Vec3>& acc, const std::string& what,
                                    ProfileAgreement* agreement = nullptr) {
  const int n = static_cast<int>(t.size());
  std::vector<double> p(n), pi(n), pp(n), th(n), vi(n), va(n), sa(n);
  std::vector<std::int8_t> reg(n);
  PowerProfileView out{p.data(),  pi.data(), pp.data(), th.data(),
                       vi.data(), va.data(), sa.data(), reg.data()};
  ASSERT_TRUE(power_profile(v, m, d, t.data(), vel.data(), acc.data(), n, out, nullptr)) << what;
  const bool exact = m.drag_source == DragSource::kEstimate;
  const double c_max = v.drag_coeff_n_per_mps2.maxCoeff();
  ProfileAgreement worst;
  for (int k = 0; k < n; ++k) {
    const PowerSample s = required_power_at(v, m, d, t[k], vel[k], acc[k]);
    const auto near = [](double a, double b, double tol) { return std::abs(a - b) <= tol; };
    const auto rel = [](double b) { return 1e-11 * std::max(1.0, std::abs(b)); };
    const double angle = exact ? 0.0 : 4e-5;
    const double tol_sa = exact ? rel(s.sin_alpha) : angle;
    const double tol_th =
        exact ? rel(s.thrust_n)
              : angle * (s.thrust_n + c_max * s.airspeed_mps * s.airspeed_mps) + rel(s.thrust_n);
    const double tol_p = [&](double b) {
      return rel(b) + (angle * s.thrust_n * (s.airspeed_mps + 1.0) + tol_th * (s.airspeed_mps + 10.0)) /
                          m.motor_efficiency;
    }(s.electrical_power_w);
    ASSERT_TRUE(near(sa[k], s.sin_alpha, tol_sa))
        << what << " " << k << ": " << sa[k] << " vs " << s.sin_alpha;
    ASSERT_TRUE(near(th[k], s.thrust_n, tol_th)) << what << " " << k << ": " << th[k] << " vs " << s.thrust_n;
    ASSERT_TRUE(near(p[k], s.electrical_power_w, tol_p))
        << what << " " << k << ": " << p[k] << " vs " << s.electrical_power_w;
    ASSERT_TRUE(near(pi[k], s.ideal_power_w, tol_p)) << what << " " << k;
    ASSERT_TRUE(near(pp[k], s.profile_power_w, tol_p)) << what << " " << k;
    ASSERT_TRUE(near(vi[k], s.induced_velocity_mps, exact ? rel(s.induced_velocity_mps) : 1e-4))
        << what << " " << k;
    ASSERT_TRUE(near(va[k], s.airspeed_mps, rel(s.airspeed_mps))) << what << " " << k;
    if (exact) {
      ASSERT_EQ(reg[k], static_cast<std::int8_t>(s.regime)) << what << " " << k;
    }
    if (!exact) {
      worst.worst_sin_alpha = std::max(worst.worst_sin_alpha, std::abs(sa[k] - s.sin_alpha) / tol_sa);
      worst.worst_thrust = std::max(worst.worst_thrust, std::abs(th[k] - s.thrust_n) / tol_th);
      worst.worst_power = std::max(worst.worst_power, std::abs(p[k] - s.electrical_power_w) / tol_p);
    }
  }
  if (agreement) *agreement = worst;
}

TEST(PowerProfile, BlockedProfileEqualsTheSampleBySampleModel) {
  // power_profile evaluates samples in blocks (pass-major drag fixed point warm-started from
  // the previous blocks' drag) and starts each momentum root from the previous sample's
  // inflow; required_power_at is the plain per-sample evaluation. They must agree sample by
  // sample (to the fixed point's tolerance, expect_profile_matches_samples): random
  // velocities from hover (below 1 m/s, the heading blend) to 25 m/s, steep climbs and
  // descents (vortex ring, windmill), zero thrust (free fall), both drag sources, n not a
  // multiple of the block. Random samples make every warm start a poor one.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VehicleParams v = s1000(9.5);
  constexpr int n = 1003;
  std::vector<double> t(n);
  std::vector<Vec3> vel(n), acc(n);
  for (int trial = 0; trial < 8; ++trial) {
    PowerModel m = s1000_power_model();
    if (trial % 4 == 3) m.drag_source = DragSource::kEstimate;
    DisturbanceEstimate d;
    d.wind_mps = Vec3(4 * u(rng), 4 * u(rng), u(rng));
    d.wind_rate_mps2 = Vec3(0.1 * u(rng), 0.1 * u(rng), 0.0);
    d.drag_accel_mps2 = Vec3(u(rng), u(rng), 0.3 * u(rng));
    const double speed = trial < 4 ? 3.0 : 25.0;
    for (int k = 0; k < n; ++k) {
      t[k] = 0.01 * k;
      vel[k] = Vec3(speed * u(rng), speed * u(rng), 12.0 * u(rng));
      if (k % 5 == 0) vel[k] = Vec3(0.5 * u(rng), 0.5 * u(rng), 0.0);
      acc[k] = Vec3(5 * u(rng), 5 * u(rng), 5 * u(rng));
      if (k % 97 == 0) acc[k] = gravity_enu();  // no thrust
    }
    expect_profile_matches_samples(v, m, d, t, vel, acc, "trial " + std::to_string(trial));
  }
}

TEST(PowerProfile, WarmStartedProfileOfASmoothFlightEqualsThePerSampleModelToTheTolerance) {
  // A smooth flight, as a planned trajectory gives power_profile: a quintic rest-to-rest move
  // of 250 m in 20 s along a diagonal (peak 23 m/s) with a 20 m climb, into a headwind that
  // turns (peak air speed 27 m/s, where the drag approaches the weight and the fixed point
  // contracts slowest), sampled at 2 kHz and, to exercise the extrapolation's cap, on a
  // non-uniform time axis with repeated times. Every sample agrees with the per-sample call
  // to the fixed point's tolerance; on the uniform axis the warm start is a good one.
  const VehicleParams v = s1000(9.5);
  for (int variant = 0; variant < 2; ++variant) {
    const int n = 40001;
    const double dur = 20.0;
    std::vector<double> t(n);
    std::vector<Vec3> vel(n), acc(n);
    const Vec3 dir = Vec3(3.0, 4.0, 0.0).normalized();
    for (int k = 0; k < n; ++k) {
      double tk = dur * k / (n - 1);
      if (variant == 1) tk = dur * std::pow(static_cast<double>(k / 2) / ((n - 1) / 2), 1.5);
      t[k] = tk;
      const double s = tk / dur;
      const double sv = 30 * s * s - 60 * s * s * s + 30 * s * s * s * s;  // d/ds of 10s^3-15s^4+6s^5
      const double sa = 60 * s - 180 * s * s + 120 * s * s * s;
      vel[k] = (250.0 * dir + Vec3(0, 0, 20.0)) * (sv / dur);
      acc[k] = (250.0 * dir + Vec3(0, 0, 20.0)) * (sa / (dur * dur));
    }
    PowerModel m = s1000_power_model();
    DisturbanceEstimate d;
    d.wind_mps = -4.0 * dir;
    d.wind_rate_mps2 = Vec3(0.2, -0.1, 0.0);
    ProfileAgreement worst;
    expect_profile_matches_samples(v, m, d, t, vel, acc, "variant " + std::to_string(variant), &worst);
    RecordProperty("worst_sin_alpha_fraction_" + std::to_string(variant),
                   std::to_string(worst.worst_sin_alpha));
    std::printf("variant %d: worst fraction of the bound: sin_alpha %.3g, thrust %.3g, power %.3g\n", variant,
                worst.worst_sin_alpha, worst.worst_thrust, worst.worst_power);
  }
}

TEST(PowerModel, BadInputNamesTheField) {
  const VehicleParams v = s1000(9.5);
  const double t[2] = {0.0, 1.0};
  const Vec3 z[2] = {Vec3::Zero(), Vec3::Zero()};
  auto msg = [&](const VehicleParams& vv, const PowerModel& mm, const double* tt, const Vec3* vel,
                 const Vec3* acc, int n) {
    const Status s = power_profile(vv, mm, {}, tt, vel, acc, n, PowerProfileView{}, nullptr);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    return std::string(s.message());
  };
  const PowerModel good = s1000_power_model();
  PowerModel m = good;
  m.air_density_kgm3 = 0.0;
  EXPECT_NE(msg(v, m, t, z, z, 2).find("air_density_kgm3"), std::string::npos);
  m = good;
  m.figure_of_merit = -0.1;
  EXPECT_NE(msg(v, m, t, z, z, 2).find("figure_of_merit"), std::string::npos);
  m = good;
  m.motor_efficiency = 1.2;
  EXPECT_NE(msg(v, m, t, z, z, 2).find("motor_efficiency"), std::string::npos);
  m = good;
  m.motor_efficiency = 0.0;
  EXPECT_NE(msg(v, m, t, z, z, 2).find("motor_efficiency"), std::string::npos);
  VehicleParams bad = v;
  bad.rotor_count = 0;
  EXPECT_NE(msg(bad, good, t, z, z, 2).find("rotor_count"), std::string::npos);
  bad = v;
  bad.rotors[3].radius_m = 0.0;
  EXPECT_NE(msg(bad, good, t, z, z, 2).find("radius_m"), std::string::npos);
  EXPECT_NE(msg(v, good, t, z, z, 0).find("empty"), std::string::npos);
  const Vec3 nanv[2] = {Vec3::Zero(), Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0)};
  EXPECT_NE(msg(v, good, t, nanv, z, 2).find("velocity_mps[1]"), std::string::npos);
  const Vec3 infa[2] = {Vec3(0, std::numeric_limits<double>::infinity(), 0), Vec3::Zero()};
  EXPECT_NE(msg(v, good, t, z, infa, 2).find("acceleration_mps2[0]"), std::string::npos);
  const double back[2] = {1.0, 0.0};
  EXPECT_NE(msg(v, good, back, z, z, 2).find("time_s[1]"), std::string::npos);
}

// Fuzz findings (tests/fuzz/corpus/power/repro-*): finite, validated inputs gave an
// infinite electrical power: a subnormal figure of merit (1 / FM overflows) and a huge
// velocity (|v|^2 overflows). Now the first is a named invalid field and the second a
// kNumerical error naming the sample; neither returns a non-finite power.
TEST(PowerProfile, TinyEfficienciesAreRejectedByName) {
  const VehicleParams v = s1000(9.5);
  const double t[2] = {0.0, 1.0};
  const Vec3 z[2] = {Vec3::Zero(), Vec3::Zero()};
  for (double bad : {std::numeric_limits<double>::denorm_min(), 1e-300, 0.009}) {
    PowerModel m = s1000_power_model();
    m.figure_of_merit = bad;
    Status s = power_profile(v, m, {}, t, z, z, 2, PowerProfileView{}, nullptr);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_NE(std::string(s.message()).find("figure_of_merit"), std::string::npos) << s.message();
    m = s1000_power_model();
    m.motor_efficiency = bad;
    s = power_profile(v, m, {}, t, z, z, 2, PowerProfileView{}, nullptr);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_NE(std::string(s.message()).find("motor_efficiency"), std::string::npos) << s.message();
  }
  PowerModel m = s1000_power_model();
  m.figure_of_merit = 0.01;  // the bound itself is valid
  m.motor_efficiency = 0.01;
  double p[2];
  PowerProfileView out;
  out.electrical_power_w = p;
  ASSERT_TRUE(power_profile(v, m, {}, t, z, z, 2, out, nullptr).is_ok());
  EXPECT_TRUE(std::isfinite(p[0]) && p[0] > 0.0);
}

TEST(PowerProfile, OverflowingKinematicsAreANumericalErrorNotInfinity) {
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  const double t[3] = {0.0, 1.0, 2.0};
  const Vec3 vel[3] = {Vec3::Zero(), Vec3(1e160, 0.0, 0.0), Vec3::Zero()};
  const Vec3 acc[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  double p[3];
  PowerProfileView out;
  out.electrical_power_w = p;
  PowerSummary sum;
  const Status s = power_profile(v, m, {}, t, vel, acc, 3, out, &sum);
  EXPECT_EQ(s.code(), StatusCode::kNumerical);
  EXPECT_NE(std::string(s.message()).find("sample 1"), std::string::npos) << s.message();
  EXPECT_NE(std::string(s.message()).find("velocity_mps[1]"), std::string::npos) << s.message();
  // Large but representable inputs still work and stay finite.
  const Vec3 fast[3] = {Vec3::Zero(), Vec3(1e3, 0.0, 0.0), Vec3::Zero()};
  ASSERT_TRUE(power_profile(v, m, {}, t, fast, acc, 3, out, &sum).is_ok());
  EXPECT_TRUE(std::isfinite(sum.energy_wh) && std::isfinite(p[1]));
}

}  // namespace
}  // namespace urbanflight::power
