// libFuzzer harness: Planner::plan from raw waypoints, limits, options, start
// state and disturbance estimate decoded from the fuzz bytes.
// Checks: no crash / sanitizer report / hang; a non-ok Status carries a known
// error code and a message; an ok plan is finite everywhere, starts at the start
// state, passes every passed point at its time, accounts for every input
// waypoint (passed or skipped), ends at rest at the last waypoint and keeps
// thrust, tilt and body rate within the limits.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "../../cpp/planning_oracle.hpp"
#include "fuzz_input.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;
using urbanflight::fuzz::check;

namespace {

PlannerLimits decode_limits(fuzz::Input& in) {
  PlannerLimits l;
  if (in.flag()) l = PlannerLimits::from_vehicle(s1000(4.0 + 7.0 * in.unit()), TrackingMargins::none());
  const std::uint32_t mask = in.u32();
  if (mask & (1u << 0)) l.min_thrust_mps2 = in.number(0.0, 9.0);
  if (mask & (1u << 1)) l.max_thrust_mps2 = in.number(9.9, 40.0);
  if (mask & (1u << 2)) l.max_tilt_rad = in.number(0.05, 1.5);
  if (mask & (1u << 3)) l.max_body_rate_radps = in.number(0.1, 10.0);
  if (mask & (1u << 4)) l.max_roll_accel_radps2 = in.number(0.1, 30.0);
  if (mask & (1u << 5)) l.max_yaw_rate_radps = in.number(0.05, 5.0);
  if (mask & (1u << 6)) l.max_yaw_accel_radps2 = in.number(0.05, 10.0);
  if (mask & (1u << 7)) l.max_speed_mps = in.number(0.1, 40.0);
  if (mask & (1u << 8)) l.max_accel_mps2 = in.number(0.1, 20.0);
  if (mask & (1u << 9)) l.max_jerk_mps3 = in.number(0.1, 100.0);
  return l;
}

PlannerOptions decode_options(fuzz::Input& in) {
  PlannerOptions o;
  const std::uint8_t mask = in.byte();
  if (mask & (1u << 0)) o.limit_margin = in.number(0.0, 0.4);
  if (mask & (1u << 1)) o.time_tolerance = in.number(1e-6, 0.05);
  if (mask & (1u << 2)) o.max_turn_angle_rad = in.number(0.1, 3.1);
  if (mask & (1u << 3)) o.vertical_cone_rad = in.number(0.0, 1.5);
  if (mask & (1u << 4)) o.corner_fraction = in.number(0.01, 0.5);
  if (mask & (1u << 5)) o.use_scurve = in.flag();
  return o;
}

DisturbanceEstimate decode_disturbance(fuzz::Input& in) {
  DisturbanceEstimate d;
  const std::uint8_t mask = in.byte();
  if (mask & (1u << 0)) d.time_s = in.number(0.0, 1000.0);
  if (mask & (1u << 1)) d.wind_mps = in.vec(-8.0, 8.0);
  if (mask & (1u << 2)) d.drag_accel_mps2 = in.vec(-3.0, 3.0);
  if (mask & (1u << 3)) d.drag_accel_rate_mps3 = in.vec(-0.05, 0.05);
  if (mask & (1u << 4)) d.wind_rate_mps2 = in.vec(-0.1, 0.1);
  if (mask & (1u << 5)) d.air_angular_velocity_radps = in.vec(-1.5, 1.5);
  if (mask & (1u << 6)) d.air_angular_velocity_rate_radps2 = in.vec(-0.01, 0.01);
  return d;
}

bool finite_sample(const TrajectorySample& q) {
  return q.position_m.allFinite() && q.velocity_mps.allFinite() && q.acceleration_mps2.allFinite() &&
         q.jerk_mps3.allFinite() && q.attitude.coeffs().allFinite() && q.euler_rad.allFinite() &&
         q.body_rate_radps.allFinite() && q.air_body_rate_radps.allFinite() && std::isfinite(q.thrust_mps2) &&
         std::isfinite(q.tilt_rad);
}

// The planner checks the limits at fixed sample points against limits shrunk by
// options.limit_margin, which is what covers the variation between the points
// (docs/planner.md). The limits are asserted when that margin is at least the default
// 0.02; a smaller margin (0 is valid) opts out of the between-sample guarantee
// (reproducer tests/fuzz/corpus/planner/seed-zero-margin-rate: 0 margin, body rate
// above the limit between two check points).
void check_plan(const Vec3* w, int n, const StartState& start, const PlannerLimits& l, bool check_limits,
                const Trajectory& tr) {
  char msg[160];
  check(std::isfinite(tr.duration()) && tr.duration() >= 0.0, "duration not finite and >= 0");
  check(tr.segment_count() > 0, "ok plan without segments");
  // Length scale of the route for the position tolerances.
  double scale = 1.0 + start.position_m.cwiseAbs().maxCoeff();
  for (int i = 0; i < n; ++i) scale = std::max(scale, 1.0 + w[i].cwiseAbs().maxCoeff());
  const double tol = 1e-6 * scale;

  TrajectorySample q;
  tr.sample(0.0, &q);
  check(finite_sample(q), "sample(0) not finite");
  std::snprintf(msg, sizeof msg, "%.3g m", (q.position_m - start.position_m).norm());
  check((q.position_m - start.position_m).norm() <= tol, "trajectory does not start at the start", msg);

  auto sample_checked = [&](double t) {
    tr.sample(t, &q);
    std::snprintf(msg, sizeof msg, "t = %.9g of %.9g", t, tr.duration());
    check(finite_sample(q), "sample not finite", msg);
    if (!check_limits) return;
    // Limits with a small relative slack (the planner checks them at sample points).
    check(q.thrust_mps2 <= l.max_thrust_mps2 * (1.0 + 1e-6) + 1e-9, "thrust above max", msg);
    check(q.thrust_mps2 >= l.min_thrust_mps2 * (1.0 - 1e-6) - 1e-9, "thrust below min", msg);
    check(q.tilt_rad <= l.max_tilt_rad * (1.0 + 1e-6) + 1e-9, "tilt above max", msg);
    check(q.body_rate_radps.norm() <= l.max_body_rate_radps * (1.0 + 1e-6) + 1e-9, "body rate above max",
          msg);
  };
  constexpr int kUniform = 64;
  for (int i = 0; i <= kUniform; ++i) sample_checked(tr.duration() * i / kUniform);
  for (int i = 0; i < tr.segment_count(); ++i) {
    const Segment& g = tr.segment(i);
    check(std::isfinite(g.t0_s) && std::isfinite(g.t1_s) && g.t1_s >= g.t0_s, "segment times");
    sample_checked(g.t0_s);
    sample_checked(0.5 * (g.t0_s + g.t1_s));
    sample_checked(g.t1_s);
  }
  if (check_limits) {
    // Every PlannerLimits field, from numerical derivatives of the sampled position and
    // attitude (tests/cpp/planning_oracle.hpp), at the uniform times and both ends and the
    // middle of every segment. A given start may exceed the speed and acceleration caps.
    namespace orc = urbanflight::oracle;
    orc::OracleOptions o;
    o.speed_limit_mps = std::max(l.max_speed_mps, start.velocity_mps.norm());
    o.accel_limit_mps2 = std::max(l.max_accel_mps2, start.acceleration_mps2.norm());
    std::vector<double> ts;
    for (int i = 0; i <= kUniform; ++i) ts.push_back(tr.duration() * i / kUniform);
    for (int i = 0; i < tr.segment_count(); ++i) {
      const Segment& g = tr.segment(i);
      ts.push_back(g.t0_s + 2.5 * o.h_s);
      ts.push_back(0.5 * (g.t0_s + g.t1_s));
      ts.push_back(g.t1_s - 2.5 * o.h_s);
    }
    orc::Oracle oracle(tr, l, o);
    oracle.check_times(ts);
    check(oracle.report().violations == 0, "limit violated (independent oracle)",
          oracle.report().first_violation.c_str());
  }
  for (int i = 0; i < tr.passed_count(); ++i) {
    const PassedWaypoint& p = tr.passed(i);
    tr.sample(p.time_s, &q);
    std::snprintf(msg, sizeof msg, "passed[%d] (source %d, kind %d) missed by %.3g m", i, p.source_index,
                  static_cast<int>(p.kind), (q.position_m - p.position_m).norm());
    check((q.position_m - p.position_m).norm() <= tol, "passed point not passed", msg);
  }
  for (int i = 0; i < n; ++i) {
    bool found = false;
    for (int k = 0; k < tr.passed_count() && !found; ++k) found = tr.passed(k).source_index == i;
    for (int k = 0; k < tr.skipped_count() && !found; ++k) found = tr.skipped(k).source_index == i;
    std::snprintf(msg, sizeof msg, "waypoint %d of %d", i, n);
    check(found, "input waypoint neither passed nor skipped", msg);
  }
  tr.sample(tr.duration(), &q);
  std::snprintf(msg, sizeof msg, "end %.3g m from the last waypoint, speed %.3g m/s",
                (q.position_m - w[n - 1]).norm(), q.velocity_mps.norm());
  check((q.position_m - w[n - 1]).norm() <= tol && q.velocity_mps.norm() <= 1e-6,
        "trajectory does not end at rest at the last waypoint", msg);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto planner = std::make_unique<Planner>();
  static auto traj = std::make_unique<Trajectory>();
  static Vec3 w[Planner::kDefaultMaxWaypoints + 2];
  fuzz::Input in(data, size);

  const PlannerLimits limits = decode_limits(in);
  const PlannerOptions options = decode_options(in);
  const DisturbanceEstimate dist = decode_disturbance(in);
  // Waypoint count: usually 2..12; sometimes 0, 1 or up to one past the maximum.
  int n = in.int_in(0, 15);
  if (n > 12) n = n == 13 ? in.int_in(0, 1) : in.int_in(13, Planner::kDefaultMaxWaypoints + 1);
  Vec3 p = in.vec(-200.0, 200.0);
  for (int i = 0; i < n; ++i) {
    w[i] = p;
    const std::uint8_t kind = in.byte();
    if (kind < 16) {
      p = p + in.number(-1e-3, 1e-3) * Vec3::UnitZ();  // tiny / repeated / vertical step
    } else if (kind < 40) {
      p = p + Vec3(0.0, 0.0, in.number(-40.0, 40.0));  // vertical leg
    } else {
      p = p + in.vec(-60.0, 60.0);
    }
  }
  StartState start = StartState::at_rest(n > 0 ? w[0] : p, in.number(-4.0, 4.0));
  if (in.flag()) {
    start.position_m += in.vec(-3.0, 3.0);
    start.velocity_mps = in.vec(-8.0, 8.0);
    start.acceleration_mps2 = in.vec(-3.0, 3.0);
  }

  if (std::getenv("UF_FUZZ_VERBOSE")) {  // the decoded input, for reading a reproducer
    std::fprintf(stderr,
                 "limits: thrust [%.17g, %.17g] tilt %.17g rate %.17g roll_acc %.17g yaw %.17g/%.17g speed "
                 "%.17g acc %.17g jerk %.17g\n",
                 limits.min_thrust_mps2, limits.max_thrust_mps2, limits.max_tilt_rad,
                 limits.max_body_rate_radps, limits.max_roll_accel_radps2, limits.max_yaw_rate_radps,
                 limits.max_yaw_accel_radps2, limits.max_speed_mps, limits.max_accel_mps2,
                 limits.max_jerk_mps3);
    std::fprintf(stderr, "options: margin %.17g tol %.17g turn %.17g cone %.17g corner %.17g scurve %d\n",
                 options.limit_margin, options.time_tolerance, options.max_turn_angle_rad,
                 options.vertical_cone_rad, options.corner_fraction, options.use_scurve ? 1 : 0);
    std::fprintf(
        stderr, "disturbance: t %.17g wind %.17g %.17g %.17g drag %.17g %.17g %.17g vort %.17g %.17g %.17g\n",
        dist.time_s, dist.wind_mps.x(), dist.wind_mps.y(), dist.wind_mps.z(), dist.drag_accel_mps2.x(),
        dist.drag_accel_mps2.y(), dist.drag_accel_mps2.z(), dist.air_angular_velocity_radps.x(),
        dist.air_angular_velocity_radps.y(), dist.air_angular_velocity_radps.z());
    for (int i = 0; i < n; ++i)
      std::fprintf(stderr, "w[%d] = %.17g %.17g %.17g\n", i, w[i].x(), w[i].y(), w[i].z());
    std::fprintf(stderr, "start: p %.17g %.17g %.17g v %.17g %.17g %.17g a %.17g %.17g %.17g yaw %.17g\n",
                 start.position_m.x(), start.position_m.y(), start.position_m.z(), start.velocity_mps.x(),
                 start.velocity_mps.y(), start.velocity_mps.z(), start.acceleration_mps2.x(),
                 start.acceleration_mps2.y(), start.acceleration_mps2.z(), start.yaw_rad);
  }
  planner->configure(limits, options);
  const Status s = planner->plan(w, n, start, dist, nullptr, traj.get());
  if (!s.is_ok()) {
    fuzz::check_error_status(s);
    return 0;
  }
  check(limits.validate().is_ok() && options.validate().is_ok() && dist.validate().is_ok() &&
            start.validate().is_ok(),
        "plan() accepted inputs that fail validate()");
  check_plan(w, n, start, limits, options.limit_margin >= PlannerOptions{}.limit_margin, *traj);
  return 0;
}
