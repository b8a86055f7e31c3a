// Required power along a plan (eqs. 23-28 corrected): closed forms, calibration,
// energy integration, real-time discipline and input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "urbanflight/power/power_model.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight::power {
namespace {

// Ideal-power model: FM = eta = 1, so electrical = ideal for non-negative ideal power.
PowerModel ideal_model() {
  PowerModel m;
  m.figure_of_merit = 1.0;
  m.motor_efficiency = 1.0;
  return m;
}

TEST(PowerModel, HoverIsNRotorsTimesTPow1p5OverSqrt2RhoA) {
  const VehicleParams v = presets::s1000(9.5);
  const PowerSample s = required_power_at(v, ideal_model(), DisturbanceEstimate{}, 0.0,
                                          Vec3::Zero(), Vec3::Zero());
  const double t = v.mass_kg * kGravity / 8, a = v.disc_area_m2(0);
  EXPECT_NEAR(s.thrust_n, v.mass_kg * kGravity, 1e-9);
  EXPECT_NEAR(s.induced_velocity_mps, std::sqrt(t / (2 * kAirDensitySeaLevel * a)), 1e-12);
  EXPECT_NEAR(s.ideal_power_w, 8 * std::pow(t, 1.5) / std::sqrt(2 * kAirDensitySeaLevel * a), 1e-9);
  EXPECT_NEAR(s.ideal_power_w, 601.5, 0.5);  // REFERENCE_DATA: "about 600 W"
  EXPECT_EQ(s.regime, RotorRegime::kNormal);
}

TEST(PowerModel, HoverPowerScalesAsThrustToThe1p5) {
  const PowerModel m = ideal_model();
  VehicleParams v = presets::s1000(6.0);
  const double p6 = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).ideal_power_w;
  for (double mass : {7.0, 9.5, 11.0, 20.0}) {
    v.mass_kg = mass;
    const double p = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).ideal_power_w;
    EXPECT_NEAR(p / p6, std::pow(mass / 6.0, 1.5), 1e-12);
  }
}

TEST(PowerModel, SteadyAxialClimbAddsTVcAndUsesClimbInflow) {
  const VehicleParams v = presets::s1000(9.5);
  const double vc = 3.0;
  const PowerSample s =
      required_power_at(v, ideal_model(), {}, 0, Vec3(0, 0, vc), Vec3::Zero());
  const double t = v.mass_kg * kGravity / 8;
  const double vh = std::sqrt(t / (2 * kAirDensitySeaLevel * v.disc_area_m2(0)));
  const double vi = -vc / 2 + std::sqrt(vc * vc / 4 + vh * vh);
  EXPECT_NEAR(s.sin_alpha, 1.0, 1e-15);
  EXPECT_NEAR(s.induced_velocity_mps, vi, 1e-12);
  EXPECT_NEAR(s.ideal_power_w, 8 * t * (vc + vi), 1e-9);
}

TEST(PowerModel, DragEstimateIsMassNormalisedAndExtrapolatedInForwardTime) {
  // ERRATA 10: T_c = m a - m g - m s_v(tau) with s_v(tau) = s_v(t0) + (tau - t0) s_v_dot.
  const VehicleParams v = presets::s1000(9.5);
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
  const VehicleParams v = presets::s1000(9.5);
  const PowerModel m = s1000_power_model();
  ASSERT_TRUE(m.validate());
  const double p = required_power_at(v, m, {}, 0, Vec3::Zero(), Vec3::Zero()).electrical_power_w;
  EXPECT_NEAR(p, 1500.0, 0.05 * 1500.0);
  EXPECT_NEAR(p, 1500.0, 1e-6);  // calibrated exactly
  EXPECT_NEAR(m.figure_of_merit * m.motor_efficiency, 0.40, 0.01);  // REFERENCE_DATA
  // The target is a parameter.
  const PowerModel m2 = s1000_power_model(1300.0);
  EXPECT_NEAR(required_power_at(v, m2, {}, 0, Vec3::Zero(), Vec3::Zero()).electrical_power_w,
              1300.0, 1e-6);
}

TEST(PowerModel, ElectricalPowerDividesByFigureOfMeritAndEfficiencyPlusProfile) {
  const VehicleParams v = presets::s1000(9.5);
  PowerModel m;
  m.figure_of_merit = 0.6;
  m.motor_efficiency = 0.8;
  m.profile_power_w = 40.0;
  m.avionics_power_w = 15.0;
  const PowerSample s = required_power_at(v, m, {}, 0, Vec3(5, 0, 0.5), Vec3(0.2, 0, 0));
  EXPECT_NEAR(s.electrical_power_w, (s.ideal_power_w / 0.6 + 40.0) / 0.8 + 15.0, 1e-9);
}

// A smooth rest-to-rest move along x: s(t) = L (10 u^3 - 15 u^4 + 6 u^5), u = t / T.
void move_sample(double t, double len, double dur, Vec3* v, Vec3* a) {
  const double u = t / dur;
  *v = Vec3(len / dur * (30 * u * u - 60 * u * u * u + 30 * u * u * u * u), 0, 0);
  *a = Vec3(len / (dur * dur) * (60 * u - 180 * u * u + 120 * u * u * u), 0, 0);
}

double move_energy_wh(int n) {
  const VehicleParams v = presets::s1000(9.5);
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
  EXPECT_GT((e1 - e_fine) / (e2 - e_fine), 3.5);
  EXPECT_NEAR(e3, e_fine, 1e-4 * e_fine);
  // No drag estimate: forward speed (peak 9.4 m/s) lowers induced power (translational
  // lift), so the move costs less than 20 s of hover (8.33 Wh) but more than half of it.
  EXPECT_LT(e_fine, 1500.0 * 20 / 3600);
  EXPECT_GT(e_fine, 0.5 * 1500.0 * 20 / 3600);
}

TEST(PowerModel, ProfileSummaryReportsInitialPeakAndRegimes) {
  const VehicleParams v = presets::s1000(9.5);
  const PowerModel m = s1000_power_model();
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
  const VehicleParams v = presets::s1000(9.5);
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

TEST(PowerModel, BadInputNamesTheField) {
  const VehicleParams v = presets::s1000(9.5);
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
  const VehicleParams v = presets::s1000(9.5);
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
  const VehicleParams v = presets::s1000(9.5);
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
