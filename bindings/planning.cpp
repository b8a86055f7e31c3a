// Python bindings of the trajectory planner (thin: no algorithm here).
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/sim/occupancy_obstacles.hpp"
#include "trajectory_holder.hpp"

namespace urbanflight::bindings {

using namespace urbanflight::planning;

namespace {

// Obstacle query backed by Python callables; it takes the GIL for each call and
// remembers the first Python exception so that plan() can re-raise it.
class PyObstacles final : public ObstacleQuery {
 public:
  PyObstacles(py::object triangle, py::object point)
      : triangle_(std::move(triangle)), point_(std::move(point)) {}
  bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept override {
    if (triangle_.is_none()) return true;
    return call(triangle_, {a, b, c});
  }
  bool point_free(const Vec3& p) const noexcept override {
    if (point_.is_none()) return true;
    return call(point_, {p});
  }
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }

 private:
  bool call(const py::object& f, std::initializer_list<Vec3> args) const noexcept {
    py::gil_scoped_acquire gil;
    try {
      py::tuple t(args.size());
      size_t i = 0;
      for (const Vec3& v : args) t[i++] = py::array_t<double>(3, v.data());
      return py::bool_(f(*t));
    } catch (std::exception& e) {
      if (!failed_) error_ = e.what();
      failed_ = true;
      return false;
    }
  }
  py::object triangle_, point_;
  mutable bool failed_ = false;
  mutable std::string error_;
};

PyTrajectory compact(const Trajectory& t) {
  PyTrajectory p;
  p.segments.assign(&t.segment(0), &t.segment(0) + t.segment_count());
  for (int i = 0; i < t.passed_count(); ++i) p.passed.push_back(t.passed(i));
  for (int i = 0; i < t.skipped_count(); ++i) p.skipped.push_back(t.skipped(i));
  p.disturbance = t.disturbance();
  p.duration = t.duration();
  return p;
}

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
  for (const PassedWaypoint& w : skipped ? tr.skipped : tr.passed) {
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
  py::class_<PlannerLimits>(pl, "PlannerLimits", "Planner limits (units in the names)")
      .def(py::init<>())
      .def_static("from_vehicle", &PlannerLimits::from_vehicle, py::arg("vehicle"))
      .def_readwrite("min_thrust_mps2", &PlannerLimits::min_thrust_mps2)
      .def_readwrite("max_thrust_mps2", &PlannerLimits::max_thrust_mps2)
      .def_readwrite("max_tilt_rad", &PlannerLimits::max_tilt_rad)
      .def_readwrite("max_body_rate_radps", &PlannerLimits::max_body_rate_radps)
      .def_readwrite("max_roll_accel_radps2", &PlannerLimits::max_roll_accel_radps2)
      .def_readwrite("max_yaw_rate_radps", &PlannerLimits::max_yaw_rate_radps)
      .def_readwrite("max_yaw_accel_radps2", &PlannerLimits::max_yaw_accel_radps2)
      .def_readwrite("max_speed_mps", &PlannerLimits::max_speed_mps)
      .def_readwrite("max_accel_mps2", &PlannerLimits::max_accel_mps2)
      .def_readwrite("max_jerk_mps3", &PlannerLimits::max_jerk_mps3)
      .def("validate", [](const PlannerLimits& l) { check(l.validate()); });

  py::class_<PlannerOptions>(pl, "PlannerOptions", "Planner tuning (margins, thresholds)")
      .def(py::init<>())
      .def_readwrite("limit_margin", &PlannerOptions::limit_margin)
      .def_readwrite("time_tolerance", &PlannerOptions::time_tolerance)
      .def_readwrite("max_turn_angle_rad", &PlannerOptions::max_turn_angle_rad)
      .def_readwrite("vertical_cone_rad", &PlannerOptions::vertical_cone_rad)
      .def_readwrite("corner_fraction", &PlannerOptions::corner_fraction)
      .def_readwrite("use_scurve", &PlannerOptions::use_scurve);

  py::class_<StartState>(pl, "StartState", "Start state (ENU); may be moving and off-track")
      .def(py::init<>())
      .def_readwrite("position_m", &StartState::position_m)
      .def_readwrite("velocity_mps", &StartState::velocity_mps)
      .def_readwrite("acceleration_mps2", &StartState::acceleration_mps2)
      .def_readwrite("yaw_rad", &StartState::yaw_rad);

  py::class_<PyTrajectory>(pl, "CoreTrajectory", "Planned trajectory (C++ storage)")
      .def_readonly("duration", &PyTrajectory::duration)
      .def_property_readonly("segments",
                             [](const PyTrajectory& t) {
                               py::list out;
                               for (const Segment& s : t.segments) {
                                 py::dict d;
                                 d["kind"] = to_string(s.kind);
                                 d["t0"] = s.t0_s;
                                 d["t1"] = s.t1_s;
                                 d["start"] = Vec3(s.start_m);
                                 d["end"] = Vec3(s.end_m);
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("waypoints", [](const PyTrajectory& t) { return waypoints_list(t, false); })
      .def_property_readonly("skipped", [](const PyTrajectory& t) { return waypoints_list(t, true); })
      .def("sample", [](const PyTrajectory& tr, const py::handle& times) {
        py::array_t<double, py::array::c_style | py::array::forcecast> a =
            py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(times);
        if (!a) raise_invalid("t: must be a float or an array of floats");
        std::vector<double> t(a.data(), a.data() + a.size());
        for (double x : t)
          if (!std::isfinite(x)) raise_invalid("t: must be finite");
        return samples_to_dict(tr, t);
      });

  pl.def(
      "plan",
      [](const py::handle& waypoints, const PlannerLimits& limits, const PlannerOptions& options,
         const py::object& start, const DisturbanceEstimate& disturbance, py::object triangle_free,
         py::object point_free, const py::object& occupancy) {
        bool single = false;
        py::array_t<double> w = to_points(waypoints, "waypoints", &single);
        if (single || w.shape(0) < 2)
          raise_invalid("waypoints.count = " + std::to_string(single ? 1 : w.shape(0)) +
                        ": at least 2 waypoints (N x 3) are needed");
        std::vector<Vec3> pts(static_cast<size_t>(w.shape(0)));
        auto W = w.unchecked<2>();
        for (py::ssize_t i = 0; i < w.shape(0); ++i) pts[static_cast<size_t>(i)] = Vec3(W(i, 0), W(i, 1), W(i, 2));
        StartState st;
        if (start.is_none()) {
          st.position_m = pts[0];
          const Vec3 h = pts[1] - pts[0];
          st.yaw_rad = (std::abs(h.x()) + std::abs(h.y()) > 1e-9) ? std::atan2(h.y(), h.x()) : 0.0;
          if (!all_finite(st.position_m) || !std::isfinite(st.yaw_rad)) st.yaw_rad = 0.0;
        } else {
          st = start.cast<StartState>();
        }
        thread_local std::unique_ptr<Trajectory> scratch = std::make_unique<Trajectory>();
        Trajectory* traj = scratch.get();
        thread_local std::unique_ptr<Planner> planner_store = std::make_unique<Planner>();
        Planner& planner = *planner_store;
        planner.configure(limits, options);
        Status s;
        if (!occupancy.is_none()) {
          const OccupancyMap* map = nullptr;
          try {
            map = occupancy.cast<const OccupancyMap*>();
          } catch (const py::cast_error&) {
            raise_invalid("occupancy: must be an urbanflight.OccupancyMap or None");
          }
          const OccupancyObstacles obs(map);
          py::gil_scoped_release release;
          s = planner.plan(pts.data(), static_cast<int>(pts.size()), st, disturbance, &obs, traj);
        } else if (triangle_free.is_none() && point_free.is_none()) {
          py::gil_scoped_release release;
          s = planner.plan(pts.data(), static_cast<int>(pts.size()), st, disturbance, nullptr, traj);
        } else {
          PyObstacles obs(std::move(triangle_free), std::move(point_free));
          {
            py::gil_scoped_release release;
            s = planner.plan(pts.data(), static_cast<int>(pts.size()), st, disturbance, &obs, traj);
          }
          if (obs.failed()) raise_invalid("obstacles: the query raised: " + obs.error());
        }
        check(s);
        return compact(*traj);
      },
      py::arg("waypoints"), py::arg("limits"), py::arg("options"), py::arg("start"),
      py::arg("disturbance"), py::arg("triangle_free") = py::none(), py::arg("point_free") = py::none(),
      py::arg("occupancy") = py::none(),
      "Plan through waypoints (N x 3, ENU); raises InvalidInputError / InfeasibleError");
}

}  // namespace urbanflight::bindings
