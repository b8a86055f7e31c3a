// Hover the S1000 for one second in still air and report the drift.
#include <cstdio>

#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/vehicle/presets.hpp"

int main() {
  using namespace urbanflight;
  const VehicleParams vehicle = s1000();
  Multirotor sim;
  if (Status s = sim.configure(vehicle, 0.001); !s) {
    std::fprintf(stderr, "configure: %s\n", s.message());
    return 1;
  }
  const RotorVector hover = sim.hover_thrust_n();
  for (int k = 0; k < 1000; ++k) {
    if (Status s = sim.step(hover.data(), vehicle.rotor_count); !s) {
      std::fprintf(stderr, "step: %s\n", s.message());
      return 1;
    }
  }
  const double drift = sim.state().position_m.norm();
  std::printf("hover drift after %.3f s: %.3e m\n", sim.state().time_s, drift);
  return drift < 1e-9 ? 0 : 2;
}
