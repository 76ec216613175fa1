#pragma once
// A tiny timing harness for benchmarks: runs a body in batches and reports the median cost
// per call over repeated batches, so one preempted batch does not move the figure.
#include <algorithm>
#include <chrono>
#include <vector>

namespace rpbc::bench {

template <class T>
inline void keep(T const& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

// Median nanoseconds per call of body() over `repeats` batches of `calls` calls.
template <class Body>
double median_ns_per_call(Body&& body, long calls, int repeats = 9) {
  std::vector<double> per_call;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (long i = 0; i < calls; ++i) body();
    const auto stop = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / calls);
  }
  std::nth_element(per_call.begin(), per_call.begin() + repeats / 2, per_call.end());
  return per_call[repeats / 2];
}

}  // namespace rpbc::bench
