// Python bindings of the trajectory planner (thin: no algorithm here).
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/planning/drag_model.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/sim/occupancy_obstacles.hpp"
#include "trajectory_holder.hpp"

namespace urbanflight::bindings {

using namespace urbanflight;

namespace {

// Obstacle query backed by Python callables; it takes the GIL for each call and
// keeps the first Python exception so that plan() can re-raise it. After a failure the
// callables are not called again (every query answers "blocked"). With both
// segment_free(a, b) and box_free(lo, hi) given, the planner proves the whole
// trajectory clear with them (the swept tests of ObstacleQuery); their contracts are
// the same as OccupancyMap's: segment_free exact, box_free conservative.
class PyObstacles final : public ObstacleQuery {
 public:
  PyObstacles(py::object triangle, py::object point, py::object segment, py::object box)
      : triangle_(std::move(triangle)),
        point_(std::move(point)),
        segment_(std::move(segment)),
        box_(std::move(box)) {}
  bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept override {
    if (triangle_.is_none()) return true;
    return call(triangle_, {a, b, c});
  }
  bool point_free(const Vec3& p) const noexcept override {
    if (point_.is_none()) return true;
    return call(point_, {p});
  }
  bool supports_swept() const noexcept override { return !segment_.is_none() && !box_.is_none(); }
  bool swept_segment_free(const Vec3& a, const Vec3& b, Vec3* obstacle_m) const noexcept override {
    const bool free = call(segment_, {a, b});
    if (!free && obstacle_m != nullptr) *obstacle_m = 0.5 * (a + b);  // the query names no point
    return free;
  }
  bool box_free(const Vec3& lo, const Vec3& hi, Vec3* obstacle_m) const noexcept override {
    const bool free = call(box_, {lo, hi});
    if (!free && obstacle_m != nullptr) *obstacle_m = 0.5 * (lo + hi);
    return free;
  }
  // Re-raises what a callable raised: a BaseException that is not an Exception
  // (KeyboardInterrupt, SystemExit) as itself, anything else as InvalidInputError.
  void rethrow() const {
    if (!failed_) return;
    if (error_) {
      if (!error_->matches(PyExc_Exception)) {
        error_->restore();
        throw py::error_already_set();
      }
      std::string what;
      try {
        what = py::str(error_->type().attr("__name__")).cast<std::string>() + ": " +
               py::str(error_->value()).cast<std::string>();
      } catch (const py::error_already_set&) {
        what = "an exception";
      }
      for (char& ch : what)
        if (ch == '\n') ch = ' ';
      raise_invalid_from("obstacles: the query raised " + what, error_->value());
    }
    raise_invalid(message_);
  }

 private:
  bool call(const py::object& f, std::initializer_list<Vec3> args) const noexcept {
    py::gil_scoped_acquire gil;
    if (failed_) return false;
    try {
      py::tuple t(args.size());
      size_t i = 0;
      for (const Vec3& v : args) t[i++] = py::array_t<double>(3, v.data());
      py::object r = f(*t);
      if (!PyBool_Check(r.ptr()) && Py_TYPE(r.ptr()) != nullptr &&
          std::string(Py_TYPE(r.ptr())->tp_name).rfind("numpy.bool", 0) != 0) {
        message_ = "obstacles: a query must return a bool, returned " + short_repr(r);
        failed_ = true;
        return false;
      }
      return PyObject_IsTrue(r.ptr()) == 1;
    } catch (py::error_already_set& e) {
      error_ = std::make_unique<py::error_already_set>(std::move(e));
      failed_ = true;
      return false;
    } catch (std::exception& e) {
      message_ = std::string("obstacles: the query raised: ") + e.what();
      failed_ = true;
      return false;
    }
  }
  py::object triangle_, point_, segment_, box_;
  mutable bool failed_ = false;
  mutable std::unique_ptr<py::error_already_set> error_;
  mutable std::string message_;
};

// Per-thread planner and scratch trajectory, and a guard against re-entrant use: an
// obstacle callback that calls plan() on the same thread would overwrite the storage the
// outer call is planning in, so the inner call is refused.
struct PlannerSlot {
  std::unique_ptr<Planner> planner = std::make_unique<Planner>();
  std::unique_ptr<Trajectory> scratch = std::make_unique<Trajectory>();
  std::vector<Vec3> points;  // the waypoints of the call, reused (no allocation per call)
  bool busy = false;
};

class SlotGuard {
 public:
  explicit SlotGuard(PlannerSlot& s) : slot_(s) {
    if (slot_.busy)
      raise_invalid(
          "plan: called from inside an obstacle callback of another plan() on the same "
          "thread; re-entrant planning is not supported (plan the inner route before or "
          "after, or in another thread)");
    slot_.busy = true;
  }
  ~SlotGuard() { slot_.busy = false; }
  SlotGuard(const SlotGuard&) = delete;
  SlotGuard& operator=(const SlotGuard&) = delete;

