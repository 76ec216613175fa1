#include "optimize/nlopt_solver.hpp"

#include <algorithm>
#include <bit>
#include <deque>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

#include "io/csv_cells.hpp"
#include "spec/name_hint.hpp"

namespace rpbc::optimize {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool starts_with(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

bool is_global(const std::string& name) {
  return starts_with(name, "G");
}

std::string quoted(const std::string& s) {
  return "\"" + s + "\"";
}

// "[i]". Built by appending: GCC 12 gives a false -Wrestrict for "[" + std::to_string(i).
std::string index_label(std::size_t i) {
  std::string s(1, '[');
  s += std::to_string(i);
  s += ']';
  return s;
}

// In full (the shortest text that reads back as v): x0 = 1.0000001 outside [0, 1] must not
// read "1 is outside [0, 1]".
std::string number(double v) {
  return io::shortest_number(v);
}

void check_algorithm(const std::string& field, const std::string& name) {
  const auto& valid = derivative_free_algorithms();
  if (contains(valid, name)) return;
  // Derivative-free methods left out, each for what it does in NLopt 2.7.1.
  static const std::vector<std::pair<std::string, std::string>> excluded{
      {"LN_NEWUOA", "ignores the bounds"},
      {"LN_NEWUOA_BOUND", "hangs when the objective is inf or NaN"},
      {"GN_AGS", "crashes when the objective is inf"}};
  for (const auto& [excluded_name, reason] : excluded) {
    if (name == excluded_name) {
      throw std::invalid_argument(field + ": " + quoted(name) + " is not accepted: it " + reason +
                                  " in NLopt 2.7.1; use \"LN_BOBYQA\" or another of: " +
                                  spec::name_hint(name, valid, "algorithms"));
    }
  }
  if (nlopt_algorithm_from_string(name.c_str()) >= 0) {
    throw std::invalid_argument(field + ": " + quoted(name) +
                                " is gradient-based and rpbc has no gradients; use a "
                                "derivative-free one: " +
                                spec::name_hint(name, valid, "algorithms"));
  }
  throw std::invalid_argument(field + ": unknown NLopt algorithm " + quoted(name) + "; " +
                              spec::name_hint(name, valid, "algorithms"));
}

void check_nonnegative(const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0) {
    throw std::invalid_argument(field + " must be finite and >= 0, got " + number(v));
  }
}

// A point's standing: feasible points beat infeasible ones, then the lower objective (NaN last)
// or, among infeasible points, the smaller violation.
bool objective_less(double a, double b) {
  return a < b || (!std::isnan(a) && std::isnan(b));
}

struct Entry {
  std::vector<double> x;
  Evaluation value;
  bool feasible = false;
  double violation = 0;
};

bool better(const Entry& a, const Entry& b) {
  if (a.value.failed != b.value.failed) return !a.value.failed;
  if (a.feasible != b.feasible) return a.feasible;
  if (!a.feasible && a.violation != b.violation) return a.violation < b.violation;
  return objective_less(a.value.objective, b.value.objective);
}

// The user's problem as NLopt sees it: every request goes through at(), which serves repeated
// points from the memo, counts and records new ones, and turns a stop reason (cancel, budget,
// an exception from evaluate) into NLopt's forced stop.
class Problem {
 public:
  Problem(unsigned n, int m, const SolverOptions& options,
          const std::function<Evaluation(const std::vector<double>&)>& evaluate,
          const std::atomic<bool>* cancel)
      : n_(n), m_(m), options_(options), evaluate_(evaluate), cancel_(cancel) {}

  void attach(nlopt::opt* opt) { opt_ = opt; }

