// Shared helpers of the binding layer: Status -> Python exception, numpy <-> Eigen.
// No algorithm lives in bindings/.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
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
// InvalidInputError(message) with `cause` (an exception instance) as its __cause__.
[[noreturn]] void raise_invalid_from(const std::string& message, const py::handle& cause);

// A (3,) array-like as Vec3; raises InvalidInputError naming `field` otherwise.
Vec3 to_vec3(const py::handle& obj, const char* field, bool require_finite = true);

// Scalars from Python objects; each raises InvalidInputError naming `field` and the value
// instead of pybind11's TypeError (a str, None, an int beyond double range, a bool where a
// number is wanted, an out-of-range integer).
double to_double(const py::handle& obj, const char* field);
long long to_int(const py::handle& obj, const char* field, long long lo, long long hi);
bool to_bool(const py::handle& obj, const char* field);
std::uint64_t to_seed(const py::handle& obj, const char* field);
// A str, or InvalidInputError "<field> = <repr>: must be <expected>" (the same message C++
// gives for a str it does not accept, e.g. parse_control_mode).
std::string to_str(const py::handle& obj, const char* field, const char* expected);
// A short repr of obj for messages (at most ~60 characters).
std::string short_repr(const py::handle& obj);
// The C++ object behind a bound class, or InvalidInputError "<field>: must be <what>".
template <class T>
T& to_ref(const py::handle& obj, const char* field, const char* what) {
  if (!obj.is_none()) {
    try {
      return obj.cast<T&>();
    } catch (const py::cast_error&) {
    }
  }
  raise_invalid(std::string(field) + ": must be " + what + ", got " + short_repr(obj));
}

// A double / bool / Vec3 field whose setter names the field in InvalidInputError (a str,
// None or 10**400 would otherwise raise pybind11's TypeError).
template <class C>
void def_double(py::class_<C>& c, const char* name, double C::*m, const char* qualified) {
  c.def_property(
      name, [m](const C& o) { return o.*m; },
      [m, qualified](C& o, py::handle v) { o.*m = to_double(v, qualified); });
}
template <class C>
void def_vec3(py::class_<C>& c, const char* name, Vec3 C::*m, const char* qualified) {
  c.def_property(
      name, [m](const C& o) { return Vec3(o.*m); },
      [m, qualified](C& o, py::handle v) { o.*m = to_vec3(v, qualified, false); });
}

// A C-contiguous float64 array of any shape, or InvalidInputError "<field>: must be a numeric array".
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
DoubleArray to_array(const py::handle& obj, const char* field);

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
