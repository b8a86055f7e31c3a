// Shared helpers of the binding layer: Status -> Python exception, numpy <-> Eigen.
// No algorithm lives in bindings/.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight::bindings {

namespace py = pybind11;

// Raises the Python exception class of s.code() (urbanflight.InvalidInputError, ...).
[[noreturn]] void raise_status(const Status& s);
inline void check(const Status& s) {
  if (!s.is_ok()) raise_status(s);
}
[[noreturn]] void raise_invalid(const std::string& message);

// A (3,) array-like as Vec3; raises InvalidInputError naming `field` otherwise.
Vec3 to_vec3(const py::handle& obj, const char* field, bool require_finite = true);

// Points as an (N, 3) float64 array; `was_single` tells whether the input was (3,).
py::array_t<double> to_points(const py::handle& obj, const char* field, bool* was_single);

// (N, 3) C-contiguous float64 output array.
py::array_t<double> new_points(py::ssize_t n);

void init_core(py::module_& m);
void init_vehicle(py::module_& m);
void init_wind(py::module_& m);
void init_dynamics(py::module_& m);
void init_allocation(py::module_& m);
void init_environment(py::module_& m);
void init_power(py::module_& m);
void init_control(py::module_& m);
void init_planning(py::module_& m);
void init_mission(py::module_& m);

}  // namespace urbanflight::bindings
