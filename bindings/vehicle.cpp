#include "common.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight::bindings {

void init_vehicle(py::module_& m) {
  py::class_<VehicleParams> vehicle_cls(
      m, "VehicleParams",
      "Vehicle model parameters (units in the names; docs/vehicles.md).\n\nThread safety: a plain value; "
      "safe to read from several threads, not to modify while another thread uses it.");
  vehicle_cls.def(py::init<>())
      .def_property(
          "inertia_kgm2", [](const VehicleParams& p) { return Mat3(p.inertia_kgm2); },
          [](VehicleParams& p, py::handle obj) {
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
            if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
              raise_invalid("vehicle.inertia_kgm2: must be a 3 x 3 matrix, got " + short_repr(obj));
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j) p.inertia_kgm2(i, j) = a.data()[3 * i + j];
          })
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
          [](VehicleParams& p, py::handle positions_obj, py::handle spin_obj, py::handle radius_obj) {
            using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;
            auto pa = Arr::ensure(positions_obj);
            if (!pa || pa.ndim() != 2 || pa.shape(1) != 3)
              raise_invalid("rotor_positions_m: must have shape (n, 3), got " + short_repr(positions_obj));
            if (pa.shape(0) > kMaxRotors || pa.shape(0) < 1)
              raise_invalid("rotor_count = " + std::to_string(pa.shape(0)) + ": must be in [1, " +
                            std::to_string(kMaxRotors) + "]");
            auto sa = Arr::ensure(spin_obj);
            if (!sa || sa.ndim() != 1)
              raise_invalid("rotor_spin: must be a 1-D array of +1/-1, got " + short_repr(spin_obj));
            auto ra = Arr::ensure(radius_obj);
            if (!ra || ra.ndim() > 1)
              raise_invalid("rotor_radius_m: must be a scalar or a 1-D array, got " + short_repr(radius_obj));
            Eigen::MatrixXd positions(pa.shape(0), 3);
            for (py::ssize_t i = 0; i < pa.shape(0); ++i)
              for (int k = 0; k < 3; ++k) positions(i, k) = pa.data()[3 * i + k];
            Eigen::VectorXi spin(sa.shape(0));
            for (py::ssize_t i = 0; i < sa.shape(0); ++i) {
              const double v = sa.data()[i];
              if (v != 1.0 && v != -1.0)
                raise_invalid("rotor_spin[" + std::to_string(i) + "] = " + std::to_string(v) +
                              ": must be +1 or -1");
              spin(i) = static_cast<int>(v);
            }
            Eigen::VectorXd radius(ra.size());
            for (py::ssize_t i = 0; i < ra.size(); ++i) radius(i) = ra.data()[i];
            const Eigen::Index n = positions.rows();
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
      .def_property(
          "drag_coeff_n_per_mps2", [](const VehicleParams& p) { return Vec3(p.drag_coeff_n_per_mps2); },
          [](VehicleParams& p, py::handle c) {
            p.drag_coeff_n_per_mps2 = to_vec3(c, "vehicle.drag_coeff_n_per_mps2", false);
          })
      .def_property(
          "rot_drag_coeff_nm_per_radps2",
          [](const VehicleParams& p) { return Vec3(p.rot_drag_coeff_nm_per_radps2); },
          [](VehicleParams& p, py::handle c) {
            p.rot_drag_coeff_nm_per_radps2 = to_vec3(c, "vehicle.rot_drag_coeff_nm_per_radps2", false);
          })
      .def(
          "validate", [](const VehicleParams& p) { check(p.validate()); },
          "Raise InvalidInputError naming the first wrong field")
      .def(
          "allocation_matrix", [](const VehicleParams& p) { return Eigen::MatrixXd(allocation_matrix(p)); },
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
  def_double(vehicle_cls, "mass_kg", &VehicleParams::mass_kg, "vehicle.mass_kg");
  def_double(vehicle_cls, "thrust_coeff_n_per_radps2", &VehicleParams::thrust_coeff_n_per_radps2,
             "vehicle.thrust_coeff_n_per_radps2");
  def_double(vehicle_cls, "torque_coeff_nm_per_radps2", &VehicleParams::torque_coeff_nm_per_radps2,
             "vehicle.torque_coeff_nm_per_radps2");
  def_double(vehicle_cls, "motor_time_constant_s", &VehicleParams::motor_time_constant_s,
             "vehicle.motor_time_constant_s");
  def_double(vehicle_cls, "rotor_thrust_min_n", &VehicleParams::rotor_thrust_min_n,
             "vehicle.rotor_thrust_min_n");
  def_double(vehicle_cls, "rotor_thrust_max_n", &VehicleParams::rotor_thrust_max_n,
             "vehicle.rotor_thrust_max_n");
  def_double(vehicle_cls, "rotor_inertia_kgm2", &VehicleParams::rotor_inertia_kgm2,
             "vehicle.rotor_inertia_kgm2");
  def_double(vehicle_cls, "max_tilt_rad", &VehicleParams::max_tilt_rad, "vehicle.max_tilt_rad");
  def_double(vehicle_cls, "max_body_rate_radps", &VehicleParams::max_body_rate_radps,
             "vehicle.max_body_rate_radps");
  def_double(vehicle_cls, "max_angular_accel_radps2", &VehicleParams::max_angular_accel_radps2,
             "vehicle.max_angular_accel_radps2");
  def_double(vehicle_cls, "max_yaw_rate_radps", &VehicleParams::max_yaw_rate_radps,
             "vehicle.max_yaw_rate_radps");
  def_double(vehicle_cls, "max_yaw_accel_radps2", &VehicleParams::max_yaw_accel_radps2,
             "vehicle.max_yaw_accel_radps2");

  auto presets = m.def_submodule("presets", "Vehicle presets (docs/vehicles.md)");
  presets.def("s1000", &s1000, py::arg("takeoff_mass_kg") = 9.5);
  presets.def("hexacopter", &hexacopter);
  presets.def("quadrotor", &quadrotor);
}

}  // namespace urbanflight::bindings
