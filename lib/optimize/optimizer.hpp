#pragma once
// The optimisation loop: NLopt over the unit box of the decision vector, every evaluation a
// scored candidate (cached by its exact point, so --resume replays finished evaluations
// without simulating them again) and a row of history.csv.
#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "optimize/candidate_evaluation.hpp"
#include "optimize/nlopt_solver.hpp"

namespace rpbc::optimize {

struct HistoryRow {
  long evaluation = 0;
  int run = 0;
  std::string status;  // ok | failed
  std::string reason;
  double objective = 0;  // the run's scalarised objective
  bool feasible = true;
  Scored scored;
  std::vector<double> values;  // the variables, in their SI units
  std::vector<double> unit;    // the point in the unit box, exactly as NLopt gave it
};

// The solver's order on a main problem's rows (no extra constraints): a succeeded simulation
// before a failed one, then feasible (every constraint value ≤ tolerance, as NLopt and the
// solver's own best count it) before infeasible, then the smaller violation, then the smaller
// objective. Strict, so that a tie keeps the earlier row.
bool ranks_before(const HistoryRow& a, const HistoryRow& b, double constraint_tolerance);

// Outcomes by exact unit-space point (bit patterns).
class EvaluationCache {
 public:
  static std::string key(const std::vector<double>& u);
  const CandidateOutcome* find(const std::vector<double>& u) const;
  void insert(const std::vector<double>& u, CandidateOutcome outcome);
  long size() const { return static_cast<long>(entries_.size()); }

 private:
  std::map<std::string, CandidateOutcome> entries_;
};

// How one run turns a scored candidate into NLopt's objective and constraints.
struct SubProblem {
  int run = 0;
  std::string label;  // "optimize", "anchor <objective>", "epsilon …", "chebyshev …"
  long max_evaluations = 200;
  std::function<double(const Scored&)> objective;  // default: Scored::objective
  std::vector<std::function<double(const Scored&)>> extra_constraints;  // ≤ 0 feasible
};

struct RunReport {
  SolverResult solver;
  std::vector<double> best_unit;
  HistoryRow best;
  bool interrupted = false;
};

class Optimizer {
 public:
  struct Callbacks {
    // A candidate simulated (not found in the cache): the point and its outcome.
    std::function<void(const std::vector<double>& u, const CandidateOutcome&)> on_simulated;
    std::function<void(const HistoryRow&)> on_row;
  };
  Optimizer(const OptimizationPlan& plan, int threads, EvaluationCache& cache, Callbacks callbacks,
            const std::atomic<bool>* cancel);

  // The values to simulate at u instead of values_from_unit(u), which does not round-trip
  // bit for bit: the spec's own schedule at its unit point.
  void set_exact_values(const std::vector<double>& u, const std::vector<double>& values);
  std::vector<double> values_at(const std::vector<double>& u) const;
  // The outcome of point u (simulated, or from the cache).
  const CandidateOutcome& outcome(const std::vector<double>& u);
  // Evaluates u for `sub` and records the row.
  HistoryRow evaluate(const SubProblem& sub, const std::vector<double>& u);
  RunReport run(const SubProblem& sub, const std::vector<double>& u0);

  const std::vector<HistoryRow>& history() const { return history_; }
  long simulated() const { return simulated_; }
  long cache_hits() const { return cache_hits_; }

 private:
  const OptimizationPlan& plan_;
  int threads_;
  EvaluationCache& cache_;
  Callbacks callbacks_;
  const std::atomic<bool>* cancel_;
  std::vector<HistoryRow> history_;
  std::vector<long> member_cost_;
  std::map<std::string, std::vector<double>>
      exact_values_;  // solver steps of each member at the last simulation
  long simulated_ = 0, cache_hits_ = 0;
};

}  // namespace rpbc::optimize
