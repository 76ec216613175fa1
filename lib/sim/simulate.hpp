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

// The names of the states x = (q, q̇, z): q_<joint>, dq_<joint>, z_<IC joint>.
std::vector<std::string> state_names(const Experiment& experiment);

// One accepted solver step: where it ended, its size and order, the state that limited it, and
// the solver's failure counters so far (all segments of the run).
struct SolverStep {
  double t = 0;  // [s] the step's end (a root's time when it found one)
  StepDetails details;
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
  bool root = false;  // a contact touchdown or lift-off was located in it
  // It ended at a stop (a hold instant, a control period, a schedule breakpoint, the run's
  // end), which then cut its size rather than the limiting state.
  bool stop = false;
};

// Receives every accepted step (rpbc simulate --solver-trace); header() first, with the states'
// names that SolverStep::details.limiting_state indexes. Tracing changes no result.
class SolverTraceSink {
 public:
  virtual ~SolverTraceSink() = default;
  virtual void header(const std::vector<std::string>& state_names) = 0;
  virtual void step(const SolverStep& step) = 0;
};

// `cancel`, when given, is polled at every solver step; once it is true the run stops with
// status "cancelled" (a campaign being interrupted).
RunResult simulate(const Experiment& experiment, TimeseriesSink* sink = nullptr,
                   const std::atomic<bool>* cancel = nullptr, SolverTraceSink* trace = nullptr);

}  // namespace rpbc::sim