  // nullptr when the run must stop.
  const Entry* at(const double* x) {
    if (!past_first_point_) {
      if (first_point_.empty()) {
        first_point_.assign(x, x + n_);
      } else {
        past_first_point_ = !same_bits(first_point_, x);
      }
    }
    if (stopping_) return stop();
    if (cancel_ && cancel_->load()) {
      cancelled_ = true;
      return stop();
    }
    for (const Entry& e : memo_) {
      if (same_bits(e.x, x)) return &e;
    }
    if (options_.max_evaluations > 0 && evaluations_ >= options_.max_evaluations) {
      budget_hit_ = true;
      return stop();
    }
    Entry e;
    e.x.assign(x, x + n_);
    ++evaluations_;  // counted even if evaluate throws: the call happened
    try {
      e.value = evaluate_(e.x);
      if (e.value.constraints.size() != static_cast<std::size_t>(m_)) {
        throw std::invalid_argument(
            "evaluate returned " + std::to_string(e.value.constraints.size()) +
            " constraint values, expected n_constraints = " + std::to_string(m_));
      }
    } catch (...) {
      error_ = std::current_exception();
      return stop();
    }
    e.feasible = true;
    for (double c : e.value.constraints) {
      e.feasible = e.feasible && c <= options_.constraint_tolerance;  // NaN is infeasible
      e.violation = std::max(e.violation, std::isnan(c) ? HUGE_VAL : c);
    }
    if (!have_best_ || better(e, best_)) {  // strict: ties keep the earliest
      best_ = e;
      have_best_ = true;
    }
    memo_.push_front(std::move(e));
    if (memo_.size() > kMemoSize) memo_.pop_back();
    return &memo_.front();
  }

  long evaluations() const { return evaluations_; }
  bool cancelled() const { return cancelled_; }
  bool budget_hit() const { return budget_hit_; }
  const std::exception_ptr& error() const { return error_; }
  const Entry* best() const { return have_best_ ? &best_ : nullptr; }

 private:
  // NLopt asks for the objective and then each constraint at one point; methods that
  // re-evaluate a recent point (AUGLAG at its subproblem's answer) also hit.
  static constexpr std::size_t kMemoSize = 16;

  bool same_bits(const std::vector<double>& a, const double* b) const {
    for (unsigned i = 0; i < n_; ++i) {
      if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
    }
    return true;
  }

  const Entry* stop() {
    stopping_ = true;
    // GN_ORIG_DIRECT reads an uninitialised index (and may crash) when stopped at its first
    // point; HUGE_VAL marks that point undefined and the stop takes effect at the next point.
    if (opt_ && past_first_point_) opt_->force_stop();  // reaches the subsidiary optimizer too
    return nullptr;
  }

  unsigned n_;
  int m_;
  const SolverOptions& options_;
  const std::function<Evaluation(const std::vector<double>&)>& evaluate_;
  const std::atomic<bool>* cancel_;
  nlopt::opt* opt_ = nullptr;
  std::deque<Entry> memo_;
  std::vector<double> first_point_;
  bool past_first_point_ = false;
  long evaluations_ = 0;
  bool stopping_ = false, cancelled_ = false, budget_hit_ = false;
  std::exception_ptr error_;
  Entry best_;
  bool have_best_ = false;
};

struct ConstraintRef {
  Problem* problem;
  int index;
};

// NLopt's methods take +inf as "as bad as it gets" (and the DIRECT family fails on NaN).
double worst_if_nan(double v) {
  return std::isnan(v) ? HUGE_VAL : v;
}

double objective_callback(unsigned n, const double* x, double* grad, void* data) {
  if (grad) std::fill(grad, grad + n, 0.0);  // never asked for: all methods are derivative-free
  const Entry* e = static_cast<Problem*>(data)->at(x);
  return e ? worst_if_nan(e->value.objective) : HUGE_VAL;
}

double constraint_callback(unsigned n, const double* x, double* grad, void* data) {
  if (grad) std::fill(grad, grad + n, 0.0);
  const auto* ref = static_cast<const ConstraintRef*>(data);
  const Entry* e = ref->problem->at(x);
  return e ? worst_if_nan(e->value.constraints[ref->index]) : HUGE_VAL;
}

nlopt::opt make_opt(const std::string& name, unsigned n) {
  return nlopt::opt(static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str())), n);
}

