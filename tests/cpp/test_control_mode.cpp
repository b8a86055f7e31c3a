// The controller chosen by name and the gain-scale check, the one place every entry point
// (track, the mission's ClosedLoop, BaselineController) validates them.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "urbanflight/control/control_mode.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {

TEST(ControlMode, ParsesBothNamesAndRoundTrips) {
  for (ControlMode m : {ControlMode::kAdaptive, ControlMode::kBaseline}) {
    ControlMode parsed = m == ControlMode::kAdaptive ? ControlMode::kBaseline : ControlMode::kAdaptive;
    ASSERT_TRUE(parse_control_mode("controller", to_string(m), &parsed).is_ok());
    EXPECT_EQ(parsed, m);
  }
}

TEST(ControlMode, RejectsOtherNamesNamingTheField) {
  for (const char* bad : {"pid", "", "Adaptive", "adaptive ", static_cast<const char*>(nullptr)}) {
    ControlMode m = ControlMode::kBaseline;
    const Status s = parse_control_mode("controller", bad, &m);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_EQ(std::string(s.message()).rfind("controller = '", 0), 0u) << s.message();
    EXPECT_NE(std::strstr(s.message(), "'adaptive' or 'baseline'"), nullptr) << s.message();
    EXPECT_EQ(m, ControlMode::kBaseline);  // untouched
  }
}

TEST(ControlMode, TrackingParamsForChecksTheGainScaleAndScalesTheTrueGains) {
  const VehicleParams v = s1000();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {0.0, -1.0, nan, inf}) {
    TrackingControllerParams p;
    p.position.kp_per_s2 = 123.0;  // a marker: untouched on error
    const Status s = tracking_params_for(v, "adaptive", bad, &p);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_EQ(std::string(s.message()).rfind("baseline_gain_scale = ", 0), 0u) << s.message();
    EXPECT_EQ(p.position.kp_per_s2, 123.0);
  }
  TrackingControllerParams p;
  ASSERT_TRUE(tracking_params_for(v, "baseline", 0.5, &p).is_ok());
  EXPECT_EQ(p.mode, ControlMode::kBaseline);
  // True gains = 0.5 x nominal, gain by gain; the nominal ones are what the vehicle gives.
  const BaselineGains nominal = nominal_baseline_gains(v);
  EXPECT_DOUBLE_EQ(p.baseline_true.altitude_kp_per_s2, 0.5 * nominal.altitude_kp_per_s2);
  EXPECT_DOUBLE_EQ(p.baseline_nominal.altitude_kp_per_s2, nominal.altitude_kp_per_s2);
}

}  // namespace urbanflight
