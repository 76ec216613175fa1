#pragma once
// A small wrapper around NLopt's derivative-free methods: one evaluation callback for the
// objective and all inequality constraints, a memo so that NLopt's separate objective and
// constraint requests at one point cost one evaluation, its own record of the best point,
// repeatable stochastic runs, cancellation, and exceptions that reach the caller unchanged.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rpbc::optimize {

// One evaluation of the user's problem at x: the objective and the inequality constraints
// c_i(x) <= 0.
struct Evaluation {
  double objective = 0;
  std::vector<double> constraints;
  // A point whose simulation failed (its objective is a penalty): any point that did not fail
  // ranks before it, whatever the penalty.
  bool failed = false;
};

struct SolverOptions {
  // NLopt's name, e.g. LN_SBPLX, LN_COBYLA, GN_ISRES, GN_CRS2_LM, GN_DIRECT_L, G_MLSL_LDS.
  std::string algorithm = "LN_BOBYQA";
  // The subsidiary method of the MLSL and AUGLAG families (see algorithm_needs_local).
  std::string local_algorithm = "LN_BOBYQA";
  // 0 = no limit; then another stop criterion must be set (for the global methods, which
  // ignore the tolerances, max_evaluations or max_time_s).
  long max_evaluations = 200;
  double max_time_s = 0;                            // 0 = no limit
  double ftol_rel = 0, ftol_abs = 0, xtol_rel = 0;  // 0 = unused
  double stopval = -HUGE_VAL;
  std::uint64_t seed = 1;   // nlopt::srand(seed) before every run, so stochastic methods repeat
  unsigned population = 0;  // 0 = NLopt's default (ISRES, CRS2, MLSL, ESCH)
  double constraint_tolerance = 1e-8;  // a point is feasible when every c_i <= this
  double initial_step = 0;  // 0 = NLopt's default; else the same initial step in every coordinate
  // Each run of a subsidiary local method stops on these (it must stop on its own so that MLSL
  // can start the next search and AUGLAG can update its multipliers). ftol_rel = 1e-6 is too
  // loose for AUGLAG: on x + y with x² + y² <= 1, LN_BOBYQA then stops 5e-3 from the optimum.
  double local_ftol_rel = 1e-10, local_xtol_rel = 1e-6;
};

struct SolverResult {
  // The best feasible point seen (lowest objective); if none was feasible, the least-violating
  // one. x0 (objective NaN) when nothing was evaluated.
  std::vector<double> x_best;
  double objective_best = 0;
  bool feasible = false;
  double max_violation = 0;       // max_i max(c_i(x_best), 0)
  long evaluations = 0;           // distinct calls of the user's evaluate
  int nlopt_code = 0;             // nlopt::result as int (negative = failure, forced stop = -5)
  std::string code_name;          // "MAXEVAL_REACHED", ...
  std::string message;            // plain words: "stopped after the evaluation budget ...", ...
  std::string stop_reason;        // the message's first part: why NLopt stopped
  std::string constraint_method;  // "none", "native", or "augmented_lagrangian"
};

// The derivative-free algorithm names accepted (NLopt spelling). Gradient-based ones (LD_*,
// GD_*) are not accepted: rpbc has no gradients. Left out of NLopt 2.7.1's derivative-free
// methods: LN_NEWUOA (ignores the bounds), LN_NEWUOA_BOUND (hangs on an inf or NaN objective)
// and GN_AGS (crashes on an inf objective).
const std::vector<std::string>& derivative_free_algorithms();
// Whether NLopt takes inequality constraints for this algorithm itself: LN_COBYLA, GN_ISRES,
// GN_ORIG_DIRECT, GN_ORIG_DIRECT_L and the AUGLAG family.
bool algorithm_supports_constraints(const std::string& name);
// Whether the algorithm runs local_algorithm as its subsidiary: G_MLSL, G_MLSL_LDS, GN_MLSL,
// GN_MLSL_LDS and the AUGLAG family.
bool algorithm_needs_local(const std::string& name);

// Throws std::invalid_argument naming the bad field (for an unknown algorithm with the closest
// valid name) on bad options or sizes.
void validate(const SolverOptions& options, int n_variables, int n_constraints);
// Throws std::invalid_argument unless lower, upper and x0 have one size and are finite, with
// lower[i] < upper[i] and lower[i] <= x0[i] <= upper[i].
void validate_box(const std::vector<double>& lower, const std::vector<double>& upper,
                  const std::vector<double>& x0);

// Minimises evaluate over the box [lower, upper] from x0 (all of size n). evaluate is called
// once per distinct x: NLopt's separate requests for the objective and each constraint at one
// point are served from a memo of the most recent points, keyed by their exact bits.
// Constraints (n_constraints > 0) go to the algorithm itself when it supports them, otherwise
// through nlopt::AUGLAG with the chosen algorithm as its subsidiary ("augmented_lagrangian").
// The best point is tracked here (feasible first, then objective; NaN counts as worst), not
// taken from NLopt. When *cancel becomes true the run stops at the next request (FORCED_STOP)
// and returns the best so far. Exceptions thrown by evaluate reach the caller unchanged. The
// evaluation budget is also enforced here: GN_ORIG_DIRECT(_L) overshoot NLopt's maxeval.
// nlopt::srand(seed) seeds NLopt's generator, which is thread-local in Debian's build.
SolverResult minimize(const SolverOptions& options, const std::vector<double>& lower,
                      const std::vector<double>& upper, const std::vector<double>& x0,
                      int n_constraints,
                      const std::function<Evaluation(const std::vector<double>& x)>& evaluate,
                      const std::atomic<bool>* cancel = nullptr);

}  // namespace rpbc::optimize
