// One RK4 step of the S1000 at 1 kHz (issue goal: median <= 1 us).
#include <vector>

#include "bench_common.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/wind/wind_field.hpp"

int main() {
  using namespace urbanflight;
  const VehicleParams p = presets::s1000();
  ConstantWind wind(Vec3(4.0, 1.0, 0.2), Vec3(0.1, 0.0, 0.5));
  Multirotor sim;
  if (!sim.configure(p, 0.001, &wind).is_ok()) return 1;
  std::vector<double> cmd(sim.hover_thrust_n().data(), sim.hover_thrust_n().data() + p.rotor_count);
  for (double& f : cmd) f *= 1.01;
  sim.reset(Vec3(0, 0, 30));
  const double ns = bench::median_ns([&] { sim.step(cmd.data(), p.rotor_count); }, 20000);
  bench::report("dynamics.rk4_step_s1000_constant_wind", ns, 1000.0, "RK4 step, S1000, constant wind");
  return 0;
}
