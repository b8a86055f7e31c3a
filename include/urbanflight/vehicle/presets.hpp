// Vehicle presets as documented data (docs/vehicles.md gives every source).
#pragma once

#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

// DJI S1000 octocopter, X layout, alternating spin: the paper's vehicle.
// Geometry, thrust coefficient and masses from DJI / NASA prog_models; inertia,
// drag, torque coefficient and motor lag are documented estimates.
VehicleParams s1000(double takeoff_mass_kg = 9.5) noexcept;

// A generic 550-class hexacopter (X layout): an illustrative mid-size vehicle.
VehicleParams hexacopter() noexcept;

// Crazyflie 2.0 with RotorPy 3.0's parameters (vehicles/crazyflie_params.py),
// for cross-checks against RotorPy.
VehicleParams quadrotor() noexcept;

// n rotors evenly spaced on a circle of radius arm_m, the first at angle
// first_angle_rad from body x, spins alternating starting with first_spin.
void set_circular_layout(VehicleParams* p, int n, double arm_m, double first_angle_rad, int first_spin,
                         double radius_m) noexcept;

}  // namespace urbanflight
