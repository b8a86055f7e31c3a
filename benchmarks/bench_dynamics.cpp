// One RK4 step of the S1000 at 1 kHz in the default urban wind plus Dryden
// gusts (issue goal: median <= 1 us, 1000x faster than real time).
#include <vector>

#include "bench_common.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/wind/dryden.hpp"
#include "urbanflight/wind/sum.hpp"
#include "urbanflight/wind/urban.hpp"

int main() {
  using namespace urbanflight;
  const VehicleParams p = s1000();
  UrbanWind urban;
  DrydenWind gusts;
  DrydenParams dp;
  dp.mean_wind_mps = Vec3(4.0, 1.5, 0.0);
  if (!gusts.configure(dp).is_ok()) return 1;
  SumWind wind;
  wind.add(&urban);
  wind.add(&gusts);
  Multirotor sim;
  if (!sim.configure(p, 0.001, &wind).is_ok()) return 1;
  std::vector<double> cmd(sim.hover_thrust_n().data(), sim.hover_thrust_n().data() + p.rotor_count);
  // Fly along a street at 10 m/s so the wind lookup moves through the city.
  const int batch = 20000;
  int k = 0;
  const bench::Stats ns = bench::sample_ns(
      [&] {
        if (k++ % batch == 0) sim.reset(Vec3(-150.0, -120.0, 25.0), Vec3(10.0, 0.0, 0.0));
        sim.step(cmd.data(), p.rotor_count);
      },
      batch);
  bench::report_row(
      "dynamics.rk4_step_s1000_urban_dryden", ns, 1000.0,
      "RK4 step at 1 kHz, S1000, default urban field + Dryden gusts (one wind sample per step)");

  ConstantWind still;
  sim.set_wind(&still);
  sim.reset(Vec3(0, 0, 30));
  const bench::Stats ns_const = bench::sample_ns([&] { sim.step(cmd.data(), p.rotor_count); }, batch);
  bench::report_row("dynamics.rk4_step_s1000_constant_wind", ns_const, 1000.0, "RK4 step, constant wind");
  return 0;
}
