#pragma once
// One closed-loop run: integrate with CVODE from the paper's initial state, locate every
// contact touchdown and lift-off, sample at the output rate, accumulate the metrics, and end
// with a status (a failure is a result, never an abort).
#include <atomic>
#include <span>
#include <string>
#include <vector>

#include "sim/closed_loop.hpp"
#include "sim/run_result.hpp"

namespace rpbc::sim {

// Receives the time series (one row per output sample); the simulation knows no files.
class TimeseriesSink {
 public:
  virtual ~TimeseriesSink() = default;
  virtual void header(const std::vector<std::string>& columns) = 0;
  virtual void row(std::span<const double> values) = 0;
};

std::vector<std::string> timeseries_columns(const Experiment& experiment);

// `cancel`, when given, is polled at every solver step; once it is true the run stops with
// status "cancelled" (a campaign being interrupted).
RunResult simulate(const Experiment& experiment, TimeseriesSink* sink = nullptr,
                   const std::atomic<bool>* cancel = nullptr);

}  // namespace rpbc::sim
