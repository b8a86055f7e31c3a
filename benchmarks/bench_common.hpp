// Minimal benchmark harness: repeat a body, time batches with steady_clock,
// report the median per-call time as one JSON line (collected by benchmarks/run.py).
#pragma once

#include <algorithm>
#include <chrono>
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

inline void report(const char* name, double median_ns_value, double goal_ns, const char* note = "") {
  std::printf("{\"name\": \"%s\", \"median_ns\": %.2f, \"goal_ns\": %.2f, \"note\": \"%s\"}\n", name,
              median_ns_value, goal_ns, note);
}

// A row without a goal (shown as a reference value).
inline void report_reference(const char* name, double median_ns_value, const char* note = "") {
  std::printf("{\"name\": \"%s\", \"median_ns\": %.2f, \"note\": \"%s\"}\n", name, median_ns_value,
              note);
}

// Keeps the optimiser from discarding a value.
template <class T>
inline void do_not_optimize(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}

}  // namespace urbanflight::bench