// A subsidiary run: its own tolerances so that it ends and hands back to MLSL or AUGLAG (a
// global method, which mostly ignores them, runs until the outer run's shared budget ends).
nlopt::opt subsidiary(const SolverOptions& options, const std::string& name,
                      const std::vector<double>& lower, const std::vector<double>& upper) {
  const auto n = static_cast<unsigned>(lower.size());
  nlopt::opt local = make_opt(name, n);
  local.set_lower_bounds(lower);
  local.set_upper_bounds(upper);
  local.set_ftol_rel(options.local_ftol_rel);
  local.set_xtol_rel(options.local_xtol_rel);
  if (options.population > 0) local.set_population(options.population);
  if (options.initial_step > 0) local.set_initial_step(options.initial_step);
  if (algorithm_needs_local(name)) {
    local.set_local_optimizer(subsidiary(options, options.local_algorithm, lower, upper));
  }
  return local;
}

std::string describe(int code, const std::string& detail) {
  switch (code) {
    case nlopt::SUCCESS:
      return "converged (the algorithm's own success test)";
    case nlopt::STOPVAL_REACHED:
      return "reached the objective target (stopval)";
    case nlopt::FTOL_REACHED:
      return "converged: the objective changed less than ftol_rel";
    case nlopt::XTOL_REACHED:
      return "converged: the step was smaller than xtol_rel";
    case nlopt::MAXEVAL_REACHED:
      return "stopped after the evaluation budget (max_evaluations)";
    case nlopt::MAXTIME_REACHED:
      return "stopped at the time limit (max_time_s)";
    case nlopt::ROUNDOFF_LIMITED:
      return "stopped by round-off: no further progress in double precision (the result is "
             "usually usable)";
    case nlopt::FORCED_STOP:
      return "cancelled by the caller";
    case nlopt::OUT_OF_MEMORY:
      return "NLopt ran out of memory";
    case nlopt::INVALID_ARGS:
      return "NLopt rejected the arguments: " + detail;
    default:
      return "NLopt failed: " + detail;
  }
}

}  // namespace

const std::vector<std::string>& derivative_free_algorithms() {
  static const std::vector<std::string> names{
      // Local.
      "LN_BOBYQA", "LN_COBYLA", "LN_NELDERMEAD", "LN_SBPLX", "LN_PRAXIS", "LN_AUGLAG",
      "LN_AUGLAG_EQ",
      // Global.
      "GN_DIRECT", "GN_DIRECT_L", "GN_DIRECT_L_RAND", "GN_DIRECT_NOSCAL", "GN_DIRECT_L_NOSCAL",
      "GN_DIRECT_L_RAND_NOSCAL", "GN_ORIG_DIRECT", "GN_ORIG_DIRECT_L", "GN_CRS2_LM", "GN_ISRES",
      "GN_ESCH", "GN_MLSL", "GN_MLSL_LDS", "G_MLSL", "G_MLSL_LDS",
      // Meta: the augmented Lagrangian around local_algorithm.
      "AUGLAG", "AUGLAG_EQ"};
  return names;
}

bool algorithm_supports_constraints(const std::string& name) {
  static const std::vector<std::string> names{"LN_COBYLA",        "GN_ISRES",  "GN_ORIG_DIRECT",
                                              "GN_ORIG_DIRECT_L", "LN_AUGLAG", "LN_AUGLAG_EQ",
                                              "AUGLAG",           "AUGLAG_EQ"};
  return contains(names, name);
}

bool algorithm_needs_local(const std::string& name) {
  static const std::vector<std::string> names{"G_MLSL",    "G_MLSL_LDS",   "GN_MLSL", "GN_MLSL_LDS",
                                              "LN_AUGLAG", "LN_AUGLAG_EQ", "AUGLAG",  "AUGLAG_EQ"};
  return contains(names, name);
}

