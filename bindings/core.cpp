#include <cmath>

#include <pybind11/eval.h>

#include "common.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/drag.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight::bindings {
namespace {

PyObject* g_error = nullptr;
PyObject* g_invalid = nullptr;
PyObject* g_infeasible = nullptr;
PyObject* g_not_converged = nullptr;
PyObject* g_numerical = nullptr;

PyObject* class_of(StatusCode code) {
  switch (code) {
    case StatusCode::kInvalidInput:
      return g_invalid;
    case StatusCode::kInfeasible:
      return g_infeasible;
    case StatusCode::kNotConverged:
      return g_not_converged;
    case StatusCode::kNumerical:
      return g_numerical;
    case StatusCode::kOk:
      break;
  }
  return g_error;
}

}  // namespace

void raise_status(const Status& s) {
  PyErr_SetString(class_of(s.code()), s.message());
  throw py::error_already_set();
}

void raise_invalid(const std::string& message) {
  PyErr_SetString(g_invalid, message.c_str());
  throw py::error_already_set();
}

void raise_invalid_from(const std::string& message, const py::handle& cause) {
  py::object err = py::reinterpret_borrow<py::object>(g_invalid)(message);
  if (cause) PyException_SetCause(err.ptr(), cause.inc_ref().ptr());  // steals the reference
  PyErr_SetObject(g_invalid, err.ptr());
  throw py::error_already_set();
}

std::string short_repr(const py::handle& obj) {
  std::string r;
  try {
    r = py::repr(obj).cast<std::string>();
  } catch (const py::error_already_set&) {
    r = "<unprintable " + std::string(Py_TYPE(obj.ptr())->tp_name) + ">";
  }
  if (r.size() > 60) r = r.substr(0, 57) + "...";
  return r;
}

namespace {
// Euler triples (3,) or (N, 3), finite; `single` tells (3,). A bad (3,) gives the message
// to_vec3 gives, a bad row of (N, 3) names its index.
py::array_t<double> euler_rows(const py::handle& obj, const char* field, bool* single) {
  py::array_t<double> a = to_points(obj, field, single);
  const double* d = a.data();
  if (*single) {
    to_vec3(obj, field);
    return a;
  }
  for (py::ssize_t i = 0; i < 3 * a.shape(0); ++i)
    if (!std::isfinite(d[i]))
      raise_invalid(std::string(field) + "[" + std::to_string(i / 3) + "]: must be finite");
  return a;
}

Vec3 euler_row(const py::array_t<double>& a, py::ssize_t i) {
  const double* d = a.data() + 3 * i;
  return Vec3(d[0], d[1], d[2]);
}

bool is_text(const py::handle& obj) {
  return PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()) || PyByteArray_Check(obj.ptr());
}
}  // namespace

double to_double(const py::handle& obj, const char* field) {
  if (obj.is_none() || is_text(obj) || PyBool_Check(obj.ptr()) || !PyNumber_Check(obj.ptr()))
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be a number");
  const double v = PyFloat_AsDouble(obj.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    raise_invalid(std::string(field) + " = " + short_repr(obj) +
                  ": must be a number within the range of a double");
  }
  return v;
}

long long to_int(const py::handle& obj, const char* field, long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (obj.is_none() || PyBool_Check(obj.ptr()) || !PyIndex_Check(obj.ptr()))
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be an integer in " + range);
  int overflow = 0;
  py::object idx = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
  if (!idx) {
    PyErr_Clear();
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be an integer in " + range);
  }
  const long long v = PyLong_AsLongLongAndOverflow(idx.ptr(), &overflow);
  if (overflow != 0 || (v == -1 && PyErr_Occurred()) || v < lo || v > hi) {
    PyErr_Clear();
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be an integer in " + range);
  }
  return v;
}

bool to_bool(const py::handle& obj, const char* field) {
  if (PyBool_Check(obj.ptr())) return obj.ptr() == Py_True;
  // numpy.bool_
  const std::string tname = Py_TYPE(obj.ptr())->tp_name;
  if (tname == "numpy.bool_" || tname == "numpy.bool") return PyObject_IsTrue(obj.ptr()) == 1;
  raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be True or False");
}