 private:
  PlannerSlot& slot_;
};

PyTrajectory compact(const Trajectory& t) { return PyTrajectory(t.compact()); }

py::dict samples_to_dict(const PyTrajectory& tr, const std::vector<double>& t) {
  const py::ssize_t n = static_cast<py::ssize_t>(t.size());
  py::array_t<double> pos({n, py::ssize_t(3)}), vel({n, py::ssize_t(3)}), acc({n, py::ssize_t(3)}),
      jerk({n, py::ssize_t(3)}), eul({n, py::ssize_t(3)}), rate({n, py::ssize_t(3)}),
      arate({n, py::ssize_t(3)}), quat({n, py::ssize_t(4)});
  py::array_t<double> thrust(n);
  py::array_t<int> seg(n);
  {
    auto P = pos.mutable_unchecked<2>(), V = vel.mutable_unchecked<2>(), A = acc.mutable_unchecked<2>(),
         J = jerk.mutable_unchecked<2>(), E = eul.mutable_unchecked<2>(), W = rate.mutable_unchecked<2>(),
         WA = arate.mutable_unchecked<2>(), Q = quat.mutable_unchecked<2>();
    auto F = thrust.mutable_unchecked<1>();
    auto S = seg.mutable_unchecked<1>();
    py::gil_scoped_release release;
    TrajectorySample s;
    for (py::ssize_t i = 0; i < n; ++i) {
      tr.sample(t[static_cast<size_t>(i)], &s);
      for (int k = 0; k < 3; ++k) {
        P(i, k) = s.position_m[k];
        V(i, k) = s.velocity_mps[k];
        A(i, k) = s.acceleration_mps2[k];
        J(i, k) = s.jerk_mps3[k];
        E(i, k) = s.euler_rad[k];
        W(i, k) = s.body_rate_radps[k];
        WA(i, k) = s.air_body_rate_radps[k];
      }
      Q(i, 0) = s.attitude.w();
      Q(i, 1) = s.attitude.x();
      Q(i, 2) = s.attitude.y();
      Q(i, 3) = s.attitude.z();
      F(i) = s.thrust_mps2;
      S(i) = s.segment_index;
    }
  }
  py::dict d;
  d["time"] = py::array_t<double>(n, t.data());
  d["position"] = pos;
  d["velocity"] = vel;
  d["acceleration"] = acc;
  d["jerk"] = jerk;
  d["euler"] = eul;
  d["body_rate"] = rate;
  d["air_body_rate"] = arate;
  d["quaternion"] = quat;
  d["thrust"] = thrust;
  d["segment"] = seg;
  return d;
}

py::list waypoints_list(const PyTrajectory& tr, bool skipped) {
  static const char* kinds[] = {"original", "turn_entry", "turn_exit", "start", "join"};
  py::list out;
  const Trajectory& t = tr.traj;
  const int n = skipped ? t.skipped_count() : t.passed_count();
  for (int i = 0; i < n; ++i) {
    const PassedWaypoint& w = skipped ? t.skipped(i) : t.passed(i);
    py::dict d;
    d["position"] = Vec3(w.position_m);
    d["time"] = w.time_s;
    d["source_index"] = w.source_index;
    d["kind"] = skipped ? "corner" : kinds[static_cast<int>(w.kind)];
    out.append(d);
  }
  return out;
}

}  // namespace

void init_planning(py::module_& m) {
  auto pl = m.def_submodule("planning", "Trajectory planner (docs/planner.md)");
  py::class_<PlannerLimits> limits_cls(pl, "PlannerLimits", "Planner limits (units in the names)");
  limits_cls.def(py::init<>())
      .def_static(
          "from_vehicle",
          [](py::handle vehicle, py::handle tilt_reserve, py::handle thrust_fraction,
             py::handle rate_fraction, py::handle max_speed) {
            const VehicleParams& v =
                to_ref<VehicleParams>(vehicle, "vehicle", "an urbanflight.VehicleParams");
            const Status s = v.validate();
            if (!s.is_ok()) raise_invalid(std::string("vehicle.") + s.message());
            TrackingMargins m;
            m.tilt_reserve_rad = to_double(tilt_reserve, "margins.tilt_reserve_rad");
            m.thrust_fraction = to_double(thrust_fraction, "margins.thrust_fraction");
            m.rate_fraction = to_double(rate_fraction, "margins.rate_fraction");
            m.max_speed_mps = to_double(max_speed, "margins.max_speed_mps");
            check(m.validate());
            const PlannerLimits l = PlannerLimits::from_vehicle(v, m);
            check(l.validate());
            return l;
          },
          py::arg("vehicle"), py::kw_only(), py::arg("tilt_reserve_rad") = TrackingMargins{}.tilt_reserve_rad,
          py::arg("thrust_fraction") = TrackingMargins{}.thrust_fraction,
          py::arg("rate_fraction") = TrackingMargins{}.rate_fraction,
          py::arg("max_speed_mps") = TrackingMargins{}.max_speed_mps,
          "Limits from a vehicle (validated first: InvalidInputError naming the field), less a reserve of\n"
          "control authority for the tracking controller (docs/planner.md, \"Defaults that track\"):\n"
          "max_tilt = vehicle tilt - tilt_reserve_rad, max_thrust = thrust_fraction x the rotors' total,\n"
          "body rate, roll acceleration, yaw rate and yaw acceleration x rate_fraction, speed cap\n"
          "max_speed_mps. tilt_reserve_rad=0, thrust_fraction=1, rate_fraction=1, max_speed_mps=15 give the\n"
          "vehicle's own limits.")
      .def("validate", [](const PlannerLimits& l) { check(l.validate()); })
      .def(
          "copy", [](const PlannerLimits& l) { return PlannerLimits(l); }, "A copy (every field)")
      .def("__copy__", [](const PlannerLimits& l) { return PlannerLimits(l); })
      .def(
          "__deepcopy__", [](const PlannerLimits& l, py::handle) { return PlannerLimits(l); },
          py::arg("memo"));
  def_double(limits_cls, "min_thrust_mps2", &PlannerLimits::min_thrust_mps2, "limits.min_thrust_mps2");
  def_double(limits_cls, "max_thrust_mps2", &PlannerLimits::max_thrust_mps2, "limits.max_thrust_mps2");
  def_double(limits_cls, "max_tilt_rad", &PlannerLimits::max_tilt_rad, "limits.max_tilt_rad");
  def_double(limits_cls, "max_body_rate_radps", &PlannerLimits::max_body_rate_radps,
             "limits.max_body_rate_radps");
  def_double(limits_cls, "max_roll_accel_radps2", &PlannerLimits::max_roll_accel_radps2,
             "limits.max_roll_accel_radps2");
  def_double(limits_cls, "max_yaw_rate_radps", &PlannerLimits::max_yaw_rate_radps,
             "limits.max_yaw_rate_radps");
  def_double(limits_cls, "max_yaw_accel_radps2", &PlannerLimits::max_yaw_accel_radps2,
             "limits.max_yaw_accel_radps2");
  def_double(limits_cls, "max_speed_mps", &PlannerLimits::max_speed_mps, "limits.max_speed_mps");
  def_double(limits_cls, "max_accel_mps2", &PlannerLimits::max_accel_mps2, "limits.max_accel_mps2");
  def_double(limits_cls, "max_jerk_mps3", &PlannerLimits::max_jerk_mps3, "limits.max_jerk_mps3");

  py::class_<PlannerOptions> options_cls(pl, "PlannerOptions", "Planner tuning (margins, thresholds)");
  options_cls.def(py::init<>());
  def_double(options_cls, "limit_margin", &PlannerOptions::limit_margin, "options.limit_margin");
  def_double(options_cls, "time_tolerance", &PlannerOptions::time_tolerance, "options.time_tolerance");
  def_double(options_cls, "max_turn_angle_rad", &PlannerOptions::max_turn_angle_rad,
             "options.max_turn_angle_rad");
  def_double(options_cls, "vertical_cone_rad", &PlannerOptions::vertical_cone_rad,
             "options.vertical_cone_rad");
  def_double(options_cls, "corner_fraction", &PlannerOptions::corner_fraction, "options.corner_fraction");
  options_cls.def_property(
      "use_scurve", [](const PlannerOptions& o) { return o.use_scurve; },
      [](PlannerOptions& o, py::handle v) { o.use_scurve = to_bool(v, "options.use_scurve"); });
  options_cls.def_property(
      "explain_bindings", [](const PlannerOptions& o) { return o.explain_bindings; },
      [](PlannerOptions& o, py::handle v) { o.explain_bindings = to_bool(v, "options.explain_bindings"); });

  py::class_<StartState> start_cls(pl, "StartState", "Start state (ENU); may be moving and off-track");
  start_cls.def(py::init<>());
  def_vec3(start_cls, "position_m", &StartState::position_m, "start.position_m");
  def_vec3(start_cls, "velocity_mps", &StartState::velocity_mps, "start.velocity_mps");
  def_vec3(start_cls, "acceleration_mps2", &StartState::acceleration_mps2, "start.acceleration_mps2");
  def_double(start_cls, "yaw_rad", &StartState::yaw_rad, "start.yaw_rad");
  start_cls.def_static(
      "facing",
      [](py::handle position, py::handle next) {
        return StartState::facing(to_vec3(position, "position"), to_vec3(next, "next"));
      },
      py::arg("position"), py::arg("next"),
      "At rest at position facing the horizontal direction to next (yaw 0 when next is straight "
      "above or below): the start plan() uses when none is given");

  py::class_<PyTrajectory>(pl, "CoreTrajectory", "Planned trajectory (C++ storage)")
      .def_property_readonly("duration", [](const PyTrajectory& t) { return t.traj.duration(); })
      .def_property_readonly("segments",
                             [](const PyTrajectory& t) {
                               py::list out;
                               for (int i = 0; i < t.traj.segment_count(); ++i) {
                                 const Segment& s = t.traj.segment(i);
                                 py::dict d;
                                 d["kind"] = to_string(s.kind);
                                 d["t0"] = s.t0_s;
                                 d["t1"] = s.t1_s;
                                 d["start"] = Vec3(s.start_m);
                                 d["end"] = Vec3(s.end_m);
                                 if (t.traj.diagnostics().bindings) {
                                   d["binding"] = to_string(s.binding);
                                   d["binding_use"] = s.binding_use;
                                 }
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("diagnostics",
                             [](const PyTrajectory& t) {
                               const PlannerDiagnostics& g = t.traj.diagnostics();
                               py::dict d;
                               d["attempts"] = g.attempts;
                               d["turn_retries"] = g.turn_retries;
                               d["leg_retries"] = g.leg_retries;
                               d["clearance_retries"] = g.clearance_retries;
                               d["corners_designed"] = g.corners_designed;
                               d["legs_solved"] = g.legs_solved;
                               d["compute_time_s"] = g.compute_time_s;
                               if (g.bindings) {
                                 py::list b;
                                 for (int i = 0; i < t.traj.segment_count(); ++i)
                                   b.append(to_string(t.traj.segment(i).binding));
                                 d["bindings"] = b;
                               } else {
                                 d["bindings"] = py::none();
                               }
                               return d;
                             })
      .def_property_readonly("waypoints", [](const PyTrajectory& t) { return waypoints_list(t, false); })
      .def_property_readonly("skipped", [](const PyTrajectory& t) { return waypoints_list(t, true); })
      .def("sample", [](const PyTrajectory& tr, const py::handle& times) {
        py::array_t<double, py::array::c_style | py::array::forcecast> a =
            py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(times);
        if (!a) raise_invalid("t: must be a float or an array of floats, got " + short_repr(times));
        constexpr py::ssize_t kMaxSamples = 4000000;  // docs/limits.md
        if (a.size() > kMaxSamples)
          raise_invalid("t: " + std::to_string(a.size()) + " sample times: at most " +
                        std::to_string(kMaxSamples) + " per call");
        std::vector<double> t(a.data(), a.data() + a.size());
        for (double x : t)
          if (!std::isfinite(x)) raise_invalid("t: must be finite");
        return samples_to_dict(tr, t);
      });

  pl.def(
      "with_drag_model",
      [](const DisturbanceEstimate& d, py::handle coeff, py::handle v, py::handle a, py::handle yaw) {
        DisturbanceEstimate out =
            with_drag_model(d, to_vec3(coeff, "drag_coeff_per_m"), to_vec3(v, "velocity_mps"),
                            to_vec3(a, "acceleration_mps2"), to_double(yaw, "yaw_rad"));
        check(out.validate());
        return out;
      },
      py::arg("disturbance"), py::arg("drag_coeff_per_m"), py::arg("velocity_mps"),
      py::arg("acceleration_mps2"), py::arg("yaw_rad"),
      "The disturbance with the drag model c = drag_coeff_per_m (c_D / m per body axis, 1/m) and its "
      "reference at the state it was estimated at (velocity, acceleration, yaw): the planner's drag "
      "there is the estimate's (docs/planner.md, \"Drag at the planned air velocity\")");

  pl.def(
      "plan",
      [](const py::handle& waypoints, const PlannerLimits& limits, const PlannerOptions& options,
         const py::object& start, const DisturbanceEstimate& disturbance, py::object triangle_free,
         py::object point_free, const py::object& occupancy, py::object segment_free, py::object box_free) {
        bool single = false;
        py::array_t<double> w = to_points(waypoints, "waypoints", &single);
        if (single || w.shape(0) < 2)
          raise_invalid("waypoints.count = " + std::to_string(single ? 1 : w.shape(0)) +
                        ": at least 2 waypoints (N x 3) are needed");
        thread_local PlannerSlot slot;
        const SlotGuard guard(slot);
        std::vector<Vec3>& pts = slot.points;
        pts.resize(static_cast<size_t>(w.shape(0)));
        auto W = w.unchecked<2>();
        for (py::ssize_t i = 0; i < w.shape(0); ++i)
          pts[static_cast<size_t>(i)] = Vec3(W(i, 0), W(i, 1), W(i, 2));
        StartState st;
        if (start.is_none()) {
          st = StartState::facing(pts[0], pts[1]);
        } else {
          st = start.cast<StartState>();
        }
        // Capacity for this route (the planner's real-time storage is sized at construction;
        // here, outside any real-time path, it grows with the longest route planned).
        const int n = static_cast<int>(pts.size());
        constexpr int kMaxPythonWaypoints = 1000000;  // docs/limits.md
        if (n > kMaxPythonWaypoints)
          raise_invalid("waypoints.count = " + std::to_string(n) + ": at most " +
                        std::to_string(kMaxPythonWaypoints) + " waypoints per plan()");
        if (n > slot.planner->max_waypoints()) slot.planner = std::make_unique<Planner>(limits, options, n);
        if (slot.scratch->segment_capacity() < 3 * n + 8 || slot.scratch->turn_capacity() < n + 2)
          slot.scratch = std::make_unique<Trajectory>(Trajectory::for_waypoints(n));
        Trajectory* traj = slot.scratch.get();
        Planner& planner = *slot.planner;
        planner.configure(limits, options);
        Status s;
        if (!occupancy.is_none()) {
          const OccupancyMap& map =
              to_ref<const OccupancyMap>(occupancy, "occupancy", "an urbanflight.OccupancyMap or None");
          const OccupancyObstacles obs(&map);
          py::gil_scoped_release release;
          s = planner.plan(pts.data(), static_cast<int>(pts.size()), st, disturbance, &obs, traj);
        } else if (triangle_free.is_none() && point_free.is_none() && segment_free.is_none() &&
                   box_free.is_none()) {
          py::gil_scoped_release release;
          s = planner.plan(pts.data(), static_cast<int>(pts.size()), st, disturbance, nullptr, traj);
        } else {
          const std::pair<const py::object*, const char*> fs[] = {{&triangle_free, "obstacles.triangle_free"},
                                                                  {&point_free, "obstacles.point_free"},
                                                                  {&segment_free, "obstacles.segment_free"},
                                                                  {&box_free, "obstacles.box_free"}};
          for (const auto& f : fs)
            if (!f.first->is_none() && !PyCallable_Check(f.first->ptr()))
              raise_invalid(std::string(f.second) + ": must be callable, got " + short_repr(*f.first));
          if (segment_free.is_none() != box_free.is_none())
            raise_invalid(std::string("obstacles: segment_free and box_free go together (the swept "
                                      "clearance needs both), got only ") +
                          (segment_free.is_none() ? "box_free" : "segment_free"));
          PyObstacles obs(std::move(triangle_free), std::move(point_free), std::move(segment_free),
                          std::move(box_free));
          {
            py::gil_scoped_release release;
            s = planner.plan(pts.data(), static_cast<int>(pts.size()), st, disturbance, &obs, traj);
          }
          obs.rethrow();
        }
        check(s);
        return compact(*traj);
      },
      py::arg("waypoints"), py::arg("limits"), py::arg("options"), py::arg("start"), py::arg("disturbance"),
      py::arg("triangle_free") = py::none(), py::arg("point_free") = py::none(),
      py::arg("occupancy") = py::none(), py::arg("segment_free") = py::none(),
      py::arg("box_free") = py::none(),
      "Plan through waypoints (N x 3, ENU); raises InvalidInputError / InfeasibleError");
}

}  // namespace urbanflight::bindings
