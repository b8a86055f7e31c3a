// Mission bindings: the stateful closed loop the Python mission drives, following
// the planner's C++ trajectory directly (PlannedReference), with one log buffer
// sized up front for the whole mission. The GIL is released while it flies.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "closed_loop_log.hpp"
#include "common.hpp"
#include "trajectory_holder.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/sim/planned_reference.hpp"

namespace urbanflight::bindings {
namespace {

// ClosedLoop + its log + the objects it points to (kept alive here).
struct MissionLoop {
  ClosedLoop loop;
  ClosedLoopLog log;
  py::object wind;  // keeps the wind field alive
  std::unique_ptr<ReferenceTrajectory> reference;
  double dt_s = 0.001;
  int log_every = 1;
  int capacity = 0;
  bool log_full() const { return log.samples >= capacity; }
};

}  // namespace

void init_mission(py::module_& m) {
  auto mi = m.def_submodule("mission", "Closed loop for the urban mission (docs/mission.md)");

  py::class_<MissionLoop>(mi, "ClosedLoop",
                          "Vehicle + estimator + tracking controller + allocation at 1 kHz, keeping its "
                          "state across references (replanning)")
      .def(py::init([](const VehicleParams& vehicle, py::object wind, const std::string& controller,
                       double baseline_gain_scale, std::uint64_t seed, double dt_s, int log_every,
                       double capacity_s, py::object truth_vehicle) {
             ControlMode mode;
             if (controller == "adaptive") mode = ControlMode::kAdaptive;
             else if (controller == "baseline") mode = ControlMode::kBaseline;
             else raise_invalid("controller = '" + controller + "': must be 'adaptive' or 'baseline'");
             if (!std::isfinite(baseline_gain_scale) || baseline_gain_scale <= 0.0)
               raise_invalid("baseline_gain_scale = " + std::to_string(baseline_gain_scale) + ": must be > 0");
             if (!std::isfinite(capacity_s) || capacity_s <= 0.0 || capacity_s > 7200.0)
               raise_invalid("capacity_s = " + std::to_string(capacity_s) + ": must be in (0, 7200] s");
             if (log_every < 1) raise_invalid("log_every = " + std::to_string(log_every) + ": must be >= 1");
             if (!std::isfinite(dt_s) || dt_s <= 0.0) raise_invalid("dt_s = " + std::to_string(dt_s) + ": must be > 0");
             WindField* w = nullptr;
             if (!wind.is_none()) {
               try {
                 w = wind.cast<WindField*>();
               } catch (const py::cast_error&) {
                 raise_invalid("wind: must be an urbanflight.wind field or None");
               }
             }
             auto ml = std::make_unique<MissionLoop>();
             ClosedLoopConfig cfg;
             cfg.vehicle = vehicle;
             if (!truth_vehicle.is_none()) {
               try {
                 cfg.truth_vehicle = truth_vehicle.cast<VehicleParams>();
               } catch (const py::cast_error&) {
                 raise_invalid("truth_vehicle: must be a VehicleParams or None");
               }
               cfg.use_truth_vehicle = true;
             }
             cfg.dt_s = dt_s;
             cfg.controller = default_tracking_params(vehicle, mode, baseline_gain_scale);
             cfg.seed = seed;
             cfg.log_every = log_every;
             check(ml->loop.configure(cfg, w));
             ml->wind = std::move(wind);
             ml->dt_s = dt_s;
             ml->log_every = log_every;
             ml->capacity = static_cast<int>(std::ceil(capacity_s / (dt_s * log_every))) + 2;
             ml->log.reserve(ml->capacity, vehicle.rotor_count);
             return ml;
           }),
           py::arg("vehicle"), py::arg("wind") = py::none(), py::arg("controller") = "adaptive",
           py::arg("baseline_gain_scale") = 1.0, py::arg("seed") = 0, py::arg("dt_s") = 0.001,
           py::arg("log_every") = 10, py::arg("capacity_s") = 600.0,
           py::arg("truth_vehicle") = py::none())
      .def(
          "reset",
          [](MissionLoop& ml, py::handle position, py::handle velocity, double yaw_rad) {
            check(ml.loop.reset(to_vec3(position, "position"), to_vec3(velocity, "velocity"), yaw_rad));
            ml.log.samples = 0;
          },
          py::arg("position"), py::arg("velocity"), py::arg("yaw_rad") = 0.0,
          "Place the vehicle (at t = 0) and reset estimator, controller and log")
      .def(
          "set_reference",
          [](MissionLoop& ml, const PyTrajectory& trajectory, double t0_s) {
            if (!std::isfinite(t0_s)) raise_invalid("t0_s: must be finite");
            auto ref = std::make_unique<PlannedReference>();
            check(ref->assign(trajectory.segments.data(), static_cast<int>(trajectory.segments.size()),
                              trajectory.duration, trajectory.disturbance));
            ml.loop.set_reference(ref.get(), t0_s);
            ml.reference = std::move(ref);  // the old one is no longer referenced
          },
          py::arg("trajectory"), py::arg("t0_s"),
          "Follow a planned trajectory (a CoreTrajectory) from now on; its t = 0 is loop time t0_s")
      .def(
          "hold",
          [](MissionLoop& ml, py::handle position, double yaw_rad) {
            if (!std::isfinite(yaw_rad)) raise_invalid("yaw_rad: must be finite");
            auto ref = std::make_unique<HoverReference>(to_vec3(position, "position"), yaw_rad, 0.0);
            ml.loop.set_reference(ref.get(), ml.loop.time_s());
            ml.reference = std::move(ref);
          },
          py::arg("position"), py::arg("yaw_rad"), "Hover at a point with a yaw from now on")
      .def(
          "run_until",
          [](MissionLoop& ml, double t_end_s) {
            Status s;
            {
              py::gil_scoped_release release;
              s = ml.loop.run_until(t_end_s, &ml.log);
            }
            check(s);
          },
          py::arg("t_end_s"), "Fly until loop time t_end_s (logging every log_every steps)")
      .def("finish", [](MissionLoop& ml) { check(ml.loop.finish(&ml.log)); },
           "Log the final state (one control evaluation, no step)")
      .def(
          "set_rotor_failed",
          [](MissionLoop& ml, int rotor, bool failed) { check(ml.loop.set_rotor_failed(rotor, failed)); },
          py::arg("rotor"), py::arg("failed") = true,
          "Fail (or restore) a rotor from now on: the allocator redistributes over the others")
      .def(
          "set_sensor_fault",
          [](MissionLoop& ml, double velocity_noise_std_mps, double gyro_noise_std_radps, py::handle velocity_bias_mps,
             py::handle gyro_bias_radps) {
            const Vec3 bv = velocity_bias_mps.is_none() ? Vec3(Vec3::Zero()) : to_vec3(velocity_bias_mps, "velocity_bias_mps");
            const Vec3 bg = gyro_bias_radps.is_none() ? Vec3(Vec3::Zero()) : to_vec3(gyro_bias_radps, "gyro_bias_radps");
            check(ml.loop.set_sensor_fault(velocity_noise_std_mps, gyro_noise_std_radps, bv, bg));
          },
          py::arg("velocity_noise_std_mps") = 0.0, py::arg("gyro_noise_std_radps") = 0.0,
          py::arg("velocity_bias_mps") = py::none(), py::arg("gyro_bias_radps") = py::none(),
          "Measurement noise (std per step) and constant bias on velocity and body rates from now on")
      .def(
          "set_estimator_dropout", [](MissionLoop& ml, bool dropout) { ml.loop.set_estimator_dropout(dropout); },
          py::arg("dropout") = true, "Hold the disturbance estimate (no estimator updates) from now on, or resume")
      .def_property_readonly("time_s", [](const MissionLoop& ml) { return ml.loop.time_s(); })
      .def_property_readonly("log_full", &MissionLoop::log_full)
      .def_property_readonly(
          "failed_rotors",
          [](const MissionLoop& ml) {
            py::list out;
            for (int i = 0; i < kMaxRotors; ++i)
              if (ml.loop.rotor_failed(i)) out.append(i);
            return out;
          },
          "Indices of the rotors the allocator has flagged failed (the mission's failure detection)")
      .def_property_readonly("state",
                             [](const MissionLoop& ml) {
                               const MultirotorState& x = ml.loop.state();
                               py::dict d;
                               d["time_s"] = x.time_s;
                               d["position"] = Vec3(x.position_m);
                               d["velocity"] = Vec3(x.velocity_mps);
                               d["acceleration"] = Vec3(ml.loop.outputs().acceleration_mps2);
                               d["euler"] = x.euler();
                               d["tilt_rad"] = tilt_angle(x.world_R_body());
                               d["on_ground"] = x.on_ground;
                               d["touchdowns"] = x.touchdowns;
                               d["first_touchdown_time_s"] = x.first_touchdown_time_s;
                               d["impact_speed_mps"] = x.impact_speed_mps;
                               return d;
                             })
      .def_property_readonly(
          "estimate", [](const MissionLoop& ml) { return ml.loop.estimate().disturbance; },
          "The estimator's latest DisturbanceEstimate (what the planner takes)")
      .def_property_readonly(
          "weight_error_ratio", [](const MissionLoop& ml) { return ml.loop.estimate().weight_error_ratio; },
          "The estimator's weight error m_model / m_true - 1 (docs/power.md, section 6)")
      .def_property_readonly("metrics",
                             [](const MissionLoop& ml) {
                               const ClosedLoopMetrics met = ml.loop.metrics();
                               py::dict d;
                               add_tracking_metrics(met, d);
                               d["final_time_s"] = met.final_time_s;
                               return d;
                             })
      .def(
          "log",
          [](const MissionLoop& ml) { return closed_loop_log_dict(ml.log); },
          "The logged time series (numpy arrays, one row per logged step)");
}

}  // namespace urbanflight::bindings
