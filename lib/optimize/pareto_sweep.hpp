#pragma once
// rpbc optimize --pareto: a front over 2 or 3 objectives. First each objective alone (the
// anchors, whose payoff table gives the ideal and nadir points), then scalarised sub-problems
// between them: ε-constraint (minimise f₁ subject to f_k ≤ ε_k on a grid of levels) or the
// augmented weighted Chebyshev distance to the ideal point on a simplex lattice of weights.
// Neither misses the non-convex parts of a front the way weighted sums do. The front is the
// non-dominated set of every feasible evaluation of every sub-problem.
#include <string>
#include <vector>

#include "optimize/optimizer.hpp"

namespace rpbc::optimize {

struct ParetoPoint {
  long evaluation = 0;    // row of history.csv
  std::vector<double> f;  // normalised objectives
  std::vector<double> values;
  std::vector<double> unit;
};

struct ParetoResult {
  std::vector<ParetoPoint> front;  // sorted by the first objective
  std::vector<double> ideal, nadir, reference;
  double hypervolume = 0;  // of the front, bounded by `reference` (normalised units)
  int knee = -1;           // index into front
  std::vector<SubProblem> problems;
  std::vector<RunReport> runs;
  bool interrupted = false;
};

ParetoResult pareto_sweep(Optimizer& optimizer, const OptimizationPlan& plan,
                          const std::vector<double>& u0, int first_run);

}  // namespace rpbc::optimize
