#include <cmath>

#include "common.hpp"
#include "urbanflight/allocation/control_allocator.hpp"

namespace urbanflight::bindings {

void init_allocation(py::module_& m) {
  py::class_<AllocationResult>(m, "AllocationResult", "Rotor thrusts and what part of the wrench they make")
      .def_property_readonly("rotor_thrust_n",
                             [](const AllocationResult& r) { return Eigen::VectorXd(r.rotor_thrust_n); })
      .def_property_readonly(
          "allocated", [](const AllocationResult& r) { return Vec4(r.allocated); },
          "[f_T, tau_x, tau_y, tau_z] produced")
      .def_property_readonly(
          "unallocated", [](const AllocationResult& r) { return Vec4(r.unallocated); },
          "commanded minus produced")
      .def_readonly("saturated", &AllocationResult::saturated)
      .def_readonly("roll_pitch_scale", &AllocationResult::roll_pitch_scale)
      .def_readonly("yaw_scale", &AllocationResult::yaw_scale)
      .def_readonly("yaw_controllable", &AllocationResult::yaw_controllable);

  py::class_<ControlAllocator>(
      m, "ControlAllocator",
      "Wrench to rotor thrusts; roll/pitch > thrust > yaw under saturation.\n\nThread safety: "
      "safe to share across threads; every call holds the GIL (microseconds), so "
      "concurrent calls serialise.")
      .def(py::init([](py::handle vehicle) {
             const VehicleParams& v =
                 to_ref<VehicleParams>(vehicle, "vehicle", "an urbanflight.VehicleParams");
             ControlAllocator a;
             check(a.configure(v));
             return a;
           }),
           py::arg("vehicle"))
      .def(
          "step",
          [](ControlAllocator& a, py::handle thrust_n, py::handle torque_nm) {
            AllocationResult r;
            const double f = to_double(thrust_n, "thrust_n");
            if (!std::isfinite(f)) raise_invalid("thrust_n = " + std::to_string(f) + ": must be finite");
            check(a.allocate(f, to_vec3(torque_nm, "torque_nm"), &r));
            return r;
          },
          py::arg("thrust_n"), py::arg("torque_nm"))
      .def(
          "set_rotor_failed",
          [](ControlAllocator& a, py::handle rotor, py::handle failed) {
            const Status s = a.set_rotor_failed(static_cast<int>(to_int(rotor, "rotor", 0, kMaxRotors - 1)),
                                                to_bool(failed, "failed"));
            if (s.code() == StatusCode::kInvalidInput) raise_status(s);
            return s.is_ok();
          },
          py::arg("rotor"), py::arg("failed") = true,
          "Returns False when the remaining rotors cannot produce yaw torque (yaw is given up)")
      .def_property_readonly("active_rotor_count", &ControlAllocator::active_rotor_count)
      .def_property_readonly("max_balanced_thrust_n", &ControlAllocator::max_balanced_thrust_n,
                             "Largest total thrust [N] with zero roll and pitch torque (and zero yaw "
                             "torque while yaw is controllable) along the allocator's collective "
                             "direction over the active rotors")
      .def_property_readonly("yaw_controllable", &ControlAllocator::yaw_controllable,
                             "False when the active rotors cannot produce yaw torque");
}

}  // namespace urbanflight::bindings
