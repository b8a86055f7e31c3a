#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "urbanflight C++ core (Eigen) exposed to Python";
  urbanflight::bindings::init_core(m);
  urbanflight::bindings::init_vehicle(m);
  // The environment before the wind: the urban wind field takes and returns a City.
  urbanflight::bindings::init_environment(m);
  urbanflight::bindings::init_wind(m);
  urbanflight::bindings::init_dynamics(m);
  urbanflight::bindings::init_allocation(m);
  urbanflight::bindings::init_planning(m);
  urbanflight::bindings::init_power(m);
  urbanflight::bindings::init_control(m);
  urbanflight::bindings::init_mission(m);
}
