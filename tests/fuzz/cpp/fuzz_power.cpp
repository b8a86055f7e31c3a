// libFuzzer harness: the power model (power_profile, required_power_at,
// s1000_power_model) on a fuzzed vehicle, model, disturbance and samples.
// Checks: no crash / sanitizer report; errors carry a known code and message;
// an ok profile is finite in every output (power, thrust, induced velocity,
// airspeed, sin alpha in [-1, 1], a known regime) with a finite summary whose
// peak is the maximum sample and whose duration matches the times.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "fuzz_input.hpp"
#include "fuzz_vehicle.hpp"
#include "urbanflight/power/power_model.hpp"

using namespace urbanflight;
using urbanflight::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr int kMax = 64;
  fuzz::Input in(data, size);
  const VehicleParams v = in.flag() ? s1000(4.0 + 7.0 * in.unit()) : fuzz::decode_vehicle(in);
  PowerModel m;
  if (in.flag()) {
    const double target = in.number(200.0, 3000.0), mass = in.number(4.0, 11.0), fm = in.number(0.3, 1.0);
    m = s1000_power_model(target, mass, fm);  // may be invalid (e.g. eta > 1): power_profile says so
  }
  const std::uint8_t mask = in.byte();
  if (mask & 1) m.air_density_kgm3 = in.number(0.5, 1.5);
  if (mask & 2) m.figure_of_merit = in.number(0.1, 1.0);
  if (mask & 4) m.motor_efficiency = in.number(0.1, 1.0);
  if (mask & 8) m.profile_power_w = in.number(0.0, 500.0);
  if (mask & 16) m.avionics_power_w = in.number(0.0, 100.0);
  DisturbanceEstimate d;
  const std::uint8_t dmask = in.byte();
  if (dmask & 1) d.time_s = in.number(0.0, 1000.0);
  if (dmask & 2) d.wind_mps = in.vec(-15.0, 15.0);
  if (dmask & 4) d.drag_accel_mps2 = in.vec(-5.0, 5.0);
  if (dmask & 8) d.drag_accel_rate_mps3 = in.vec(-0.5, 0.5);
  if (dmask & 16) d.wind_rate_mps2 = in.vec(-0.5, 0.5);

  static double tau[kMax];
  static Vec3 vel[kMax], acc[kMax];
  const int n = in.int_in(0, kMax);
  double t = d.time_s + in.number(0.0, 10.0);
  for (int k = 0; k < n; ++k) {
    tau[k] = t;
    vel[k] = in.vec(-25.0, 25.0);
    acc[k] = in.vec(-15.0, 15.0);
    t += in.byte() < 8 ? -in.unit() : in.number(0.0, 2.0);  // occasionally backwards
  }
  static double pe[kMax], pi[kMax], pp[kMax], th[kMax], vi[kMax], va[kMax], sa[kMax];
  static std::int8_t regime[kMax];
  PowerProfileView out;
  out.electrical_power_w = pe;
  out.ideal_power_w = pi;
  out.profile_power_w = pp;
  out.thrust_n = th;
  out.induced_velocity_mps = vi;
  out.airspeed_mps = va;
  out.sin_alpha = sa;
  out.regime = regime;
  PowerSummary sum;
  const Status s = power_profile(v, m, d, tau, vel, acc, n, out, &sum);
  if (!s.is_ok()) {
    fuzz::check_error_status(s);
    return 0;
  }
  check(v.validate().is_ok() && m.validate().is_ok() && d.validate().is_ok(),
        "power_profile accepted inputs that fail validate()");
  char msg[160];
  double peak = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    std::snprintf(msg, sizeof msg, "sample %d: P %g ideal %g T %g vi %g va %g sin %g", k, pe[k], pi[k], th[k],
                  vi[k], va[k], sa[k]);
    check(std::isfinite(pe[k]) && std::isfinite(pi[k]) && std::isfinite(pp[k]) && std::isfinite(th[k]) &&
              std::isfinite(vi[k]) && std::isfinite(va[k]) && std::isfinite(sa[k]),
          "power sample not finite", msg);
    check(th[k] >= 0.0 && vi[k] >= 0.0 && va[k] >= 0.0, "negative magnitude", msg);
    check(sa[k] >= -1.0 - 1e-12 && sa[k] <= 1.0 + 1e-12, "sin alpha outside [-1, 1]", msg);
    check(regime[k] >= 0 && regime[k] <= 2, "unknown regime", msg);
    check(pe[k] >= m.avionics_power_w - 1e-9, "electrical power below the avionics draw", msg);
    check(pp[k] >= 0.0, "negative profile power", msg);
    const PowerSample one = required_power_at(v, m, d, tau[k], vel[k], acc[k]);
    // power_profile warm-starts the momentum root from the previous sample, so with the
    // estimated drag it agrees with the one-sample path to rounding: 1e-9 relative. With the
    // airframe's drag both stop the disc-normal fixed point at its tolerance from different
    // starts (the profile from the previous blocks' drag, src/power/power_model.cpp), so they
    // agree to that tolerance: the direction within 4e-5 rad, the power within the thrust times
    // the air speed times that angle plus the thrust's share, over the motor efficiency (the
    // bound of tests/cpp/test_power_model.cpp expect_profile_matches_samples; docs/fuzzing.md).
    const double angle = m.drag_source == DragSource::kEstimate ? 0.0 : 4e-5;
    const double c_max = v.drag_coeff_n_per_mps2.maxCoeff();
    const double tol_th = angle * (one.thrust_n + c_max * one.airspeed_mps * one.airspeed_mps);
    const double tol_p =
        1e-9 * std::max(1.0, std::abs(pe[k])) +
        (angle * one.thrust_n * (one.airspeed_mps + 1.0) + tol_th * (one.airspeed_mps + 10.0)) /
            m.motor_efficiency;
    std::snprintf(msg, sizeof msg, "sample %d: profile P %.17g, required_power_at P %.17g (T %g va %g)", k,
                  pe[k], one.electrical_power_w, th[k], va[k]);
    check(std::abs(one.electrical_power_w - pe[k]) <= tol_p, "required_power_at differs from power_profile",
          msg);
    peak = std::max(peak, pe[k]);
  }
  check(std::isfinite(sum.energy_wh) && std::isfinite(sum.peak_power_w) &&
            std::isfinite(sum.initial_power_w) && std::isfinite(sum.duration_s),
        "summary not finite");
  check(sum.peak_power_w == peak && sum.initial_power_w == pe[0], "summary peak / initial");
  check(sum.duration_s == tau[n - 1] - tau[0], "summary duration");
  return 0;
}
