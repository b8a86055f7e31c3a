// Minimal benchmark harness: repeat a body, time batches with steady_clock,
// report the median per-call time as one JSON line (collected by benchmarks/run.py).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <vector>

namespace urbanflight::bench {

// Calls body() `batch` times per sample, `samples` samples; returns the median ns per call.
template <class F>
double median_ns(F&& body, int batch, int samples = 31) {
  std::vector<double> per_call;
  per_call.reserve(samples);
  for (int w = 0; w < batch; ++w) body();  // warm-up
  for (int s = 0; s < samples; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < batch; ++i) body();
    const auto t1 = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / batch);
  }
  std::nth_element(per_call.begin(), per_call.begin() + samples / 2, per_call.end());
  return per_call[samples / 2];
}

// Median and 99th percentile of a set of per-call times (nearest-rank percentile).
struct Stats {
  double median_ns = 0.0;
  double p99_ns = 0.0;
};

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

inline Stats stats_of(const std::vector<double>& v) { return {percentile(v, 0.5), percentile(v, 0.99)}; }

// Median wall time in ns of f() over reps calls, after one warm-up call.
template <class F>
double median_of(F&& f, int reps) {
  std::vector<double> t;
  f();  // warm-up
  for (int r = 0; r < reps; ++r) {
    const auto a = std::chrono::steady_clock::now();
    f();
    const auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(b - a).count());
  }
  return percentile(t, 0.5);
}

// Like median_ns, but returns the median and p99 over the samples (each sample is the
// mean of `batch` calls, so p99 is the spread between batches, not of single calls).
template <class F>
Stats sample_ns(F&& body, int batch, int samples = 101) {
  std::vector<double> per_call;
  per_call.reserve(static_cast<size_t>(samples));
  for (int w = 0; w < batch; ++w) body();  // warm-up
  for (int s = 0; s < samples; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < batch; ++i) body();
    const auto t1 = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / batch);
  }
  return stats_of(per_call);
}

// One JSON row with median, p99, goal (<= 0: none) and an optional peer measured in the
// same run (peer_name empty: none); ratio = peer / ours for speed rows.
inline void report_row(const char* name, const Stats& ours, double goal_ns, const char* note,
                       const char* peer_name = "", const Stats& peer = Stats{}) {
  std::printf("{\"name\": \"%s\", \"median_ns\": %.2f, \"p99_ns\": %.2f", name, ours.median_ns, ours.p99_ns);
  if (goal_ns > 0.0) std::printf(", \"goal_ns\": %.2f", goal_ns);
  if (peer_name[0] != '\0')
    std::printf(", \"peer\": \"%s\", \"peer_ns\": %.2f, \"peer_p99_ns\": %.2f, \"ratio\": %.4f", peer_name,
                peer.median_ns, peer.p99_ns, ours.median_ns > 0.0 ? peer.median_ns / ours.median_ns : 0.0);
  std::printf(", \"note\": \"%s\"}\n", note);
  std::fflush(stdout);
}

inline void report(const char* name, double median_ns_value, double goal_ns, const char* note = "") {
  std::printf("{\"name\": \"%s\", \"median_ns\": %.2f, \"goal_ns\": %.2f, \"note\": \"%s\"}\n", name,
              median_ns_value, goal_ns, note);
}

// A row without a goal (shown as a reference value).
inline void report_reference(const char* name, double median_ns_value, const char* note = "") {
  std::printf("{\"name\": \"%s\", \"median_ns\": %.2f, \"note\": \"%s\"}\n", name, median_ns_value, note);
}

// Keeps the optimiser from discarding a value.
template <class T>
inline void do_not_optimize(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}

}  // namespace urbanflight::bench
