// Battery energy budget, plan verdict and hover endurance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "alloc_counter.hpp"

#include "urbanflight/power/battery.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight::power {
namespace {

TEST(Battery, EnergyBudgetFollowsCellsCapacityUsableAndReserve) {
  Battery b;
  b.cells = 6;
  b.capacity_mah = 15000;
  b.cell_voltage_v = 3.7;
  b.usable_fraction = 0.8;
  b.reserve_fraction = 0.25;
  b.state_of_charge = 0.5;
  ASSERT_TRUE(b.validate());
  EXPECT_NEAR(b.nominal_energy_wh(), 333.0, 1e-9);
  EXPECT_NEAR(b.available_energy_wh(), 333.0 * 0.8 * 0.5 * 0.75, 1e-9);
}

TEST(Battery, VerdictReportsNeededAvailableMargin) {
  Battery b;
  BatteryVerdict v;
  ASSERT_TRUE(battery_check(100.0, b, &v));
  EXPECT_NEAR(v.energy_available_wh, b.available_energy_wh(), 1e-12);
  EXPECT_NEAR(v.margin_wh, v.energy_available_wh - 100.0, 1e-12);
  EXPECT_TRUE(v.ok);
  ASSERT_TRUE(battery_check(1000.0, b, &v));
  EXPECT_FALSE(v.ok);
  EXPECT_LT(v.margin_fraction, 0.0);
}

TEST(Battery, S1000HoverEnduranceIsAboutTheQuotedFigure) {
  // REFERENCE_DATA: ~15 min at 15 000 mAh, 9.5 kg, ~1500 W (both figures uncertain).
  // 6S x 3.7 V x 15 Ah = 333 Wh; with the whole pack, 333 Wh / 1500 W = 13.3 min.
  Battery b;
  b.capacity_mah = 15000;
  b.usable_fraction = 1.0;
  b.reserve_fraction = 0.0;
  HoverEndurance h;
  ASSERT_TRUE(hover_endurance(s1000(9.5), s1000_power_model(), b, 9.5, &h));
  EXPECT_NEAR(h.hover_power_w, 1500.0, 1e-6);
  EXPECT_NEAR(h.endurance_s / 60.0, 13.32, 0.01);
  // Heavier takeoff: endurance drops as m^-1.5.
  HoverEndurance h11;
  ASSERT_TRUE(hover_endurance(s1000(9.5), s1000_power_model(), b, 11.0, &h11));
  EXPECT_NEAR(h.endurance_s / h11.endurance_s, std::pow(11.0 / 9.5, 1.5), 1e-9);
}

TEST(Battery, BadInputNamesTheField) {
  struct Case {
    Battery b;
    const char* field;
  };
  Battery base;
  Case cases[6] = {{base, "cells"},           {base, "capacity_mah"},     {base, "cell_voltage_v"},
                   {base, "usable_fraction"}, {base, "reserve_fraction"}, {base, "state_of_charge"}};
  cases[0].b.cells = 0;
  cases[1].b.capacity_mah = -1;
  cases[2].b.cell_voltage_v = 0;
  cases[3].b.usable_fraction = 1.5;
  cases[4].b.reserve_fraction = 1.0;
  cases[5].b.state_of_charge = -0.1;
  for (const Case& c : cases) {
    const Status s = c.b.validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_NE(std::strstr(s.message(), c.field), nullptr) << s.message();
  }
  BatteryVerdict v;
  EXPECT_NE(std::strstr(battery_check(-1.0, base, &v).message(), "energy_needed_wh"), nullptr);
  HoverEndurance h;
  EXPECT_NE(
      std::strstr(hover_endurance(s1000(), s1000_power_model(), base, 0.0, &h).message(), "takeoff_mass_kg"),
      nullptr);
}

// One cell with a linear OCV 3.0 V (empty) to 4.2 V (full), R0, one RC pair.
Battery linear_cell() {
  Battery b;
  b.cells = 1;
  b.capacity_mah = 5000.0;
  b.ocv_points = 2;
  b.ocv_soc[0] = 0.0, b.ocv_soc[1] = 1.0;
  b.ocv_v[0] = 3.0, b.ocv_v[1] = 4.2;
  b.internal_resistance_ohm = 0.01;
  b.rc_resistance_ohm = 0.005;
  b.rc_capacitance_f = 2000.0;  // tau = 10 s
  b.cutoff_voltage_v = 3.3;
  return b;
}

TEST(BatteryCircuit, ConstantCurrentDischargeMatchesTheClosedForm) {
  // V(t) = OCV(SoC0 - I t / 3600 Q) - R0 I - R1 I (1 - exp(-t / R1 C1)).
  const Battery b = linear_cell();
  const double current = 10.0, q_ah = 5.0, tau = 10.0;
  auto closed = [&](double t) {
    return 3.0 + 1.2 * (1.0 - current * t / (3600 * q_ah)) - 0.01 * current -
           0.005 * current * (1 - std::exp(-t / tau));
  };
  const int n = 1501;  // to SoC 1/6, inside the table
  std::vector<double> t(n), load(n, current), v(n), soc(n);
  for (int k = 0; k < n; ++k) t[k] = 1.0 * k;
  DischargeSummary sum;
  ASSERT_TRUE(
      discharge(b, LoadKind::kCurrent, t.data(), load.data(), n, v.data(), nullptr, soc.data(), &sum));
  for (int k = 0; k < n; k += 50) {
    EXPECT_NEAR(v[k], closed(t[k]), 1e-9) << "t = " << t[k];
    EXPECT_NEAR(soc[k], 1.0 - current * t[k] / (3600 * q_ah), 1e-12);
  }
  // Cut-off: the root of the closed form (bisection) at 3.3 V.
  double lo = 0.0, hi = 1500.0;
  for (int i = 0; i < 200; ++i) ((closed(0.5 * (lo + hi)) > 3.3) ? lo : hi) = 0.5 * (lo + hi);
  ASSERT_TRUE(sum.cutoff_reached);
  EXPECT_NEAR(sum.cutoff_time_s, lo, 1e-3);
  EXPECT_NEAR(sum.final_soc, 1.0 - current * 1500.0 / (3600 * q_ah), 1e-12);
  // Energy drawn: integral of V I dt against the closed form (trapezoid of 1 s steps).
  double e = 0.0;
  for (int k = 1; k < n; ++k) e += 0.5 * (closed(t[k]) + closed(t[k - 1])) * current / 3600.0;
  EXPECT_NEAR(sum.energy_wh, e, 1e-6 * e);
}

TEST(BatteryCircuit, ConstantPowerDrawsMoreCurrentAsTheVoltageSags) {
  // P = V I per sample, and the energy drawn equals the integral of P.
  const Battery b = linear_cell();
  const int n = 601;
  std::vector<double> t(n), p(n, 40.0), v(n), i(n);
  for (int k = 0; k < n; ++k) t[k] = 2.0 * k;
  DischargeSummary sum;
  ASSERT_TRUE(discharge(b, LoadKind::kPower, t.data(), p.data(), n, v.data(), i.data(), nullptr, &sum));
  for (int k = 0; k < n; k += 60) EXPECT_NEAR(v[k] * i[k], 40.0, 1e-9);
  for (int k = 1; k < n; ++k) EXPECT_GT(i[k], i[k - 1]);
  EXPECT_NEAR(sum.energy_wh, 40.0 * 1200.0 / 3600.0, 1e-3);
  EXPECT_FALSE(sum.power_limited);
  // More than E^2 / 4 R0 cannot be delivered: flagged, still finite.
  std::vector<double> big(n, 1000.0);
  ASSERT_TRUE(discharge(b, LoadKind::kPower, t.data(), big.data(), n, v.data(), nullptr, nullptr, &sum));
  EXPECT_TRUE(sum.power_limited);
  EXPECT_TRUE(sum.cutoff_reached);
  for (double x : v) EXPECT_TRUE(std::isfinite(x));
}

TEST(BatteryCircuit, S1000HoverSagsAndReachesTheCutoffNearTheEnergyEndurance) {
  // 1500 W hover on the default 6S 15 Ah pack: the voltage under load starts below the
  // 25.2 V rest voltage by about I (R0 + ...) and the cut-off comes before the whole
  // pack's 13.3 min energy endurance (usable energy < nominal).
  Battery b;
  const double t[2] = {0.0, 60.0}, p[2] = {1500.0, 1500.0};
  BatteryVerdict v;
  ASSERT_TRUE(battery_check_profile(b, t, p, 2, &v));
  ASSERT_TRUE(v.has_voltage);
  const double i0 = 1500.0 / 25.2;
  EXPECT_LT(v.voltage_at_goal_v,
            6 * b.open_circuit_voltage_v(v.soc_at_goal) - i0 * 6 * b.internal_resistance_ohm * 0.99);
  EXPECT_GT(v.time_to_cutoff_s, 60.0 * 8);
  EXPECT_LT(v.time_to_cutoff_s, 60.0 * 13.33);
  EXPECT_NEAR(v.cutoff_margin_s, v.time_to_cutoff_s - 60.0, 1e-9);
  EXPECT_FALSE(v.cutoff_before_goal);
  EXPECT_TRUE(v.ok);
  EXPECT_NEAR(v.energy_needed_wh, 1500.0 * 60 / 3600.0, 1e-9);
  // Half charge: the cut-off comes about half as late.
  b.state_of_charge = 0.5;
  BatteryVerdict half;
  ASSERT_TRUE(battery_check_profile(b, t, p, 2, &half));
  EXPECT_LT(half.time_to_cutoff_s, 0.6 * v.time_to_cutoff_s);
}

TEST(BatteryCircuit, DischargeAllocatesNothingAndNamesBadInput) {
  const Battery b = linear_cell();
  const double t[3] = {0.0, 1.0, 2.0}, p[3] = {10.0, 20.0, 30.0};
  double v[3];
  DischargeSummary sum;
  {
    testing::AllocationScope count;
    ASSERT_TRUE(discharge(b, LoadKind::kPower, t, p, 3, v, nullptr, nullptr, &sum));
    EXPECT_EQ(count.allocations(), 0u);
  }
  const double bad_p[3] = {10.0, -1.0, 30.0};
  Status s = discharge(b, LoadKind::kPower, t, bad_p, 3, v, nullptr, nullptr, &sum);
  EXPECT_NE(std::strstr(s.message(), "power_w[1]"), nullptr) << s.message();
  const double bad_t[3] = {0.0, 2.0, 1.0};
  s = discharge(b, LoadKind::kCurrent, bad_t, p, 3, v, nullptr, nullptr, &sum);
  EXPECT_NE(std::strstr(s.message(), "time_s[2]"), nullptr) << s.message();
  Battery c = b;
  c.ocv_soc[1] = 0.0;
  EXPECT_NE(std::strstr(c.validate().message(), "ocv_soc[1]"), nullptr);
  c = b;
  c.cutoff_voltage_v = 5.0;
  EXPECT_NE(std::strstr(c.validate().message(), "cutoff_voltage_v"), nullptr);
  c = b;
  c.internal_resistance_ohm = 0.0;
  EXPECT_NE(std::strstr(c.validate().message(), "internal_resistance_ohm"), nullptr);
}

}  // namespace
}  // namespace urbanflight::power
