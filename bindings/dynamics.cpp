#include <memory>

#include "common.hpp"
#include "object_lock.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/dynamics/multirotor.hpp"

namespace urbanflight::bindings {
namespace {

// Owns the simulator and keeps the Python wind object alive while it is used.
// `locks`: this object's mutex and those of the stateful wind fields it flies through.
struct PyMultirotor : Lockable {
  Multirotor sim;
  py::object wind_ref;
  LockSet locks;
};

// Runs f(self) with the GIL released and self's locks held; for a call that reads state
// the locks are taken too, so a reader never sees a step half done.
template <class F>
auto locked(const PyMultirotor& self, F&& f) {
  py::gil_scoped_release release;
  ScopedLocks held(self.locks);
  return f();
}

WindField* wind_pointer(const py::object& wind) {
  if (wind.is_none()) return nullptr;
  try {
    return wind.cast<WindField*>();
  } catch (const py::cast_error&) {
    raise_invalid("wind: must be an urbanflight.wind field or None");
  }
}

}  // namespace

void init_dynamics(py::module_& m) {
  py::class_<MultirotorState>(m, "MultirotorState", "Snapshot of the rigid-body state")
      .def_readonly("time", &MultirotorState::time_s, "s")
      .def_property_readonly(
          "position", [](const MultirotorState& s) { return Vec3(s.position_m); }, "ENU, m")
      .def_property_readonly(
          "velocity", [](const MultirotorState& s) { return Vec3(s.velocity_mps); }, "ENU, m/s")
      .def_property_readonly("euler", &MultirotorState::euler, "[roll pitch yaw], rad (ZYX)")
      .def_property_readonly(
          "quaternion",
          [](const MultirotorState& s) {
            return Vec4(s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z());
          },
          "world_q_body [w x y z]")
      .def_property_readonly("rotation", &MultirotorState::world_R_body, "world_R_body")
      .def_property_readonly(
          "body_rate", [](const MultirotorState& s) { return Vec3(s.body_rate_radps); }, "FLU, rad/s")
      .def_property_readonly("rotor_thrust_n",
                             [](const MultirotorState& s) { return Eigen::VectorXd(s.rotor_thrust_n); });

  py::class_<MultirotorOutputs>(m, "MultirotorOutputs", "Truth at the start of the last step")
      .def_property_readonly("wind_velocity",
                             [](const MultirotorOutputs& o) { return Vec3(o.wind.velocity_mps); })
      .def_property_readonly("wind_angular_velocity",
                             [](const MultirotorOutputs& o) { return Vec3(o.wind.angular_velocity_radps); })
      .def_property_readonly("acceleration",
                             [](const MultirotorOutputs& o) { return Vec3(o.acceleration_mps2); })
      .def_property_readonly("drag_force_n", [](const MultirotorOutputs& o) { return Vec3(o.drag_force_n); })
      .def_property_readonly("drag_torque_nm",
                             [](const MultirotorOutputs& o) { return Vec3(o.drag_torque_nm); })
      .def_property_readonly("rotor_torque_nm",
                             [](const MultirotorOutputs& o) { return Vec3(o.rotor_torque_nm); })
      .def_property_readonly("gyro_torque_nm",
                             [](const MultirotorOutputs& o) { return Vec3(o.gyro_torque_nm); })
      .def_readonly("total_thrust_n", &MultirotorOutputs::total_thrust_n);

  py::class_<PyMultirotor>(
      m, "Multirotor",
      "6-DOF multirotor simulator (RK4, eqs. (1)-(2)).\n\nThread safety: safe to share across "
      "threads. Every call takes the simulator's own lock (and that of its wind field if the field "
      "is stateful), so concurrent steps serialise: 8 threads stepping one simulator end where the "
      "same steps made one after another end. Separate simulators run in parallel.")
      .def(py::init([](py::handle vehicle, py::object wind, py::handle dt) {
             const VehicleParams& v =
                 to_ref<VehicleParams>(vehicle, "vehicle", "an urbanflight.VehicleParams");
             const double dt_s = to_double(dt, "dt_s");
             WindField* wp = wind_pointer(wind);
             auto self = std::make_unique<PyMultirotor>();
             check(self->sim.configure(v, dt_s, wp));
             self->wind_ref = wind;
             self->locks.add(self.get());
             self->locks.add_wind(wp);
             return self;
           }),
           py::arg("vehicle"), py::arg("wind") = py::none(), py::arg("dt_s") = 0.001)
      .def(
          "reset",
          [](PyMultirotor& self, py::handle position, py::object velocity, py::object euler,
             py::object body_rate, py::object rotor_thrust_n) {
            const Vec3 p = to_vec3(position, "position");
            const Vec3 v = velocity.is_none() ? Vec3::Zero() : to_vec3(velocity, "velocity");
            const Vec3 e = euler.is_none() ? Vec3::Zero() : to_vec3(euler, "euler");
            const Vec3 w = body_rate.is_none() ? Vec3::Zero() : to_vec3(body_rate, "body_rate");
            if (rotor_thrust_n.is_none()) {
              check(locked(self, [&] { return self.sim.reset(p, v, e, w); }));
            } else {
              auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rotor_thrust_n);
              if (!a || a.ndim() != 1 || a.shape(0) > kMaxRotors)
                raise_invalid("rotor_thrust_n: must be a 1-D array of at most " + std::to_string(kMaxRotors) +
                              " thrusts, got " + short_repr(rotor_thrust_n));
              RotorVector rf(a.shape(0));
              for (py::ssize_t i = 0; i < a.shape(0); ++i) rf(i) = a.data()[i];
              check(locked(self, [&] { return self.sim.reset(p, v, e, w, &rf); }));
            }
          },
          py::arg("position"), py::arg("velocity") = py::none(), py::arg("euler") = py::none(),
          py::arg("body_rate") = py::none(), py::arg("rotor_thrust_n") = py::none())
      .def(
          "step",
          [](PyMultirotor& self, py::handle cmd, py::handle steps_obj) {
            const int steps = static_cast<int>(to_int(steps_obj, "steps", 1, 100000000));
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(cmd);
            if (!a || a.ndim() != 1)
              raise_invalid("rotor_thrust_cmd_n: must be a 1-D array with one entry per rotor");
            check(locked(self, [&] { return self.sim.step(a.data(), int(a.shape(0)), steps); }));
          },
          py::arg("rotor_thrust_cmd_n"), py::arg("steps") = 1)
      .def_property_readonly(
          "state", [](const PyMultirotor& self) { return locked(self, [&] { return self.sim.state(); }); })
      .def_property_readonly(
          "outputs",
          [](const PyMultirotor& self) { return locked(self, [&] { return self.sim.outputs(); }); })
      .def_property_readonly("vehicle", [](const PyMultirotor& self) { return self.sim.vehicle(); })
      .def_property_readonly("dt_s", [](const PyMultirotor& self) { return self.sim.dt_s(); })
      .def_property_readonly(
          "hover_thrust_n",
          [](const PyMultirotor& self) { return Eigen::VectorXd(self.sim.hover_thrust_n()); })
      .def_property_readonly("wind", [](const PyMultirotor& self) { return self.wind_ref; });
}

}  // namespace urbanflight::bindings
