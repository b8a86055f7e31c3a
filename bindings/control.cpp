// Estimation and control bindings: each real-time class with step(...), and the
// closed-loop runner behind urbanflight.track (GIL released during the loop).
#include <memory>

#include "closed_loop_log.hpp"
#include "common.hpp"
#include "object_lock.hpp"
#include "urbanflight/control/control_mode.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/sim/closed_loop.hpp"

namespace urbanflight::bindings {
namespace {

WindField* wind_ptr(const py::object& wind) {
  if (wind.is_none()) return nullptr;
  try {
    return wind.cast<WindField*>();
  } catch (const py::cast_error&) {
    raise_invalid("wind: must be an urbanflight.wind field or None");
  }
}

Quat quat_from(const py::handle& q) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(q);
  if (!a || a.size() != 4) raise_invalid("quaternion: must be [w x y z]");
  const double* d = a.data();
  Quat r(d[0], d[1], d[2], d[3]);
  return r;
}

py::dict estimate_dict(const EstimatorOutput& o) {
  py::dict d;
  d["drag_accel"] = o.disturbance.drag_accel_mps2;
  d["drag_accel_rate"] = o.disturbance.drag_accel_rate_mps3;
  d["wind"] = o.disturbance.wind_mps;
  d["wind_rate"] = o.disturbance.wind_rate_mps2;
  d["air_angular_velocity"] = o.disturbance.air_angular_velocity_radps;
  d["air_angular_velocity_rate"] = o.disturbance.air_angular_velocity_rate_radps2;
  d["drag_angular_accel"] = o.drag_angular_accel_radps2;
  d["drag_force_n"] = o.drag_force_n;
  d["drag_torque_nm"] = o.drag_torque_nm;
  d["drag_coeff"] = o.drag_coeff_hat;
  d["rot_drag_coeff"] = o.rot_drag_coeff_hat;
  d["wind_observable"] = py::make_tuple(o.wind_observable[0], o.wind_observable[1], o.wind_observable[2]);
  d["input_rejected"] = o.input_rejected;
  return d;
}

}  // namespace

