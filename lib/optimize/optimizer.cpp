#include "optimize/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlopt.hpp>
#include <sstream>

#include "spec/error.hpp"

namespace rpbc::optimize {

std::string EvaluationCache::key(const std::vector<double>& u) {
  std::ostringstream os;
  for (double v : u) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    os << std::hex << bits << ',';
  }
  return os.str();
}

const CandidateOutcome* EvaluationCache::find(const std::vector<double>& u) const {
  const auto it = entries_.find(key(u));
  return it == entries_.end() ? nullptr : &it->second;
}

void EvaluationCache::insert(const std::vector<double>& u, CandidateOutcome outcome) {
  entries_[key(u)] = std::move(outcome);
}

bool ranks_before(const HistoryRow& a, const HistoryRow& b, double constraint_tolerance) {
  const bool a_ok = a.status == "ok", b_ok = b.status == "ok";
  if (a_ok != b_ok) return a_ok;
  // As the solver measures it: the largest constraint value, NaN the worst.
  const auto violation = [](const HistoryRow& r) {
    double v = 0;
    for (double c : r.scored.constraints) v = std::max(v, std::isnan(c) ? HUGE_VAL : c);
    return v;
  };
  const double va = violation(a), vb = violation(b);
  const bool a_feasible = va <= constraint_tolerance, b_feasible = vb <= constraint_tolerance;
  if (a_feasible != b_feasible) return a_feasible;
  if (!a_feasible && va != vb) return va < vb;
  return a.objective < b.objective;
}

Optimizer::Optimizer(const OptimizationPlan& plan, int threads, EvaluationCache& cache,
                     Callbacks callbacks, const std::atomic<bool>* cancel)
    : plan_(plan),
      threads_(threads),
      cache_(cache),
      callbacks_(std::move(callbacks)),
      cancel_(cancel) {}

void Optimizer::set_exact_values(const std::vector<double>& u, const std::vector<double>& values) {
  exact_values_[EvaluationCache::key(u)] = values;
}

std::vector<double> Optimizer::values_at(const std::vector<double>& u) const {
  const auto it = exact_values_.find(EvaluationCache::key(u));
  return it != exact_values_.end() ? it->second : plan_.decision.values_from_unit(u);
}

const CandidateOutcome& Optimizer::outcome(const std::vector<double>& u) {
  if (const CandidateOutcome* hit = cache_.find(u)) {
    ++cache_hits_;
    return *hit;
  }
  CandidateOutcome fresh =
      evaluate_candidate(plan_, values_at(u), threads_, cancel_, &member_cost_);
  member_cost_.resize(fresh.size());
  for (std::size_t i = 0; i < fresh.size(); ++i)
    if (fresh[i].solver_steps > 0) member_cost_[i] = fresh[i].solver_steps;
  // A cancelled simulation is not a result: it must neither be cached nor logged.
  if (cancel_ && cancel_->load()) throw nlopt::forced_stop();
  ++simulated_;
  if (callbacks_.on_simulated) callbacks_.on_simulated(u, fresh);
  cache_.insert(u, std::move(fresh));
  return *cache_.find(u);
}

HistoryRow Optimizer::evaluate(const SubProblem& sub, const std::vector<double>& u) {
  HistoryRow row;
  row.scored = score(plan_, outcome(u));
  row.evaluation = static_cast<long>(history_.size());
  row.run = sub.run;
  row.status = row.scored.ok ? "ok" : "failed";
  row.reason = row.scored.reason;
  row.objective = sub.objective ? sub.objective(row.scored) : row.scored.objective;
  row.feasible = row.scored.feasible;
  for (const auto& c : sub.extra_constraints)
    row.feasible = row.feasible && plan_.satisfied(c(row.scored));
  row.values = values_at(u);
  row.unit = u;
  history_.push_back(row);
  if (callbacks_.on_row) callbacks_.on_row(row);
  return row;
}

RunReport Optimizer::run(const SubProblem& sub, const std::vector<double>& u0) {
  const int n = plan_.decision.size();
  SolverOptions options = plan_.solver;
  options.max_evaluations = sub.max_evaluations;
  const int n_constraints =
      static_cast<int>(plan_.constraints.size() + sub.extra_constraints.size());
  std::map<std::string, HistoryRow> rows;  // the latest row per point, to report the best
  auto evaluate_point = [&](const std::vector<double>& u) {
    const HistoryRow row = evaluate(sub, u);
    rows[EvaluationCache::key(u)] = row;
    Evaluation e;
    e.objective = row.objective;
    e.failed = !row.scored.ok;
    e.constraints = row.scored.constraints;
    for (const auto& c : sub.extra_constraints) e.constraints.push_back(c(row.scored));
    return e;
  };
  RunReport report;
  try {
    report.solver = minimize(options, std::vector<double>(n, 0.0), std::vector<double>(n, 1.0), u0,
                             n_constraints, evaluate_point, cancel_);
  } catch (const nlopt::forced_stop&) {
    // outcome() stops a run whose simulations were cancelled mid-way.
    report.interrupted = true;
    return report;
  }
  report.interrupted = report.solver.code_name == "FORCED_STOP";
  // The spec's settings are checked before the run; what NLopt still rejects is theirs too.
  if (report.solver.nlopt_code == nlopt::INVALID_ARGS)
    throw UserError("", "/optimize", report.solver.message,
                    "see docs/optimize.md for the settings each algorithm accepts");
  report.best_unit = report.solver.x_best;
  const auto it = rows.find(EvaluationCache::key(report.best_unit));
  if (it != rows.end()) report.best = it->second;
  return report;
}

}  // namespace rpbc::optimize