std::uint64_t to_seed(const py::handle& obj, const char* field) {
  const std::string range = "[0, 2**64 - 1]";
  if (obj.is_none() || PyBool_Check(obj.ptr()) || !PyIndex_Check(obj.ptr()))
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be an integer in " + range);
  py::object idx = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
  if (!idx) {
    PyErr_Clear();
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be an integer in " + range);
  }
  const unsigned long long v = PyLong_AsUnsignedLongLong(idx.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be an integer in " + range);
  }
  return static_cast<std::uint64_t>(v);
}

std::string to_str(const py::handle& obj, const char* field, const char* expected) {
  if (!PyUnicode_Check(obj.ptr()))
    raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be " + expected);
  return obj.cast<std::string>();
}

Vec3 to_vec3(const py::handle& obj, const char* field, bool require_finite) {
  if (obj.is_none()) raise_invalid(std::string(field) + ": must be a 3-vector, got None");
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a || a.size() != 3 || (a.ndim() != 1 && !(a.ndim() == 2 && a.shape(0) == 1)))
    raise_invalid(std::string(field) + ": must be a 3-vector");
  const double* d = a.data();
  Vec3 v(d[0], d[1], d[2]);
  if (require_finite && !all_finite(v))
    raise_invalid(std::string(field) + ": must be finite, got [" + std::to_string(v.x()) + ", " +
                  std::to_string(v.y()) + ", " + std::to_string(v.z()) + "]");
  return v;
}

DoubleArray to_array(const py::handle& obj, const char* field) {
  DoubleArray a;
  try {
    a = DoubleArray::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) raise_invalid(std::string(field) + ": must be a numeric array");
  return a;
}

py::array_t<double> to_points(const py::handle& obj, const char* field, bool* was_single) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) raise_invalid(std::string(field) + ": must be an array of shape (3,) or (N, 3)");
  if (a.ndim() == 1 && a.shape(0) == 3) {
    *was_single = true;
    return a.reshape({py::ssize_t(1), py::ssize_t(3)});
  }
  if (a.ndim() == 2 && a.shape(1) == 3) {
    *was_single = false;
    return a;
  }
  raise_invalid(std::string(field) + ": must be an array of shape (3,) or (N, 3)");
}

py::array_t<double> new_points(py::ssize_t n) { return py::array_t<double>({n, py::ssize_t(3)}); }

