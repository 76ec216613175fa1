#include "sweep/single_run.hpp"

#include <cmath>

#include "campaign/run_metrics.hpp"
#include "io/json_output.hpp"
#include "io/optimize_report.hpp"
#include "io/run_report.hpp"
#include "sim/simulate.hpp"
#include "sweep/check_reason.hpp"

namespace rpbc::sweep {

PointResult run_single_point(const SweepPoint& point, const std::atomic<bool>* cancel) {
  const spec::LoadedSpec& spec = point.spec;
  const sim::Experiment& experiment = spec.experiment;
  PointResult out;
  sim::RunResult result = sim::simulate(experiment, nullptr, cancel);
  if (result.status == "cancelled") {
    out.cancelled = true;
    return out;
  }
  result.warnings.insert(result.warnings.begin(), spec.warnings.begin(), spec.warnings.end());
  nlohmann::json summary = io::summary_json(experiment, spec.plant, result);
  // A spec with an /optimize block: J as `rpbc simulate` reports it (cmd_simulate.cpp).
  if (spec.resolved.contains("optimize"))
    summary["objective"] = io::run_objective_json(point.objective, experiment, result, summary);
  const auto outcomes = io::evaluate_checks(summary, spec.checks);

  const auto pointers = campaign::metric_pointers(experiment);
  campaign::metric_values(summary, pointers, out.values);
  for (const auto& p : pointers) out.columns.push_back(p.substr(1));  // as samples.csv names it
  if (!result.ok) {
    out.status = "failed";
    out.reason = result.reason;
  } else if (const std::string failed = failed_checks_reason(outcomes); !failed.empty()) {
    out.status = "check_failed";
    out.reason = failed;
  }
  out.samples_ok = result.ok ? 1 : 0;
  out.samples_failed = result.ok ? 0 : 1;
  out.summary = std::move(summary);
  return out;
}

}  // namespace rpbc::sweep
