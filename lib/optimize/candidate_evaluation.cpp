#include "optimize/candidate_evaluation.hpp"

#include <algorithm>
#include <thread>

#include "io/run_report.hpp"
#include "sim/simulate.hpp"

namespace rpbc::optimize {

std::vector<const Term*> all_terms(const OptimizationPlan& plan) {
  std::vector<const Term*> out;
  for (const auto& t : plan.terms) out.push_back(&t);
  for (const auto& c : plan.constraints) out.push_back(&c.term);
  if (plan.pareto)
    for (const auto& t : plan.pareto->objectives) out.push_back(&t);
  return out;
}

namespace {

MemberOutcome run_member(const OptimizationPlan& plan, int i, const std::vector<double>& values,
                         const std::vector<const Term*>& terms, bool with_summary,
                         const std::atomic<bool>* cancel) {
  MemberOutcome out;
  if (!plan.member_failures[i].empty()) {
    out.failure = "non_physical_plant";
    out.reason = plan.member_failures[i];
    return out;
  }
  try {
    sim::Experiment e = plan.members[i];
    plan.decision.apply(values, *e.controller.schedule);
    const sim::RunResult r = sim::simulate(e, nullptr, cancel);
    out.solver_steps = r.solver.steps;
    if (!r.ok) {
      out.failure = r.failure.empty() ? r.status : r.failure;
      out.reason = r.reason;
      return out;
    }
    nlohmann::json summary;
    if (with_summary) summary = io::summary_json(e, spec::PlantInfo{}, r);
    for (const Term* t : terms) {
      const double v = term_value(*t, e, r, with_summary ? &summary : nullptr);
      if (!std::isfinite(v)) {
        out.failure = "non_finite_metric";
        out.reason = "term " + t->name + " has no finite value";
        out.raw.clear();
        return out;
      }
      out.raw.push_back(v);
    }
    out.ok = true;
  } catch (const std::exception& ex) {
    out.failure = "internal_error";
    out.reason = ex.what();
  }
  return out;
}

}  // namespace

CandidateOutcome evaluate_candidate(const OptimizationPlan& plan, const std::vector<double>& values,
                                    int threads, const std::atomic<bool>* cancel,
                                    const std::vector<long>* cost_hint) {
  const int n = static_cast<int>(plan.members.size());
  const auto terms = all_terms(plan);
  std::vector<Term> copies;
  for (const Term* t : terms) copies.push_back(*t);
  const bool with_summary = needs_summary(copies);
  CandidateOutcome out(n);
  // Members go to threads dynamically, the costliest first (longest-processing-time order);
  // each result lands in its own slot, so the outcome is the same for any thread count.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  if (cost_hint && static_cast<int>(cost_hint->size()) == n)
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return (*cost_hint)[a] > (*cost_hint)[b]; });
  std::atomic<int> next{0};
  auto work = [&] {
    for (int k = next++; k < n; k = next++)
      out[order[k]] = run_member(plan, order[k], values, terms, with_summary, cancel);
  };
  const int workers = std::clamp(threads, 1, std::max(1, n));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return out;
}

Scored score(const OptimizationPlan& plan, const CandidateOutcome& outcome) {
  Scored s;
  const std::size_t n_terms = plan.terms.size(), n_cons = plan.constraints.size();
  const std::size_t n_pareto = plan.pareto ? plan.pareto->objectives.size() : 0;
  std::vector<double> J;
  std::vector<std::vector<double>> pareto(n_pareto);
  s.terms.assign(n_terms, 0.0);
  s.terms_raw.assign(n_terms, 0.0);
  s.constraints.assign(n_cons, -INFINITY);
  int ok_members = 0;
  for (std::size_t i = 0; i < outcome.size(); ++i) {
    const MemberOutcome& m = outcome[i];
    if (!m.ok) {
      if (s.ok) s.reason = "member " + std::to_string(i) + ": " + m.reason;
      s.ok = false;
      ++s.failed_members;
      J.push_back(plan.failure_penalty);
      for (auto& c : s.constraints) c = std::max(c, plan.failure_penalty);
      for (auto& p : pareto) p.push_back(plan.failure_penalty);
      continue;
    }
    ++ok_members;
    J.push_back(member_objective(plan.terms, m.raw.data()));
    for (std::size_t k = 0; k < n_terms; ++k) {
      s.terms[k] += m.raw[k] / plan.terms[k].scale;
      s.terms_raw[k] += m.raw[k];
    }
    for (std::size_t k = 0; k < n_cons; ++k)
      s.constraints[k] =
          std::max(s.constraints[k], constraint_value(plan.constraints[k], m.raw[n_terms + k]));
    for (std::size_t k = 0; k < n_pareto; ++k)
      pareto[k].push_back(m.raw[n_terms + n_cons + k] / plan.pareto->objectives[k].scale);
  }
  for (std::size_t k = 0; k < n_terms; ++k) {
    s.terms[k] = ok_members ? s.terms[k] / ok_members : NAN;
    s.terms_raw[k] = ok_members ? s.terms_raw[k] / ok_members : NAN;
  }
  s.objective = aggregate(plan.aggregate, plan.cvar_level, J);
  for (std::size_t k = 0; k < n_pareto; ++k)
    s.pareto.push_back(aggregate(plan.aggregate, plan.cvar_level, pareto[k]));
  s.feasible = s.ok;
  for (double c : s.constraints) s.feasible = s.feasible && plan.satisfied(c);
  return s;
}

std::vector<std::string> resolve_scales(OptimizationPlan& plan, const CandidateOutcome& initial) {
  std::vector<std::string> warnings;
  auto resolve = [&](Term& term, std::size_t k) {
    if (!std::isnan(term.scale)) return;
    double sum = 0;
    int count = 0;
    for (const auto& m : initial)
      if (m.ok) sum += m.raw[k], ++count;
    term.scale = count ? std::abs(sum / count) : 0;
    if (!(term.scale > 0) || !std::isfinite(term.scale)) {
      warnings.push_back("term " + term.name +
                         " is zero or unavailable at the initial point: its scale is 1");
      term.scale = 1;
    }
  };
  // Raw values come in all_terms order: terms, constraint terms (normalised by their bound,
  // not a scale), Pareto objectives.
  for (std::size_t k = 0; k < plan.terms.size(); ++k) resolve(plan.terms[k], k);
  if (plan.pareto) {
    const std::size_t first = plan.terms.size() + plan.constraints.size();
    for (std::size_t k = 0; k < plan.pareto->objectives.size(); ++k)
      resolve(plan.pareto->objectives[k], first + k);
  }
  return warnings;
}

}  // namespace rpbc::optimize
