#include <cmath>
#include <memory>

#include "common.hpp"
#include "object_lock.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight::bindings {
namespace {

enum class Quantity { kVelocity, kVelocityRate, kAngularVelocity };

// Evaluates a field at times t (scalar or (N,)) and positions ((3,) or (N, 3)).
// Stateful fields are advanced to each time for a stationary observer first.
py::array_t<double> evaluate(WindField& field, py::handle t, py::handle position, Quantity which) {
  bool single = false;
  py::array_t<double> pts = to_points(position, "position", &single);
  auto times = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(t);
  if (!times || times.ndim() > 1) raise_invalid("t: must be a float or a 1-D array");
  const py::ssize_t nt = times.ndim() == 0 ? 1 : times.shape(0);
  const py::ssize_t np_ = pts.shape(0);
  if (nt != 1 && np_ != 1 && nt != np_)
    raise_invalid("t: has " + std::to_string(nt) + " entries but position has " + std::to_string(np_) +
                  " points");
  const py::ssize_t n = std::max(nt, np_);
  const double* td = times.data();
  const double* pd = pts.data();
  for (py::ssize_t i = 0; i < nt; ++i)
    if (!std::isfinite(td[i])) raise_invalid("t = " + std::to_string(td[i]) + ": must be finite");
  for (py::ssize_t i = 0; i < 3 * np_; ++i)
    if (!std::isfinite(pd[i])) raise_invalid("position: must be finite");
  py::array_t<double> out = new_points(n);
  double* od = out.mutable_data();
  LockSet locks;
  locks.add_wind(&field);
  {
    py::gil_scoped_release release;
    ScopedLocks held(locks);
    for (py::ssize_t i = 0; i < n; ++i) {
      const double ti = td[nt == 1 ? 0 : i];
      const double* p = pd + 3 * (np_ == 1 ? 0 : i);
      const Vec3 r(p[0], p[1], p[2]);
      field.advance(ti, r, Vec3::Zero());
      const WindSample s = field.sample(ti, r);
      const Vec3& v = which == Quantity::kVelocity       ? s.velocity_mps
                      : which == Quantity::kVelocityRate ? s.velocity_rate_mps2
                                                         : s.angular_velocity_radps;
      od[3 * i] = v.x();
      od[3 * i + 1] = v.y();
      od[3 * i + 2] = v.z();
    }
  }
  if (single && n == 1) return out.reshape({py::ssize_t(3)});
  return out;
}

}  // namespace

void bind_wind_fields(py::module_& w);  // wind_fields.cpp: Dryden, Urban, Grid, Sum

void init_wind(py::module_& m) {
  auto w = m.def_submodule("wind", "Wind fields: velocity, its time derivative, air angular velocity");
  py::class_<WindField, std::shared_ptr<WindField>>(
      w, "WindField",
      "Base of every wind field.\n\nThread safety: every field is safe to share across threads. "
      "Constant, Urban and Grid are immutable; Dryden (stateful) and a Sum holding one serialise "
      "concurrent calls on a per-field lock.")
      .def(
          "velocity",
          [](WindField& f, py::handle t, py::handle p) { return evaluate(f, t, p, Quantity::kVelocity); },
          py::arg("t"), py::arg("position"), "wind velocity [m/s], ENU; (3,) or (N, 3)")
      .def(
          "velocity_rate",
          [](WindField& f, py::handle t, py::handle p) { return evaluate(f, t, p, Quantity::kVelocityRate); },
          py::arg("t"), py::arg("position"), "local time derivative of the wind [m/s^2], ENU")
      .def(
          "angular_velocity",
          [](WindField& f, py::handle t, py::handle p) {
            return evaluate(f, t, p, Quantity::kAngularVelocity);
          },
          py::arg("t"), py::arg("position"), "air angular velocity curl(w)/2 [rad/s], ENU")
      .def(
          "reset",
          [](WindField& f) {
            LockSet locks;
            locks.add_wind(&f);
            py::gil_scoped_release release;
            ScopedLocks held(locks);
            f.reset();
          },
          "Back to the state at t = 0");

  py::class_<ConstantWind, WindField, std::shared_ptr<ConstantWind>>(w, "Constant", "Uniform steady wind")
      .def(py::init([](py::object velocity, py::object angular_velocity) {
             const Vec3 v = velocity.is_none() ? Vec3::Zero() : to_vec3(velocity, "velocity");
             const Vec3 a =
                 angular_velocity.is_none() ? Vec3::Zero() : to_vec3(angular_velocity, "angular_velocity");
             return std::make_shared<ConstantWind>(v, a);
           }),
           py::arg("velocity") = py::none(), py::arg("angular_velocity") = py::none());

  bind_wind_fields(w);
}

}  // namespace urbanflight::bindings