void validate(const SolverOptions& options, int n_variables, int n_constraints) {
  check_algorithm("algorithm", options.algorithm);
  check_algorithm("local_algorithm", options.local_algorithm);
  // MLSL restarts it from many points and AUGLAG from each multiplier update: it must be a
  // local method that ends on its own tolerances.
  if (!starts_with(options.local_algorithm, "LN_") ||
      algorithm_needs_local(options.local_algorithm)) {
    throw std::invalid_argument(
        "local_algorithm must be a local method (LN_*, not LN_AUGLAG*), got " +
        quoted(options.local_algorithm));
  }
  if (n_variables < 1) {
    throw std::invalid_argument("the number of variables must be >= 1, got " +
                                std::to_string(n_variables));
  }
  if (n_constraints < 0) {
    throw std::invalid_argument("n_constraints must be >= 0, got " + std::to_string(n_constraints));
  }
  if (n_constraints > 0 && options.algorithm.find("AUGLAG_EQ") != std::string::npos &&
      !algorithm_supports_constraints(options.local_algorithm)) {
    throw std::invalid_argument("local_algorithm: " + quoted(options.algorithm) +
                                " passes the inequality constraints on to it, so it must take "
                                "them itself (\"LN_COBYLA\"), got " +
                                quoted(options.local_algorithm));
  }
  if (options.max_evaluations < 0) {
    throw std::invalid_argument("max_evaluations must be >= 0 (0 = no limit), got " +
                                std::to_string(options.max_evaluations));
  }
  if (options.max_evaluations > std::numeric_limits<int>::max()) {
    throw std::invalid_argument("max_evaluations must be at most " +
                                std::to_string(std::numeric_limits<int>::max()));
  }
  check_nonnegative("max_time_s", options.max_time_s);
  check_nonnegative("ftol_rel", options.ftol_rel);
  check_nonnegative("ftol_abs", options.ftol_abs);
  check_nonnegative("xtol_rel", options.xtol_rel);
  check_nonnegative("constraint_tolerance", options.constraint_tolerance);
  check_nonnegative("initial_step", options.initial_step);
  check_nonnegative("local_ftol_rel", options.local_ftol_rel);
  check_nonnegative("local_xtol_rel", options.local_xtol_rel);
  if (std::isnan(options.stopval)) throw std::invalid_argument("stopval must not be NaN");
  if (options.local_ftol_rel == 0 && options.local_xtol_rel == 0) {
    throw std::invalid_argument(
        "local_ftol_rel and local_xtol_rel are both 0: a subsidiary run would never end");
  }
  const bool limited = options.max_evaluations > 0 || options.max_time_s > 0;
  if (is_global(options.algorithm) && !limited) {
    throw std::invalid_argument("max_evaluations and max_time_s are both 0: the global method " +
                                quoted(options.algorithm) + " stops only on one of them");
  }
  if (!limited && options.ftol_rel == 0 && options.ftol_abs == 0 && options.xtol_rel == 0 &&
      options.stopval == -HUGE_VAL) {
    throw std::invalid_argument(
        "no stop criterion: set max_evaluations, max_time_s, ftol_rel, ftol_abs, xtol_rel or "
        "stopval");
  }
}

void validate_box(const std::vector<double>& lower, const std::vector<double>& upper,
                  const std::vector<double>& x0) {
  if (lower.size() != upper.size() || lower.size() != x0.size()) {
    throw std::invalid_argument("lower, upper and x0 must have one size, got " +
                                std::to_string(lower.size()) + ", " + std::to_string(upper.size()) +
                                " and " + std::to_string(x0.size()));
  }
  for (std::size_t i = 0; i < lower.size(); ++i) {
    const std::string at = index_label(i);
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i])) {
      throw std::invalid_argument("lower" + at + " and upper" + at + " must be finite, got " +
                                  number(lower[i]) + " and " + number(upper[i]));
    }
    if (!(lower[i] < upper[i])) {
      throw std::invalid_argument("lower" + at + " must be < upper" + at + ", got " +
                                  number(lower[i]) + " and " + number(upper[i]));
    }
    if (!(lower[i] <= x0[i] && x0[i] <= upper[i])) {
      throw std::invalid_argument("x0" + at + " = " + number(x0[i]) + " is outside [" +
                                  number(lower[i]) + ", " + number(upper[i]) + "]");
    }
  }
}

