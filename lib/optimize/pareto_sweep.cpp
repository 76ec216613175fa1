#include "optimize/pareto_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "optimize/pareto.hpp"

namespace rpbc::optimize {

namespace {

// The unit point of the history row that is best for `sub` among the feasible ones so far, or
// `fallback` if none is: each sub-problem starts where the sweep already knows a good point.
std::vector<double> best_start(const Optimizer& opt, const OptimizationPlan& plan,
                               const SubProblem& sub, const std::vector<double>& fallback) {
  double best = INFINITY;
  const HistoryRow* chosen = nullptr;
  for (const auto& row : opt.history()) {
    if (!row.scored.feasible) continue;
    bool ok = true;
    for (const auto& c : sub.extra_constraints) ok = ok && plan.satisfied(c(row.scored));
    if (!ok) continue;
    const double value = sub.objective(row.scored);
    if (value < best) best = value, chosen = &row;
  }
  return chosen ? chosen->unit : fallback;
}

std::string format_levels(const char* what, const std::vector<double>& v) {
  std::ostringstream os;
  os << what;
  for (double x : v) os << ' ' << x;
  return os.str();
}

}  // namespace

ParetoResult pareto_sweep(Optimizer& opt, const OptimizationPlan& plan,
                          const std::vector<double>& u0, int first_run) {
  const ParetoPlan& pp = *plan.pareto;
  const int m = static_cast<int>(pp.objectives.size());
  ParetoResult out;
  int run = first_run;
  auto solve = [&](SubProblem sub, const std::vector<double>& start) {
    sub.run = run++;
    sub.max_evaluations = pp.max_evaluations;
    out.problems.push_back(sub);
    RunReport r = opt.run(sub, start);
    out.interrupted = out.interrupted || r.interrupted;
    out.runs.push_back(r);
    return r;
  };

  // Anchors: each objective alone, with a small share of the others so that the anchor is not
  // only weakly non-dominated.
  std::vector<std::vector<double>> anchor_f;
  for (int k = 0; k < m && !out.interrupted; ++k) {
    SubProblem sub;
    sub.label = "anchor " + pp.objectives[k].name;
    sub.objective = [k, m](const Scored& s) {
      double others = 0;
      for (int i = 0; i < m; ++i)
        if (i != k) others += s.pareto[i];
      return s.pareto[k] + 1e-3 * others;
    };
    const RunReport r = solve(sub, u0);
    anchor_f.push_back(r.best.scored.pareto);
  }
  if (out.interrupted) return out;
  out.ideal.assign(m, INFINITY);
  out.nadir.assign(m, -INFINITY);
  for (const auto& f : anchor_f)
    for (int k = 0; k < m; ++k)
      out.ideal[k] = std::min(out.ideal[k], f[k]), out.nadir[k] = std::max(out.nadir[k], f[k]);
  std::vector<double> range(m);
  for (int k = 0; k < m; ++k)
    range[k] = out.nadir[k] > out.ideal[k] ? out.nadir[k] - out.ideal[k] : 1;

  if (pp.method == ParetoMethod::EpsilonConstraint) {
    // Levels strictly between ideal and nadir for objectives 2…m, on a grid.
    const int levels = pp.points;
    const int grid = m == 2 ? levels : levels * levels;
    for (int g = 0; g < grid && !out.interrupted; ++g) {
      std::vector<double> eps;
      int rest = g;
      for (int k = 1; k < m; ++k) {
        const int j = rest % levels + 1;
        rest /= levels;
        eps.push_back(out.ideal[k] + j * range[k] / (levels + 1));
      }
      SubProblem sub;
      sub.label = format_levels("epsilon", eps);
      sub.objective = [](const Scored& s) { return s.pareto[0]; };
      for (int k = 1; k < m; ++k) {
        const double level = eps[k - 1], scale = range[k];
        sub.extra_constraints.push_back(
            [k, level, scale](const Scored& s) { return (s.pareto[k] - level) / scale; });
      }
      solve(sub, best_start(opt, plan, sub, u0));
    }
  } else {
    for (const auto& w : simplex_lattice_weights(m, pp.points)) {
      if (out.interrupted) break;
      // The corners are the anchors, already solved.
      if (std::count(w.begin(), w.end(), 0.0) == m - 1) continue;
      SubProblem sub;
      sub.label = format_levels("chebyshev", w);
      const auto ideal = out.ideal, nadir = out.nadir;
      sub.objective = [w, ideal, nadir](const Scored& s) {
        return chebyshev(s.pareto, w, ideal, nadir);
      };
      solve(sub, best_start(opt, plan, sub, u0));
    }
  }

  // The front: the non-dominated feasible evaluations of the whole sweep.
  std::vector<std::vector<double>> points;
  std::vector<const HistoryRow*> rows;
  for (const auto& row : opt.history()) {
    if (row.run < first_run || !row.scored.feasible) continue;
    points.push_back(row.scored.pareto);
    rows.push_back(&row);
  }
  std::vector<int> keep = non_dominated(points);
  std::sort(keep.begin(), keep.end(), [&](int a, int b) {
    return points[a] < points[b] || (points[a] == points[b] && a < b);
  });
  std::vector<std::vector<double>> front;
  for (int i : keep) {
    out.front.push_back({rows[i]->evaluation, points[i], rows[i]->values, rows[i]->unit});
    front.push_back(points[i]);
  }
  // Reference: the nadir pushed out by 10 % of the range, so the extremes count.
  out.reference.resize(m);
  for (int k = 0; k < m; ++k) out.reference[k] = out.nadir[k] + 0.1 * range[k];
  out.hypervolume = front.empty() ? 0 : hypervolume(front, out.reference);
  out.knee = front.empty() ? -1 : knee_point(front);
  return out;
}

}  // namespace rpbc::optimize
