#pragma once
// One candidate schedule evaluated on every plant of the ensemble (in parallel threads; the
// result does not depend on their number), and scored: per-member objectives J_i, their
// aggregate, the normalised terms, the constraints and the Pareto objectives.
#include <atomic>
#include <string>
#include <vector>

#include "optimize/optimization_plan.hpp"

namespace rpbc::optimize {

// Raw values (SI units) of every term of the plan in all_terms order, from one member's run.
struct MemberOutcome {
  bool ok = false;
  std::string failure, reason;  // when not ok
  std::vector<double> raw;
  long solver_steps = 0;  // cost of the run (not part of the result; for scheduling)
};
using CandidateOutcome = std::vector<MemberOutcome>;  // one per member

// The plan's terms, constraint terms and Pareto objectives, in that order.
std::vector<const Term*> all_terms(const OptimizationPlan& plan);

// Simulates the schedule `values` (one per decision variable) on every member. `cost_hint`
// (e.g. each member's solver steps last time) only orders the work, longest first, so that one
// slow plant does not leave the other threads idle; the outcome does not depend on it.
CandidateOutcome evaluate_candidate(const OptimizationPlan& plan, const std::vector<double>& values,
                                    int threads, const std::atomic<bool>* cancel = nullptr,
                                    const std::vector<long>* cost_hint = nullptr);

struct Scored {
  bool ok = true;  // every member succeeded
  int failed_members = 0;
  std::string reason;  // the first failed member's, "member <i>: <reason>"
  double objective = 0;
  std::vector<double> terms;        // per term: mean over succeeded members of raw/scale
  std::vector<double> terms_raw;    // per term: mean over succeeded members of raw
  std::vector<double> constraints;  // per constraint: worst member, normalised (≤ 0 feasible)
  std::vector<double> pareto;       // per Pareto objective: aggregate of raw/scale
  bool feasible = true;
};

// Needs resolved scales. A failed member counts as failure_penalty in J and in the Pareto
// objectives, and as a violated constraint (+failure_penalty).
Scored score(const OptimizationPlan& plan, const CandidateOutcome& outcome);

// Sets every unresolved scale (NAN) of the plan's terms and Pareto objectives to the term's
// mean over the succeeded members of `initial`; a zero or missing value gives 1 and a warning.
std::vector<std::string> resolve_scales(OptimizationPlan& plan, const CandidateOutcome& initial);

}  // namespace rpbc::optimize
