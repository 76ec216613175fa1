#pragma once
// An optimisation, fully resolved and immutable: the plants every candidate is simulated on,
// the decision vector, the objective, the constraints, the NLopt settings and the optional
// Pareto sweep. Built by spec/optimize_loader.hpp; shared read-only by the worker threads.
#include <optional>
#include <string>
#include <vector>

#include "optimize/decision_vector.hpp"
#include "optimize/nlopt_solver.hpp"
#include "optimize/objective.hpp"
#include "sim/experiment.hpp"

namespace rpbc::optimize {

enum class ParetoMethod { EpsilonConstraint, Chebyshev };

struct ParetoPlan {
  std::vector<Term> objectives;  // 2 or 3, each normalised by its own scale
  ParetoMethod method = ParetoMethod::EpsilonConstraint;
  int points = 6;
  long max_evaluations = 200;  // per sub-problem
};

struct OptimizationPlan {
  sim::Experiment base;  // the spec's experiment; its controller has a schedule
  // The plants of the ensemble: member i is Monte Carlo sample member_samples[i] of /campaign,
  // or, without an ensemble, the spec's own plant. A member that could not be drawn has its
  // reason in member_failures[i] and fails (penalised) for every candidate.
  std::vector<sim::Experiment> members;
  std::vector<long> member_samples;
  std::vector<std::string> member_failures;
  DecisionVector decision;
  std::vector<Term> terms;
  Aggregate aggregate = Aggregate::Mean;
  double cvar_level = 0.8;
  std::vector<Constraint> constraints;
  SolverOptions solver;
  double failure_penalty = 100;
  std::optional<ParetoPlan> pareto;

  bool ensemble() const { return !member_samples.empty(); }
  // A normalised constraint value that holds: within the tolerance NLopt is given, the one
  // measure of feasibility for the solver, the best point, the reports and the exit code.
  bool satisfied(double c) const { return c <= solver.constraint_tolerance; }  // NaN: no
};

}  // namespace rpbc::optimize
