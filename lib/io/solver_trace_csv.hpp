#pragma once
// solver_trace.csv (rpbc simulate --solver-trace): one row per accepted CVODE step, to see where
// a run spends its steps and which state's error test sets their size (docs/integrator.md).
#include <ostream>
#include <string>
#include <vector>

#include "sim/simulate.hpp"

namespace rpbc::io {

// Columns: t_s, step_s, order, limiting_state (a name of sim::state_names),
// limiting_weighted_error, error_test_failures, nonlinear_convergence_failures (both so far in
// the run), root (1 when the step located a contact touchdown or lift-off), stop (1 when it
// ended at a stop, which cut its size). Numbers as in every rpbc CSV (csv_cells.hpp).
class SolverTraceCsv : public sim::SolverTraceSink {
 public:
  explicit SolverTraceCsv(std::ostream& out) : out_(out) {}
  void header(const std::vector<std::string>& state_names) override;
  void step(const sim::SolverStep& step) override;

 private:
  std::ostream& out_;
  std::vector<std::string> state_names_;
  std::string line_;  // reused for every row
};

}  // namespace rpbc::io
