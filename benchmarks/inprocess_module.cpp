// Benchmark-only pybind11 module (not installed, not part of the library):
//   _bench_inprocess.plan_ns(waypoints: (N, 3) float64, reps) -> list[float]
// Times, with std::chrono inside the calling Python process, the C++ work that
// urbanflight.plan(waypoints) does (bindings/planning.cpp): configure a reused Planner
// with the S1000 limits and default options, and Planner::plan from rest at the first
// waypoint facing the first leg, no disturbance, no obstacles. Returns reps per-call ns.
// benchmarks/bench_python_overhead.py subtracts it from the Python call's time measured
// in the same process, interleaved. Not thread-safe (one static planner).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace py = pybind11;
using namespace urbanflight;
using namespace urbanflight;

namespace {

std::vector<double> plan_ns(py::array_t<double, py::array::c_style | py::array::forcecast> w, int reps) {
  if (w.ndim() != 2 || w.shape(1) != 3 || w.shape(0) < 2)
    throw std::invalid_argument("waypoints: need N x 3, N >= 2");
  std::vector<Vec3> pts(static_cast<size_t>(w.shape(0)));
  auto W = w.unchecked<2>();
  for (py::ssize_t i = 0; i < w.shape(0); ++i) pts[static_cast<size_t>(i)] = Vec3(W(i, 0), W(i, 1), W(i, 2));
  const Vec3 h = pts[1] - pts[0];
  const StartState st = StartState::at_rest(pts[0], std::atan2(h.y(), h.x()));
  static const PlannerLimits limits = PlannerLimits::from_vehicle(s1000());
  static const PlannerOptions options;
  static std::unique_ptr<Planner> planner = std::make_unique<Planner>();
  static std::unique_ptr<Trajectory> traj = std::make_unique<Trajectory>();
  const DisturbanceEstimate none;
  std::vector<double> out;
  out.reserve(static_cast<size_t>(reps));
  for (int r = 0; r < reps; ++r) {
    const auto a = std::chrono::steady_clock::now();
    planner->configure(limits, options);
    const Status s = planner->plan(pts.data(), static_cast<int>(pts.size()), st, none, nullptr, traj.get());
    const auto b = std::chrono::steady_clock::now();
    if (!s.is_ok()) throw std::runtime_error(s.message());
    out.push_back(std::chrono::duration<double, std::nano>(b - a).count());
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_bench_inprocess, m) {
  m.doc() = "benchmark-only: same-process C++ timing of urbanflight.plan()'s planner call";
  m.def("plan_ns", &plan_ns, py::arg("waypoints"), py::arg("reps"));
}
