#include "common.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight::bindings {

void init_vehicle(py::module_& m) {
  py::class_<VehicleParams>(m, "VehicleParams",
                            "Vehicle model parameters (units in the names; docs/vehicles.md)")
      .def(py::init<>())
      .def_readwrite("mass_kg", &VehicleParams::mass_kg)
      .def_property(
          "inertia_kgm2", [](const VehicleParams& p) { return Mat3(p.inertia_kgm2); },
          [](VehicleParams& p, const Mat3& j) { p.inertia_kgm2 = j; })
      .def_property_readonly("rotor_count", [](const VehicleParams& p) { return p.rotor_count; })
      .def_property_readonly("rotor_positions_m",
                             [](const VehicleParams& p) {
                               Eigen::MatrixX3d a(p.rotor_count, 3);
                               for (int i = 0; i < p.rotor_count; ++i)
                                 a.row(i) = p.rotors[i].position_m.transpose();
                               return a;
                             })
      .def_property_readonly("rotor_spin",
                             [](const VehicleParams& p) {
                               Eigen::VectorXi s(p.rotor_count);
                               for (int i = 0; i < p.rotor_count; ++i) s(i) = p.rotors[i].spin;
                               return s;
                             })
      .def_property_readonly("rotor_radius_m",
                             [](const VehicleParams& p) {
                               Eigen::VectorXd s(p.rotor_count);
                               for (int i = 0; i < p.rotor_count; ++i) s(i) = p.rotors[i].radius_m;
                               return s;
                             })
      .def(
          "set_rotors",
          [](VehicleParams& p, const Eigen::MatrixXd& positions, const Eigen::VectorXi& spin,
             const Eigen::VectorXd& radius) {
            const Eigen::Index n = positions.rows();
            if (positions.cols() != 3)
              raise_invalid("rotor_positions_m: must have shape (n, 3)");
            if (n > kMaxRotors || n < 1)
              raise_invalid("rotor_count = " + std::to_string(n) + ": must be in [1, " +
                            std::to_string(kMaxRotors) + "]");
            if (spin.size() != n) raise_invalid("rotor_spin: must have one entry per rotor");
            if (radius.size() != n && radius.size() != 1)
              raise_invalid("rotor_radius_m: must have one entry per rotor or be a scalar");
            p.rotor_count = int(n);
            for (Eigen::Index i = 0; i < n; ++i) {
              p.rotors[i].position_m = positions.row(i).transpose();
              p.rotors[i].spin = spin(i);
              p.rotors[i].radius_m = radius.size() == 1 ? radius(0) : radius(i);
            }
          },
          py::arg("positions_m"), py::arg("spin"), py::arg("radius_m"),
          "Replace the rotor layout: positions (n, 3) in FLU, spin +1/-1, disc radius")
      .def_readwrite("thrust_coeff_n_per_radps2", &VehicleParams::thrust_coeff_n_per_radps2)
      .def_readwrite("torque_coeff_nm_per_radps2", &VehicleParams::torque_coeff_nm_per_radps2)
      .def_readwrite("motor_time_constant_s", &VehicleParams::motor_time_constant_s)
      .def_readwrite("rotor_thrust_min_n", &VehicleParams::rotor_thrust_min_n)
      .def_readwrite("rotor_thrust_max_n", &VehicleParams::rotor_thrust_max_n)
      .def_readwrite("rotor_inertia_kgm2", &VehicleParams::rotor_inertia_kgm2)
      .def_property(
          "drag_coeff_n_per_mps2", [](const VehicleParams& p) { return Vec3(p.drag_coeff_n_per_mps2); },
          [](VehicleParams& p, const Vec3& c) { p.drag_coeff_n_per_mps2 = c; })
      .def_property(
          "rot_drag_coeff_nm_per_radps2",
          [](const VehicleParams& p) { return Vec3(p.rot_drag_coeff_nm_per_radps2); },
          [](VehicleParams& p, const Vec3& c) { p.rot_drag_coeff_nm_per_radps2 = c; })
      .def_readwrite("max_tilt_rad", &VehicleParams::max_tilt_rad)
      .def_readwrite("max_body_rate_radps", &VehicleParams::max_body_rate_radps)
      .def_readwrite("max_angular_accel_radps2", &VehicleParams::max_angular_accel_radps2)
      .def_readwrite("max_yaw_rate_radps", &VehicleParams::max_yaw_rate_radps)
      .def_readwrite("max_yaw_accel_radps2", &VehicleParams::max_yaw_accel_radps2)
      .def("validate", [](const VehicleParams& p) { check(p.validate()); },
           "Raise InvalidInputError naming the first wrong field")
      .def("allocation_matrix",
           [](const VehicleParams& p) { return Eigen::MatrixXd(allocation_matrix(p)); },
           "B with [f_T, tau_x, tau_y, tau_z] = B f")
      .def("hover_rotor_thrust_n",
           [](const VehicleParams& p) {
             check(p.validate());
             RotorVector f;
             check(hover_rotor_thrust(p, &f));
             return Eigen::VectorXd(f);
           })
      .def("copy", [](const VehicleParams& p) { return VehicleParams(p); })
      .def("__copy__", [](const VehicleParams& p) { return VehicleParams(p); })
      .def("__deepcopy__", [](const VehicleParams& p, py::dict) { return VehicleParams(p); })
      .def("__repr__", [](const VehicleParams& p) {
        return "VehicleParams(mass_kg=" + std::to_string(p.mass_kg) +
               ", rotor_count=" + std::to_string(p.rotor_count) + ")";
      });

  auto presets = m.def_submodule("presets", "Vehicle presets (docs/vehicles.md)");
  presets.def("s1000", &presets::s1000, py::arg("takeoff_mass_kg") = 9.5);
  presets.def("hexacopter", &presets::hexacopter);
  presets.def("quadrotor", &presets::quadrotor);
}

}  // namespace urbanflight::bindings