void init_core(py::module_& m) {
  // Created with type() so that InvalidInputError can derive from both Error and ValueError.
  py::object type = py::module_::import("builtins").attr("type");
  // .code (the C++ StatusCode name) and .field (the argument named at the start of the
  // message, "<field> = <value>: ..." or "<field>: ...", or "" when none is named; a field
  // may be a path such as "trajectory.sample(t).velocity" or "waypoints[2]").
  py::dict helpers;
  py::exec(R"py(
import re as _re
_FIELD = _re.compile(r"^([A-Za-z_][A-Za-z0-9_.\[\]'()]*)(?: = |: |:$)")
def _field(self):
    f = self.__dict__.get("_field")
    if f is not None:
        return f
    m = _FIELD.match(str(self.args[0])) if self.args else None
    return m.group(1) if m else ""
field = property(_field, doc="The argument or field the error names ('' if none).")
)py",
           helpers);
  auto make_with_code = [&](const char* name, py::tuple bases, const char* doc, const char* code) {
    py::dict ns;
    ns["__module__"] = "urbanflight";
    ns["__doc__"] = doc;
    ns["code"] = code;
    ns["field"] = helpers["field"];
    return type(name, bases, ns).release().ptr();
  };
  g_error = make_with_code("Error", py::make_tuple(py::handle(PyExc_Exception)),
                           "Base class of every urbanflight error.", "error");
  g_invalid =
      make_with_code("InvalidInputError", py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)),
                     "An input is outside its domain; the message names the field and the value.",
                     to_string(StatusCode::kInvalidInput));
  g_infeasible =
      make_with_code("InfeasibleError", py::make_tuple(py::handle(g_error)),
                     "The request cannot be met within the limits.", to_string(StatusCode::kInfeasible));
  g_not_converged = make_with_code("NotConvergedError", py::make_tuple(py::handle(g_error)),
                                   "An iteration hit its bound.", to_string(StatusCode::kNotConverged));
  g_numerical = make_with_code("NumericalError", py::make_tuple(py::handle(g_error)),
                               "A numerical failure inside urbanflight.", to_string(StatusCode::kNumerical));
  m.attr("Error") = py::handle(g_error);
  m.attr("InvalidInputError") = py::handle(g_invalid);
  m.attr("InfeasibleError") = py::handle(g_infeasible);
  m.attr("NotConvergedError") = py::handle(g_not_converged);
  m.attr("NumericalError") = py::handle(g_numerical);

  // The scalar converters of the binding layer, for the Python modules that need a number
  // before any C++ call (the same messages: "<field> = <value>: must be a number").
  m.def(
      "_to_double", [](py::handle obj, const std::string& field) { return to_double(obj, field.c_str()); },
      py::arg("value"), py::arg("field"));
  m.def(
      "_to_int",
      [](py::handle obj, const std::string& field, long long lo, long long hi) {
        return to_int(obj, field.c_str(), lo, hi);
      },
      py::arg("value"), py::arg("field"), py::arg("lo"), py::arg("hi"));

  m.attr("GRAVITY") = kGravity;
  m.attr("MAX_ROTORS") = kMaxRotors;

  m.def(
      "body_drag_accel",
      [](py::handle coeff, py::handle wind, py::handle velocity, py::handle quaternion) -> py::object {
        const Vec3 c = to_vec3(coeff, "coeff_over_mass_per_m");
        if ((c.array() < 0.0).any()) raise_invalid("coeff_over_mass_per_m: must be >= 0 on every axis");
        const Vec3 w = to_vec3(wind, "wind_mps");
        bool single = false;
        const py::array_t<double> v = euler_rows(velocity, "velocity_mps", &single);
        const DoubleArray q = to_array(quaternion, "quaternion");
        const py::ssize_t n = single ? 1 : v.shape(0);
        const bool shape_ok = single ? (q.ndim() == 1 && q.shape(0) == 4)
                                     : (q.ndim() == 2 && q.shape(0) == n && q.shape(1) == 4);
        if (!shape_ok)
          raise_invalid("quaternion: must be (4,) w, x, y, z for a (3,) velocity, (N, 4) for (N, 3); got " +
                        short_repr(quaternion));
        const double* qd = q.data();
        py::array_t<double> out(single ? std::vector<py::ssize_t>{3} : std::vector<py::ssize_t>{n, 3});
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < n; ++i, qd += 4, o += 3) {
          const Quat qi(qd[0], qd[1], qd[2], qd[3]);
          if (!std::isfinite(qi.norm()) || !(qi.norm() > 0.0))
            raise_invalid("quaternion[" + std::to_string(i) + "]: must be finite and nonzero");
          const Vec3 s = body_drag_accel(c, w, euler_row(v, i), qi);
          o[0] = s.x(), o[1] = s.y(), o[2] = s.z();
        }
        return std::move(out);
      },
      py::arg("coeff_over_mass_per_m"), py::arg("wind_mps"), py::arg("velocity_mps"), py::arg("quaternion"),
      "Quadratic body-axis drag acceleration s = R (-(c / m) o v_a |v_a|), v_a = R^T (v - w) [m/s^2, ENU] "
      "(Section III.B): (3,) for a (3,) velocity and (4,) quaternion, (N, 3) for (N, 3) and (N, 4)");

  // The estimate that the estimator produces and the planner and power model consume.
  py::class_<DisturbanceEstimate> dist_cls(m, "DisturbanceEstimate",
                                           "Drag/wind estimate with first derivatives, extrapolated linearly "
                                           "in forward time (Remark IV.1); ENU, mass-normalised drag");
  dist_cls
      .def(py::init([](py::handle time_s, py::object drag, py::object drag_rate, py::object wind,
                       py::object wind_rate, py::object omega, py::object omega_rate, py::object coeff,
                       py::object model_ref) {
             auto v = [](const py::object& o, const char* f) {
               return o.is_none() ? Vec3(Vec3::Zero()) : to_vec3(o, f);
             };
             // Field names as the setters and DisturbanceEstimate::validate give them: this
             // constructor is the one conversion every disturbance argument goes through
             // (urbanflight.estimation.as_disturbance).
             DisturbanceEstimate d;
             d.time_s = to_double(time_s, "disturbance.time_s");
             d.drag_accel_mps2 = v(drag, "disturbance.drag_accel_mps2");
             d.drag_accel_rate_mps3 = v(drag_rate, "disturbance.drag_accel_rate_mps3");
             d.wind_mps = v(wind, "disturbance.wind_mps");
             d.wind_rate_mps2 = v(wind_rate, "disturbance.wind_rate_mps2");
             d.air_angular_velocity_radps = v(omega, "disturbance.air_angular_velocity_radps");
             d.air_angular_velocity_rate_radps2 =
                 v(omega_rate, "disturbance.air_angular_velocity_rate_radps2");
             d.drag_coeff_per_m = v(coeff, "disturbance.drag_coeff_per_m");
             d.drag_model_ref_mps2 = v(model_ref, "disturbance.drag_model_ref_mps2");
             check(d.validate());
             return d;
           }),
           py::arg("time_s") = DisturbanceEstimate{}.time_s, py::arg("drag_accel_mps2") = py::none(),
           py::arg("drag_accel_rate_mps3") = py::none(), py::arg("wind_mps") = py::none(),
           py::arg("wind_rate_mps2") = py::none(), py::arg("air_angular_velocity_radps") = py::none(),
           py::arg("air_angular_velocity_rate_radps2") = py::none(), py::arg("drag_coeff_per_m") = py::none(),
           py::arg("drag_model_ref_mps2") = py::none())
      .def("drag_accel_at", py::overload_cast<double>(&DisturbanceEstimate::drag_accel_at, py::const_),
           py::arg("tau_s"))
      .def_property_readonly(
          "has_drag_model", &DisturbanceEstimate::has_drag_model,
          "drag_coeff_per_m is not zero: the planner models the drag at its planned air velocity")
      .def(
          "drag_model_accel",
          [](const DisturbanceEstimate& d, py::handle v, const Mat3& r, double tau_s) {
            if (!all_finite(r)) raise_invalid("world_R_body: must be finite");
            return d.drag_model_accel(to_vec3(v, "velocity_mps"), r, tau_s);
          },
          py::arg("velocity_mps"), py::arg("world_R_body"), py::arg("tau_s"),
          "The drag model m(v, R, tau) = R (-c o u |u|), u = R^T (v - wind_at(tau)) (ENU, m/s^2)")
      .def("wind_at", &DisturbanceEstimate::wind_at, py::arg("tau_s"))
      .def("air_angular_velocity_at", &DisturbanceEstimate::air_angular_velocity_at, py::arg("tau_s"))
      .def("validate", [](const DisturbanceEstimate& d) { check(d.validate()); });
  def_double(dist_cls, "time_s", &DisturbanceEstimate::time_s, "disturbance.time_s");
  def_vec3(dist_cls, "drag_accel_mps2", &DisturbanceEstimate::drag_accel_mps2, "disturbance.drag_accel_mps2");
  def_vec3(dist_cls, "drag_accel_rate_mps3", &DisturbanceEstimate::drag_accel_rate_mps3,
           "disturbance.drag_accel_rate_mps3");
  def_vec3(dist_cls, "wind_mps", &DisturbanceEstimate::wind_mps, "disturbance.wind_mps");
  def_vec3(dist_cls, "wind_rate_mps2", &DisturbanceEstimate::wind_rate_mps2, "disturbance.wind_rate_mps2");
  def_vec3(dist_cls, "air_angular_velocity_radps", &DisturbanceEstimate::air_angular_velocity_radps,
           "disturbance.air_angular_velocity_radps");
  def_vec3(dist_cls, "air_angular_velocity_rate_radps2",
           &DisturbanceEstimate::air_angular_velocity_rate_radps2,
           "disturbance.air_angular_velocity_rate_radps2");
  def_vec3(dist_cls, "drag_coeff_per_m", &DisturbanceEstimate::drag_coeff_per_m,
           "disturbance.drag_coeff_per_m");
  def_vec3(dist_cls, "drag_model_ref_mps2", &DisturbanceEstimate::drag_model_ref_mps2,
           "disturbance.drag_model_ref_mps2");

  auto rot = m.def_submodule("rotation", "Attitude conversions (ENU world, FLU body, ZYX Euler)");
  // Each conversion takes one (3,) Euler triple or an (N, 3) array of them; the binding only
  // loops over the rows, the C++ function does the work.
  rot.def(
      "rotation_from_euler",
      [](py::handle e) -> py::object {
        bool single = false;
        const py::array_t<double> a = euler_rows(e, "euler", &single);
        if (single) return py::cast(Mat3(rotation_from_euler(euler_row(a, 0))));
        py::array_t<double> out({a.shape(0), py::ssize_t(3), py::ssize_t(3)});
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < a.shape(0); ++i, o += 9) {
          const Mat3 r = rotation_from_euler(euler_row(a, i));
          for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) o[3 * j + k] = r(j, k);
        }
        return std::move(out);
      },
      py::arg("euler"), "world_R_body = Rz(yaw) Ry(pitch) Rx(roll): (3, 3) for (3,), (N, 3, 3) for (N, 3)");
  rot.def(
      "euler_from_rotation",
      [](py::handle obj) {
        auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
        if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
          raise_invalid("world_R_body: must be a 3 x 3 rotation matrix, got " + short_repr(obj));
        Mat3 r;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) r(i, j) = a.data()[3 * i + j];
        if (!all_finite(r)) raise_invalid("world_R_body: must be finite");
        const double err = (r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff();
        if (err > 1e-6 || r.determinant() < 0.0)
          raise_invalid("world_R_body: must be a rotation (orthonormal, det +1; |R^T R - I| = " +
                        std::to_string(err) + ", det = " + std::to_string(r.determinant()) + ")");
        return euler_from_rotation(r);
      },
      py::arg("world_R_body"), "ZYX Euler [roll pitch yaw] of a rotation matrix");
  rot.def(
      "quaternion_from_euler",
      [](py::handle e) -> py::object {
        bool single = false;
        const py::array_t<double> a = euler_rows(e, "euler", &single);
        py::array_t<double> out({a.shape(0), py::ssize_t(4)});
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < a.shape(0); ++i, o += 4) {
          const Quat q = quaternion_from_euler(euler_row(a, i));
          o[0] = q.w();
          o[1] = q.x();
          o[2] = q.y();
          o[3] = q.z();
        }
        if (single) return out.reshape({py::ssize_t(4)});
        return std::move(out);
      },
      py::arg("euler"), "unit quaternion [w x y z]: (4,) for (3,), (N, 4) for (N, 3)");
  rot.def(
      "euler_from_quaternion",
      [](const Vec4& q) {
        if (!all_finite(q) || q.norm() < 1e-12) raise_invalid("quaternion: must be finite and non-zero");
        return euler_from_quaternion(Quat(q(0), q(1), q(2), q(3)));
      },
      py::arg("quaternion"));
  rot.def(
      "euler_rate_matrix", [](py::handle e) { return euler_rate_matrix(to_vec3(e, "euler")); },
      py::arg("euler"), "H(E) of eq. (34): dE/dt = H omega");
  rot.def(
      "euler_rate_matrix_inverse",
      [](py::handle e) { return euler_rate_matrix_inverse(to_vec3(e, "euler")); }, py::arg("euler"),
      "H^-1(E) of eq. (35)");
  rot.def(
      "euler_rates",
      [](py::handle e, py::handle w) -> py::object {
        bool single = false, single_w = false;
        const py::array_t<double> a = euler_rows(e, "euler", &single);
        const py::array_t<double> b = euler_rows(w, "body_rate", &single_w);
        if (b.shape(0) != a.shape(0))
          raise_invalid("body_rate: has " + std::to_string(b.shape(0)) + " rows, euler has " +
                        std::to_string(a.shape(0)));
        py::array_t<double> out = new_points(a.shape(0));
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < a.shape(0); ++i, o += 3) {
          const Vec3 r = euler_rate_matrix(euler_row(a, i)) * euler_row(b, i);
          o[0] = r.x();
          o[1] = r.y();
          o[2] = r.z();
        }
        if (single && single_w) return out.reshape({py::ssize_t(3)});
        return std::move(out);
      },
      py::arg("euler"), py::arg("body_rate"),
      "dE/dt = H(E) omega of eq. (34) [rad/s]: (3,) for (3,) inputs, (N, 3) for (N, 3)");
  rot.def(
      "tilt_from_euler",
      [](py::handle e) -> py::object {
        bool single = false;
        const py::array_t<double> a = euler_rows(e, "euler", &single);
        if (single) return py::float_(tilt_angle(rotation_from_euler(euler_row(a, 0))));
        py::array_t<double> out(a.shape(0));
        for (py::ssize_t i = 0; i < a.shape(0); ++i)
          out.mutable_data()[i] = tilt_angle(rotation_from_euler(euler_row(a, i)));
        return std::move(out);
      },
      py::arg("euler"), "tilt of the body z axis from the vertical [rad]: a float for (3,), (N,) for (N, 3)");
}

}  // namespace urbanflight::bindings