void init_control(py::module_& m) {
  auto c = m.def_submodule("control", "Estimation, baseline PID, adaptive augmentation, closed loop");

  py::class_<DragEstimator>(c, "DragEstimator",
                            "Predictor-based drag/wind estimator (Section VII).\n\nThread safety: safe to "
                            "share across threads; step() holds the GIL (it is microseconds long), so "
                            "concurrent calls serialise.")
      .def(py::init([](py::handle vehicle, py::handle dt_s, py::handle wn_v, py::handle zeta_v,
                       py::handle wn_w, py::handle zeta_w) {
             const VehicleParams& v =
                 to_ref<VehicleParams>(vehicle, "vehicle", "an urbanflight.VehicleParams");
             DragEstimatorParams p;
             p.translational_natural_freq_radps = to_double(wn_v, "natural_freq_radps");
             p.translational_damping = to_double(zeta_v, "damping");
             p.rotational_natural_freq_radps = to_double(wn_w, "rotational_natural_freq_radps");
             p.rotational_damping = to_double(zeta_w, "rotational_damping");
             auto e = std::make_unique<DragEstimator>();
             check(e->configure(v, p, to_double(dt_s, "dt_s")));
             return e;
           }),
           py::arg("vehicle"), py::arg("dt_s") = 0.001, py::arg("natural_freq_radps") = 12.0,
           py::arg("damping") = 0.9, py::arg("rotational_natural_freq_radps") = 15.0,
           py::arg("rotational_damping") = 0.9)
      .def(
          "reset",
          [](DragEstimator& e, py::object v, py::object w) {
            e.reset(v.is_none() ? Vec3::Zero() : to_vec3(v, "velocity"),
                    w.is_none() ? Vec3::Zero() : to_vec3(w, "body_rate"));
          },
          py::arg("velocity") = py::none(), py::arg("body_rate") = py::none())
      .def(
          "step",
          [](DragEstimator& e, py::handle velocity, py::handle quaternion, py::handle body_rate,
             py::handle thrust_n, py::handle torque_nm, py::handle rotor_speed_sum,
             py::object air_velocity_body) {
            EstimatorMeasurement meas;
            meas.velocity_mps = to_vec3(velocity, "velocity", false);
            meas.attitude = quat_from(quaternion);
            meas.body_rate_radps = to_vec3(body_rate, "body_rate", false);
            meas.thrust_n = to_double(thrust_n, "thrust_n");
            meas.torque_nm = to_vec3(torque_nm, "torque_nm", false);
            meas.rotor_speed_sum_radps = to_double(rotor_speed_sum, "rotor_speed_sum_radps");
            if (!air_velocity_body.is_none()) {
              meas.air_velocity_known = true;
              meas.air_velocity_body_mps = to_vec3(air_velocity_body, "air_velocity_body", false);
            }
            EstimatorOutput out;
            check(e.update(meas, &out));
            return estimate_dict(out);
          },
          py::arg("velocity"), py::arg("quaternion"), py::arg("body_rate"), py::arg("thrust_n"),
          py::arg("torque_nm"), py::arg("rotor_speed_sum_radps") = 0.0,
          py::arg("air_velocity_body") = py::none(),
          "One estimator step; returns the estimate (ENU) as a dict");

  py::class_<BaselineController>(c, "BaselineController",
                                 "PID altitude and attitude autopilot.\n\nThread safety: safe to share "
                                 "across threads; step() holds the GIL, so concurrent calls serialise.")
      .def(py::init([](py::handle vehicle, py::handle scale_obj, py::handle dt_s) {
             const VehicleParams& v =
                 to_ref<VehicleParams>(vehicle, "vehicle", "an urbanflight.VehicleParams");
             const double scale = to_double(scale_obj, "gain_scale");
             check(require_positive("gain_scale", scale));
             auto b = std::make_unique<BaselineController>();
             check(b->configure(nominal_baseline_gains(v).scaled(scale), to_double(dt_s, "dt_s")));
             return b;
           }),
           py::arg("vehicle"), py::arg("gain_scale") = 1.0, py::arg("dt_s") = 0.001)
      .def("reset", &BaselineController::reset)
      .def(
          "step",
          [](BaselineController& b, py::handle e_z, py::handle e_vz, py::handle e_euler,
             py::handle e_euler_rate, py::handle sat) {
            BaselineInput in;
            in.altitude_error_m = to_double(e_z, "altitude_error_m");
            in.vertical_speed_error_mps = to_double(e_vz, "vertical_speed_error_mps");
            in.euler_error_rad = to_vec3(e_euler, "euler_error", false);
            in.euler_rate_error_radps = to_vec3(e_euler_rate, "euler_rate_error", false);
            in.saturated = to_bool(sat, "saturated");
            BaselineOutput out;
            check(b.step(in, &out));
            return py::make_tuple(out.thrust_accel_mps2, Vec3(out.torque_nm));
          },
          py::arg("altitude_error_m"), py::arg("vertical_speed_error_mps"), py::arg("euler_error_rad"),
          py::arg("euler_rate_error_radps"), py::arg("saturated") = false,
          "Returns (thrust acceleration u_z,bl [m/s^2], torque [N m])");

  py::class_<AdaptiveAugmentation>(c, "AdaptiveAugmentation",
                                   "Corrected eqs. (29)-(41).\n\nThread safety: safe to share across "
                                   "threads; step() holds the GIL, so concurrent calls serialise.")
      .def(py::init([](py::handle vehicle, py::handle dt_s) {
             const VehicleParams& v =
                 to_ref<VehicleParams>(vehicle, "vehicle", "an urbanflight.VehicleParams");
             auto a = std::make_unique<AdaptiveAugmentation>();
             check(a->configure(v, nominal_baseline_gains(v), AugmentationParams{}, to_double(dt_s, "dt_s")));
             return a;
           }),
           py::arg("vehicle"), py::arg("dt_s") = 0.001)
      .def("reset", &AdaptiveAugmentation::reset)
      .def(
          "step",
          [](AdaptiveAugmentation& a, py::handle e_z, py::handle e_vz, py::handle a_z_com, py::handle u_ff,
             py::handle s_vz, py::handle euler, py::handle e_euler, py::handle e_com_rate,
             py::handle e_com_accel, py::handle w, py::handle s_w, py::handle omega_m, py::handle sat) {
            AugmentationInput in;
            in.altitude_error_m = to_double(e_z, "altitude_error_m");
            in.vertical_speed_error_mps = to_double(e_vz, "vertical_speed_error_mps");
            in.vertical_accel_com_mps2 = to_double(a_z_com, "vertical_accel_com_mps2");
            in.baseline_feedforward_mps2 = to_double(u_ff, "baseline_feedforward_mps2");
            in.drag_accel_z_mps2 = to_double(s_vz, "drag_accel_z_mps2");
            in.euler_rad = to_vec3(euler, "euler", false);
            in.euler_error_rad = to_vec3(e_euler, "euler_error", false);
            in.euler_com_rate_radps = to_vec3(e_com_rate, "euler_com_rate", false);
            in.euler_com_accel_radps2 = to_vec3(e_com_accel, "euler_com_accel", false);
            in.body_rate_radps = to_vec3(w, "body_rate", false);
            in.drag_angular_accel_radps2 = to_vec3(s_w, "drag_angular_accel", false);
            in.rotor_speed_sum_radps = to_double(omega_m, "rotor_speed_sum_radps");
            in.saturated = to_bool(sat, "saturated");
            AugmentationOutput out;
            check(a.step(in, &out));
            py::dict d;
            d["thrust_accel"] = out.thrust_accel_mps2;
            d["torque_nm"] = out.torque_nm;
            d["altitude_gains"] = out.altitude_gains;
            d["attitude_kp"] = out.attitude_kp;
            d["attitude_ki"] = out.attitude_ki;
            d["attitude_kd"] = out.attitude_kd;
            d["adaptation_frozen"] = out.adaptation_frozen;
            return d;
          },
          py::arg("altitude_error_m"), py::arg("vertical_speed_error_mps"),
          py::arg("vertical_accel_com_mps2"), py::arg("baseline_feedforward_mps2"),
          py::arg("drag_accel_z_mps2"), py::arg("euler_rad"), py::arg("euler_error_rad"),
          py::arg("euler_com_rate_radps"), py::arg("euler_com_accel_radps2"), py::arg("body_rate_radps"),
          py::arg("drag_angular_accel_radps2"), py::arg("rotor_speed_sum_radps") = 0.0,
          py::arg("saturated") = false);

  c.def(
      "run_tracking",
      [](const VehicleParams& vehicle, py::object wind, py::handle controller, py::handle scale, int seed,
         double dt_s, double ref_dt, py::array_t<double, py::array::c_style | py::array::forcecast> pos,
         py::array_t<double, py::array::c_style | py::array::forcecast> vel,
         py::array_t<double, py::array::c_style | py::array::forcecast> acc,
         py::array_t<double, py::array::c_style | py::array::forcecast> jerk,
         py::array_t<double, py::array::c_style | py::array::forcecast> yaw,
         py::array_t<double, py::array::c_style | py::array::forcecast> yaw_rate, int failed_rotor,
         int log_every) {
        ClosedLoopConfig cfg;
        check(tracking_params_for(vehicle,
                                  to_str(controller, "controller", "'adaptive' or 'baseline'").c_str(),
                                  to_double(scale, "baseline_gain_scale"), &cfg.controller));
        const py::ssize_t n = yaw.size();
        for (auto* a : {&pos, &vel, &acc, &jerk})
          if (a->size() != 3 * n) raise_invalid("reference arrays: must be (N, 3) with N = len(yaw)");
        if (yaw_rate.size() != n) raise_invalid("reference yaw_rate: must have N entries");
        TabulatedReference ref;
        check(ref.assign(ref_dt, int(n), pos.data(), vel.data(), acc.data(), jerk.data(), yaw.data(),
                         yaw_rate.data()));
        cfg.vehicle = vehicle;
        cfg.dt_s = dt_s;
        cfg.seed = static_cast<std::uint64_t>(seed);
        cfg.failed_rotor = failed_rotor;
        cfg.log_every = log_every;  // validated by run_closed_loop (>= 1)
        WindField* w = wind_ptr(wind);
        // A stateful wind field is reset at the start of the run and advanced throughout:
        // its lock is held for the whole run, so runs sharing one field serialise and each
        // sees the field as a fresh one (the sequential result).
        LockSet locks;
        locks.add_wind(w);
        ClosedLoopLog log;
        ClosedLoopMetrics met;
        Status s;
        {
          py::gil_scoped_release release;
          ScopedLocks held(locks);
          s = run_closed_loop(cfg, ref, w, &log, &met);
        }
        check(s);
        py::dict d = closed_loop_log_dict(log);
        add_tracking_metrics(met, d);
        return d;
      },
      py::arg("vehicle"), py::arg("wind"), py::arg("controller"), py::arg("baseline_gain_scale"),
      py::arg("seed"), py::arg("dt_s"), py::arg("reference_dt_s"), py::arg("position"), py::arg("velocity"),
      py::arg("acceleration"), py::arg("jerk"), py::arg("yaw"), py::arg("yaw_rate"),
      py::arg("failed_rotor") = -1, py::arg("log_every") = 1);
}

}  // namespace urbanflight::bindings
