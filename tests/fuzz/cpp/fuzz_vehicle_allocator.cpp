// libFuzzer harness: VehicleParams::validate, the allocation matrix, hover
// thrust, PlannerLimits::from_vehicle + validate and the ControlAllocator with
// random wrench commands and failed rotors.
// Checks: no crash / sanitizer report; errors carry a known code and message;
// for a valid vehicle the allocation matrix and hover thrusts are finite (hover
// within the rotor range), and every allocation returns finite rotor thrusts in
// [min, max] (0 for failed rotors), scales in [0, 1] and allocated + unallocated
// equal to the command.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "fuzz_input.hpp"
#include "fuzz_vehicle.hpp"
#include "urbanflight/allocation/control_allocator.hpp"
#include "urbanflight/planning/limits.hpp"

using namespace urbanflight;
using urbanflight::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const VehicleParams v = fuzz::decode_vehicle(in);
  const Status vs = v.validate();
  ControlAllocator alloc;
  const Status cs = alloc.configure(v);
  check(vs.is_ok() == cs.is_ok(), "configure() and validate() disagree");
  if (!vs.is_ok()) {
    fuzz::check_error_status(vs);
    check(vs.code() == StatusCode::kInvalidInput, "validate() error is not kInvalidInput", vs.message());
    // The allocator refuses to work unconfigured.
    AllocationResult r;
    check(!alloc.allocate(1.0, Vec3::Zero(), &r).is_ok(), "unconfigured allocator allocated");
    return 0;
  }
  char msg[320];
  const AllocationMatrix b = allocation_matrix(v);
  check(b.allFinite() && b.cols() == v.rotor_count, "allocation matrix not finite");
  RotorVector hover;
  const Status hs = hover_rotor_thrust(v, &hover);
  if (hs.is_ok()) {
    check(hover.size() == v.rotor_count && hover.allFinite(), "hover thrust not finite");
    for (int i = 0; i < v.rotor_count; ++i)
      check(hover(i) >= v.rotor_thrust_min_n - 1e-9 && hover(i) <= v.rotor_thrust_max_n + 1e-9,
            "hover thrust outside the rotor range");
  } else {
    fuzz::check_error_status(hs);
  }
  const PlannerLimits l = PlannerLimits::from_vehicle(v);
  const Status ls = l.validate();
  if (!ls.is_ok()) fuzz::check_error_status(ls);

  // Failed rotors (indices may be out of range: must be rejected).
  const int failures = in.int_in(0, 4);
  for (int k = 0; k < failures; ++k) {
    const int rotor = in.int_in(-1, v.rotor_count);
    const Status fs = alloc.set_rotor_failed(rotor, in.byte() < 230);
    if (rotor < 0 || rotor >= v.rotor_count)
      check(fs.code() == StatusCode::kInvalidInput, "out-of-range rotor index accepted");
    else if (!fs.is_ok())
      fuzz::check_error_status(fs);
  }
  const double lo = v.rotor_thrust_min_n, hi = v.rotor_thrust_max_n;
  const double tmax = v.total_thrust_max_n();
  const int commands = in.int_in(1, 6);
  for (int k = 0; k < commands; ++k) {
    const double thrust = in.number(-0.2 * tmax, 1.5 * tmax);
    const Vec3 torque = in.vec(-0.5 * tmax, 0.5 * tmax);
    AllocationResult r;
    const Status as = alloc.allocate(thrust, torque, &r);
    if (!std::isfinite(thrust) || !torque.allFinite()) {
      check(as.code() == StatusCode::kInvalidInput, "non-finite command accepted");
      continue;
    }
    if (!as.is_ok()) {
      fuzz::check_error_status(as);
      continue;
    }
    check(r.rotor_thrust_n.size() == v.rotor_count, "rotor thrust size");
    for (int i = 0; i < v.rotor_count; ++i) {
      const double f = r.rotor_thrust_n(i);
      std::snprintf(msg, sizeof msg,
                    "rotor %d of %d: %.9g N (range [%g, %g], failed %d, active %d), command %g N, "
                    "[%g %g %g] N m",
                    i, v.rotor_count, f, lo, hi, alloc.rotor_failed(i) ? 1 : 0, alloc.active_rotor_count(),
                    thrust, torque.x(), torque.y(), torque.z());
      check(std::isfinite(f), "rotor thrust not finite", msg);
      if (alloc.rotor_failed(i))
        check(f == 0.0, "failed rotor has thrust", msg);
      else
        check(f >= lo && f <= hi, "rotor thrust outside its range", msg);
    }
    check(r.allocated.allFinite() && r.unallocated.allFinite(), "allocated wrench not finite");
    const Vec4 w(thrust, torque.x(), torque.y(), torque.z());
    const double scale = 1.0 + w.cwiseAbs().maxCoeff() + tmax;
    check((r.allocated + r.unallocated - w).cwiseAbs().maxCoeff() <= 1e-9 * scale,
          "allocated + unallocated != command");
    check(r.roll_pitch_scale >= 0.0 && r.roll_pitch_scale <= 1.0 && r.yaw_scale >= 0.0 && r.yaw_scale <= 1.0,
          "scale outside [0, 1]");
  }
  return 0;
}