SolverResult minimize(const SolverOptions& options, const std::vector<double>& lower,
                      const std::vector<double>& upper, const std::vector<double>& x0,
                      int n_constraints,
                      const std::function<Evaluation(const std::vector<double>& x)>& evaluate,
                      const std::atomic<bool>* cancel) {
  validate(options, static_cast<int>(x0.size()), n_constraints);
  validate_box(lower, upper, x0);
  if (!evaluate) throw std::invalid_argument("evaluate is empty");
  const auto n = static_cast<unsigned>(x0.size());

  SolverResult result;
  const bool wrap = n_constraints > 0 && !algorithm_supports_constraints(options.algorithm);
  result.constraint_method =
      n_constraints == 0 ? "none" : (wrap ? "augmented_lagrangian" : "native");

  nlopt::opt opt = make_opt(wrap ? "AUGLAG" : options.algorithm, n);
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  if (wrap) {
    opt.set_local_optimizer(subsidiary(options, options.algorithm, lower, upper));
  } else if (algorithm_needs_local(options.algorithm)) {
    opt.set_local_optimizer(subsidiary(options, options.local_algorithm, lower, upper));
  }
  if (options.max_evaluations > 0) opt.set_maxeval(static_cast<int>(options.max_evaluations));
  if (options.max_time_s > 0) opt.set_maxtime(options.max_time_s);
  if (options.ftol_rel > 0) opt.set_ftol_rel(options.ftol_rel);
  if (options.ftol_abs > 0) opt.set_ftol_abs(options.ftol_abs);
  if (options.xtol_rel > 0) opt.set_xtol_rel(options.xtol_rel);
  opt.set_stopval(options.stopval);
  if (options.population > 0) opt.set_population(options.population);
  if (options.initial_step > 0) opt.set_initial_step(options.initial_step);

  Problem problem(n, n_constraints, options, evaluate, cancel);
  problem.attach(&opt);
  opt.set_min_objective(objective_callback, &problem);
  std::vector<ConstraintRef> refs;
  for (int i = 0; i < n_constraints; ++i) refs.push_back({&problem, i});
  for (auto& ref : refs) {
    opt.add_inequality_constraint(constraint_callback, &ref, options.constraint_tolerance);
  }

  nlopt::srand(static_cast<unsigned long>(options.seed));
  std::vector<double> x = x0;
  double f = 0;
  int code = nlopt::FAILURE;
  std::string detail;
  try {
    code = opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
    code = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited&) {
    code = nlopt::ROUNDOFF_LIMITED;  // thrown even when the result is usable
  } catch (const std::invalid_argument& e) {
    code = nlopt::INVALID_ARGS;
    detail = e.what();
  } catch (const std::bad_alloc&) {
    if (problem.error()) std::rethrow_exception(problem.error());
    code = nlopt::OUT_OF_MEMORY;
  } catch (const std::runtime_error& e) {
    code = nlopt::FAILURE;
    detail = e.what();
  }
  if (problem.error()) std::rethrow_exception(problem.error());
  // Our own stop reasons win over what NLopt made of the forced stop.
  if (problem.cancelled()) {
    code = nlopt::FORCED_STOP;
  } else if (problem.budget_hit()) {
    code = nlopt::MAXEVAL_REACHED;
  }

  result.evaluations = problem.evaluations();
  result.nlopt_code = code;
  result.code_name = nlopt_result_to_string(static_cast<nlopt_result>(code));
  result.stop_reason = describe(code, detail);
  result.message = result.stop_reason;
  if (const Entry* best = problem.best()) {
    result.x_best = best->x;
    result.objective_best = best->value.objective;
    result.feasible = best->feasible;
    result.max_violation = best->violation;
    if (!best->feasible) {
      result.message +=
          "; no feasible point found (least violation " + number(best->violation) + ")";
    }
  } else {
    result.x_best = x0;
    result.objective_best = kNaN;
    result.message += "; nothing was evaluated";
  }
  return result;
}

}  // namespace rpbc::optimize
