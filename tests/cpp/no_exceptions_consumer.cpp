// Built only with URBANFLIGHT_NO_EXCEPTIONS=ON, itself with -fno-exceptions -fno-rtti as an
// embedded flight stack compiles: every public header must compile that way, and the library
// (built the same way) must plan and simulate. Checks against closed forms, not stored output:
//  * at the exact hover thrust in still air the vehicle stays where it is (drift < 1e-9 m in 1 s);
//  * a planned trajectory starts at the start state and ends at rest on the last waypoint;
//  * bad input comes back as a Status naming the field, not as an exception.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "urbanflight/allocation/control_allocator.hpp"
#include "urbanflight/control/adaptive_augmentation.hpp"
#include "urbanflight/control/baseline_pid.hpp"
#include "urbanflight/control/reference.hpp"
#include "urbanflight/control/tracking_controller.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/random.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/environment/route_search.hpp"
#include "urbanflight/estimation/drag_estimator.hpp"
#include "urbanflight/planning/limits.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/planning/profiles.hpp"
#include "urbanflight/planning/trajectory.hpp"
#include "urbanflight/power/battery.hpp"
#include "urbanflight/power/induced_velocity.hpp"
#include "urbanflight/power/power_model.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/sim/occupancy_obstacles.hpp"
#include "urbanflight/sim/planned_reference.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"
#include "urbanflight/wind/dryden.hpp"
#include "urbanflight/wind/grid.hpp"
#include "urbanflight/wind/sum.hpp"
#include "urbanflight/wind/urban.hpp"
#include "urbanflight/wind/wind_field.hpp"

#if defined(__cpp_exceptions) || defined(__GXX_RTTI)
#error "this unit must be compiled with -fno-exceptions -fno-rtti"
#endif

namespace {
int failures = 0;
void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) ++failures;
}
urbanflight::Planner planner;  // static storage: the planner's scratch is large
urbanflight::Trajectory trajectory;
}  // namespace

int main() {
  using namespace urbanflight;
  const VehicleParams vehicle = s1000();

  Multirotor sim;
  check(static_cast<bool>(sim.configure(vehicle, 0.001)), "Multirotor::configure(S1000, 1 ms)");
  const RotorVector hover = sim.hover_thrust_n();
  bool stepped = true;
  for (int k = 0; k < 1000; ++k)
    stepped = stepped && static_cast<bool>(sim.step(hover.data(), vehicle.rotor_count));
  check(stepped && sim.state().position_m.norm() < 1e-9,
        "hover thrust in still air: drift < 1e-9 m after 1 s");

  const Status bad = sim.configure(vehicle, -1.0);
  check(!bad && std::strstr(bad.message(), "dt") != nullptr, "a negative time step is a Status naming dt");

  planner.configure(PlannerLimits::from_vehicle(vehicle), PlannerOptions{});
  const Vec3 wp[] = {Vec3(0, 0, 20), Vec3(60, 0, 20), Vec3(60, 50, 25), Vec3(0, 80, 30)};
  const Status planned =
      planner.plan(wp, 4, StartState::at_rest(wp[0], 0.0), DisturbanceEstimate{}, nullptr, &trajectory);
  check(static_cast<bool>(planned), "Planner::plan through 4 waypoints");
  if (planned) {
    TrajectorySample a, b;
    trajectory.sample(0.0, &a);
    trajectory.sample(trajectory.duration(), &b);
    check(std::isfinite(trajectory.duration()) && trajectory.duration() > 0.0, "finite positive duration");
    check((a.position_m - wp[0]).norm() < 1e-6 && a.velocity_mps.norm() < 1e-6,
          "starts at rest on waypoint 0");
    check((b.position_m - wp[3]).norm() < 1e-3 && b.velocity_mps.norm() < 1e-3, "ends at rest on waypoint 3");
  }
  std::printf("%s\n",
              failures == 0 ? "no-exceptions consumer: all checks passed" : "no-exceptions consumer: FAILED");
  return failures == 0 ? 0 : 1;
}
