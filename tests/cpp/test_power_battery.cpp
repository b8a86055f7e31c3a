// Battery energy budget, plan verdict and hover endurance.
#include <gtest/gtest.h>

#include <cstring>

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
  ASSERT_TRUE(hover_endurance(presets::s1000(9.5), s1000_power_model(), b, 9.5, &h));
  EXPECT_NEAR(h.hover_power_w, 1500.0, 1e-6);
  EXPECT_NEAR(h.endurance_s / 60.0, 13.32, 0.01);
  // Heavier takeoff: endurance drops as m^-1.5.
  HoverEndurance h11;
  ASSERT_TRUE(hover_endurance(presets::s1000(9.5), s1000_power_model(), b, 11.0, &h11));
  EXPECT_NEAR(h.endurance_s / h11.endurance_s, std::pow(11.0 / 9.5, 1.5), 1e-9);
}

TEST(Battery, BadInputNamesTheField) {
  struct Case { Battery b; const char* field; };
  Battery base;
  Case cases[6] = {{base, "cells"}, {base, "capacity_mah"}, {base, "cell_voltage_v"},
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
  EXPECT_NE(std::strstr(hover_endurance(presets::s1000(), s1000_power_model(), base, 0.0, &h).message(),
                        "takeoff_mass_kg"),
            nullptr);
}

}  // namespace
}  // namespace urbanflight::power
