// Mission bindings: the stateful closed loop the Python mission drives, following
// the planner's C++ trajectory directly (PlannedReference), with one log buffer
// sized up front for the whole mission. The GIL is released while it flies.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "closed_loop_log.hpp"
#include "common.hpp"
#include "object_lock.hpp"
#include "trajectory_holder.hpp"
#include "urbanflight/control/control_mode.hpp"
#include "urbanflight/control/reference.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/sim/planned_reference.hpp"

namespace urbanflight::bindings {
namespace {

// The mission loop's log is the binding's own (no C++ struct holds it): one sample per 10 steps
// (100 Hz at the 1 kHz loop step) and room for 600 s of flight unless asked otherwise.
constexpr int kMissionLogEvery = 10;
constexpr double kMissionLogCapacityS = 600.0;

// ClosedLoop + its log + the objects it points to (kept alive here).
struct MissionLoop : Lockable {
  ClosedLoop loop;
  LockSet locks;  // this loop's mutex + those of its stateful wind fields
  ClosedLoopLog log;
  py::object wind;  // keeps the wind field alive
  std::unique_ptr<ReferenceTrajectory> reference;
  double dt_s = 0.001;
  int log_every = 1;
  int capacity = 0;
  bool log_full() const { return log.samples >= capacity; }
};

// Runs f() with the GIL released and the loop's locks held.
template <class F>
auto locked(MissionLoop& ml, F&& f) {
  py::gil_scoped_release release;
  ScopedLocks held(ml.locks);
  return f();
}

}  // namespace

void init_mission(py::module_& m) {
  auto mi = m.def_submodule("mission", "Closed loop for the urban mission (docs/mission.md)");

  py::class_<MissionLoop>(mi, "ClosedLoop",
                          "Vehicle + estimator + tracking controller + allocation at 1 kHz, keeping its "
                          "state across references (replanning).\n\nThread safety: safe to share across "
                          "threads; flying calls take the loop's own lock (and its Dryden wind's), so "
                          "concurrent calls serialise. Read properties between flying calls.")
      .def(py::init([](py::handle vehicle_obj, py::object wind, py::handle controller_obj,
                       py::handle gain_obj, py::handle seed_obj, py::handle dt_obj, py::handle log_every_obj,
                       py::handle capacity_obj, py::object truth_vehicle) {
             const VehicleParams& vehicle =
                 to_ref<VehicleParams>(vehicle_obj, "vehicle", "an urbanflight.VehicleParams");
             const std::string controller = to_str(controller_obj, "controller", "'adaptive' or 'baseline'");
             const double baseline_gain_scale = to_double(gain_obj, "baseline_gain_scale");
             const std::uint64_t seed = to_seed(seed_obj, "seed");
             const double dt_s = to_double(dt_obj, "dt_s");
             const int log_every = static_cast<int>(to_int(log_every_obj, "log_every", 1, 1000000));
             const double capacity_s = to_double(capacity_obj, "capacity_s");
             // The log buffer is the binding's own: its bound is checked here, the rest by
             // tracking_params_for and ClosedLoop::configure.
             if (!std::isfinite(capacity_s) || capacity_s <= 0.0 || capacity_s > 7200.0)
               raise_invalid("capacity_s = " + std::to_string(capacity_s) + ": must be in (0, 7200] s");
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
             check(tracking_params_for(vehicle, controller.c_str(), baseline_gain_scale, &cfg.controller));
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
             cfg.seed = seed;
             cfg.log_every = log_every;
             ml->locks.add(ml.get());
             ml->locks.add_wind(w);
             check(locked(*ml, [&] { return ml->loop.configure(cfg, w); }));
             ml->wind = std::move(wind);
             ml->dt_s = dt_s;
             ml->log_every = log_every;
             ml->capacity = static_cast<int>(std::ceil(capacity_s / (dt_s * log_every))) + 2;
             ml->log.reserve(ml->capacity, vehicle.rotor_count);
             return ml;
           }),
           py::arg("vehicle"), py::arg("wind") = py::none(), py::arg("controller") = "adaptive",
           py::arg("baseline_gain_scale") = 1.0, py::arg("seed") = ClosedLoopConfig{}.seed,
           py::arg("dt_s") = ClosedLoopConfig{}.dt_s, py::arg("log_every") = kMissionLogEvery,
           py::arg("capacity_s") = kMissionLogCapacityS, py::arg("truth_vehicle") = py::none())
      .def(
          "reset",
          [](MissionLoop& ml, py::handle position, py::handle velocity, py::handle yaw_obj) {
            const double yaw_rad = to_double(yaw_obj, "yaw_rad");  // ClosedLoop::reset checks it
            const Vec3 p = to_vec3(position, "position"), v = to_vec3(velocity, "velocity");
            check(locked(ml, [&] {
              const Status st = ml.loop.reset(p, v, yaw_rad);
              ml.log.samples = 0;
              return st;
            }));
          },
          py::arg("position"), py::arg("velocity"), py::arg("yaw_rad") = 0.0,
          "Place the vehicle (at t = 0) and reset estimator, controller and log")
      .def(
          "set_reference",
          [](MissionLoop& ml, py::handle trajectory_obj, py::handle t0_obj) {
            const PyTrajectory& trajectory = to_ref<PyTrajectory>(
                trajectory_obj, "trajectory", "an urbanflight planned trajectory (CoreTrajectory)");
            const double t0_s = to_double(t0_obj, "t0_s");
            if (!std::isfinite(t0_s)) raise_invalid("t0_s: must be finite");
            auto ref = std::make_unique<PlannedReference>();
            check(ref->assign(trajectory.traj));
            locked(ml, [&] {
              ml.loop.set_reference(ref.get(), t0_s);
              ml.reference = std::move(ref);  // the old one is no longer referenced
            });
          },
          py::arg("trajectory"), py::arg("t0_s"),
          "Follow a planned trajectory (a CoreTrajectory) from now on; its t = 0 is loop time t0_s")
      .def(
          "hold",
          [](MissionLoop& ml, py::handle position, py::handle yaw_obj) {
            const double yaw_rad = to_double(yaw_obj, "yaw_rad");
            if (!std::isfinite(yaw_rad)) raise_invalid("yaw_rad: must be finite");
            auto ref = std::make_unique<HoverReference>(to_vec3(position, "position"), yaw_rad, 0.0);
            locked(ml, [&] {
              ml.loop.set_reference(ref.get(), ml.loop.time_s());
              ml.reference = std::move(ref);
            });
          },
          py::arg("position"), py::arg("yaw_rad"), "Hover at a point with a yaw from now on")
      .def(
          "set_tabulated_reference",
          [](MissionLoop& ml, py::handle t0_obj, py::handle dt_obj,
             py::array_t<double, py::array::c_style | py::array::forcecast> position,
             py::array_t<double, py::array::c_style | py::array::forcecast> velocity,
             py::array_t<double, py::array::c_style | py::array::forcecast> acceleration,
             py::array_t<double, py::array::c_style | py::array::forcecast> jerk,
             py::array_t<double, py::array::c_style | py::array::forcecast> yaw,
             py::array_t<double, py::array::c_style | py::array::forcecast> yaw_rate) {
            const double t0_s = to_double(t0_obj, "t0_s");
            if (!std::isfinite(t0_s)) raise_invalid("t0_s: must be finite");
            const double dt_s = to_double(dt_obj, "dt_s");  // TabulatedReference::assign checks it
            const py::ssize_t n = yaw.size();
            if (n < 1 || n > 10000000) raise_invalid("yaw: must have 1 to 10000000 samples");
            for (auto* a : {&position, &velocity, &acceleration, &jerk})
              if (a->size() != 3 * n) raise_invalid("reference arrays: must be (N, 3) with N = len(yaw)");
            if (yaw_rate.size() != n) raise_invalid("yaw_rate: must have N = len(yaw) entries");
            auto ref = std::make_unique<TabulatedReference>();
            check(ref->assign(dt_s, static_cast<int>(n), position.data(), velocity.data(),
                              acceleration.data(), jerk.data(), yaw.data(), yaw_rate.data()));
            locked(ml, [&] {
              ml.loop.set_reference(ref.get(), t0_s);
              ml.reference = std::move(ref);
            });
          },
          py::arg("t0_s"), py::arg("dt_s"), py::arg("position"), py::arg("velocity"), py::arg("acceleration"),
          py::arg("jerk"), py::arg("yaw"), py::arg("yaw_rate"),
          "Follow a tabulated reference (samples every dt_s, linear interpolation; N x 3 position, "
          "velocity, acceleration, jerk, N yaw and yaw rate) from now on; its t = 0 is loop time t0_s "
          "(the mission's downwind flight, mission/downwind.py)")
      .def(
          "run_until",
          [](MissionLoop& ml, py::handle t_end_obj) {
            const double t_end_s = to_double(t_end_obj, "t_end_s");
            check(locked(ml, [&] { return ml.loop.run_until(t_end_s, &ml.log); }));
          },
          py::arg("t_end_s"), "Fly until loop time t_end_s (logging every log_every steps)")
      .def(
          "finish", [](MissionLoop& ml) { check(locked(ml, [&] { return ml.loop.finish(&ml.log); })); },
          "Log the final state (one control evaluation, no step)")
      .def(
          "set_rotor_failed",
          [](MissionLoop& ml, py::handle rotor_obj, py::handle failed_obj) {
            const int rotor = static_cast<int>(to_int(rotor_obj, "rotor", 0, kMaxRotors - 1));
            const bool failed = to_bool(failed_obj, "failed");
            check(locked(ml, [&] { return ml.loop.set_rotor_failed(rotor, failed); }));
          },
          py::arg("rotor"), py::arg("failed") = true,
          "Fail (or restore) a rotor from now on: the allocator redistributes over the others")
      .def(
          "set_sensor_fault",
          [](MissionLoop& ml, py::handle vn_obj, py::handle gn_obj, py::handle velocity_bias_mps,
             py::handle gyro_bias_radps) {
            const double velocity_noise_std_mps = to_double(vn_obj, "velocity_noise_std_mps");
            const double gyro_noise_std_radps = to_double(gn_obj, "gyro_noise_std_radps");
            const Vec3 bv = velocity_bias_mps.is_none() ? Vec3(Vec3::Zero())
                                                        : to_vec3(velocity_bias_mps, "velocity_bias_mps");
            const Vec3 bg =
                gyro_bias_radps.is_none() ? Vec3(Vec3::Zero()) : to_vec3(gyro_bias_radps, "gyro_bias_radps");
            check(locked(ml, [&] {
              return ml.loop.set_sensor_fault(velocity_noise_std_mps, gyro_noise_std_radps, bv, bg);
            }));
          },
          py::arg("velocity_noise_std_mps") = ClosedLoopConfig{}.velocity_noise_std_mps,
          py::arg("gyro_noise_std_radps") = ClosedLoopConfig{}.gyro_noise_std_radps,
          py::arg("velocity_bias_mps") = py::none(), py::arg("gyro_bias_radps") = py::none(),
          "Measurement noise (std per step) and constant bias on velocity and body rates from now on")
      .def(
          "set_estimator_dropout",
          [](MissionLoop& ml, py::handle dropout_obj) {
            const bool dropout = to_bool(dropout_obj, "dropout");
            locked(ml, [&] { ml.loop.set_estimator_dropout(dropout); });
          },
          py::arg("dropout") = true,
          "Hold the disturbance estimate (no estimator updates) from now on, or resume")
      .def_property_readonly("time_s",
                             [](MissionLoop& ml) { return locked(ml, [&] { return ml.loop.time_s(); }); })
      .def_property_readonly("log_full",
                             [](MissionLoop& ml) {
                               ScopedLocks held(ml.locks);  // no flying call waits for the GIL
                               return ml.log_full();
                             })
      .def_property_readonly(
          "failed_rotors",
          [](MissionLoop& ml) {
            ScopedLocks held(ml.locks);
            py::list out;
            for (int i = 0; i < kMaxRotors; ++i)
              if (ml.loop.rotor_failed(i)) out.append(i);
            return out;
          },
          "Indices of the rotors the allocator has flagged failed (the mission's failure detection)")
      .def_property_readonly("state",
                             [](MissionLoop& ml) {
                               ScopedLocks held(ml.locks);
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
          "estimate",
          [](MissionLoop& ml) {
            ScopedLocks held(ml.locks);
            return ml.loop.estimate().disturbance;
          },
          "The estimator's latest DisturbanceEstimate (what the planner takes)")
      .def_property_readonly(
          "weight_error_ratio", [](const MissionLoop& ml) { return ml.loop.estimate().weight_error_ratio; },
          "The estimator's weight error m_model / m_true - 1 (docs/power.md, section 6)")
      .def_property_readonly("metrics",
                             [](MissionLoop& ml) {
                               ScopedLocks held(ml.locks);
                               const ClosedLoopMetrics met = ml.loop.metrics();
                               py::dict d;
                               add_tracking_metrics(met, d);
                               d["final_time_s"] = met.final_time_s;
                               return d;
                             })
      .def(
          "log",
          [](MissionLoop& ml) {
            ScopedLocks held(ml.locks);
            return closed_loop_log_dict(ml.log);
          },
          "The logged time series (numpy arrays, one row per logged step)");
}

}  // namespace urbanflight::bindings
