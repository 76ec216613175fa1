#include "sweep/single_run.hpp"

#include <cmath>

#include "campaign/run_metrics.hpp"
#include "io/json_output.hpp"
#include "io/junit.hpp"
#include "io/optimize_report.hpp"
#include "io/run_report.hpp"
#include "sim/simulate.hpp"
#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "sweep/check_reason.hpp"

namespace rpbc::sweep {

SinglePointRun run_single_point(const SweepPoint& point, const std::atomic<bool>* cancel) {
  const spec::LoadedSpec& spec = point.spec;
  const sim::Experiment& experiment = spec.experiment;
  SinglePointRun out;
  sim::RunResult result = sim::simulate(experiment, nullptr, cancel);
  if (result.status == "cancelled") {
    out.result.cancelled = true;
    return out;
  }
  result.warnings.insert(result.warnings.begin(), spec.warnings.begin(), spec.warnings.end());
  nlohmann::json summary = io::summary_json(experiment, spec.plant, result);
  // A spec with an /optimize block: J as `rpbc simulate` reports it (cmd_simulate.cpp).
  if (point.has_objective)
    summary["objective"] = io::run_objective_json(point.objective, experiment, result, summary);
  out.result = single_point_result(point, summary);
  out.summary = std::move(summary);
  return out;
}

PointResult single_point_result(const SweepPoint& point, nlohmann::json& summary) {
  PointResult out;
  // Re-evaluating the checks of a summary read back rewrites its "checks" with the same list.
  const auto outcomes = io::evaluate_checks(summary, point.spec.checks);
  const auto pointers = campaign::metric_pointers(point.spec.experiment);
  campaign::metric_values(summary, pointers, out.values);
  for (const auto& p : pointers) out.columns.push_back(p.substr(1));  // as samples.csv names it
  const bool ok = summary.at("status") == "ok";
  if (!ok) {
    out.status = "failed";
    out.reason = summary.at("reason").get<std::string>();
  } else if (const std::string failed = failed_checks_reason(outcomes); !failed.empty()) {
    out.status = "check_failed";
    out.reason = failed;
  }
  out.outcomes = io::run_cases(outcomes, summary.at("status").get<std::string>(),
                               summary.value("reason", std::string()));
  out.samples_ok = ok ? 1 : 0;
  out.samples_failed = ok ? 0 : 1;
  out.has_summary = true;
  return out;
}

PointResult failed_point_result(const std::string& reason) {
  PointResult out;
  out.status = "failed";
  out.reason = reason;
  out.samples_failed = 1;
  out.outcomes = io::run_cases({}, out.status, reason);
  return out;
}

std::optional<PointResult> finished_single_point(const SweepPoint& point,
                                                 const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "summary.json";
  if (!std::filesystem::exists(file)) return std::nullopt;
  nlohmann::json summary = spec::load_json_file(file);
  try {
    return single_point_result(point, summary);
  } catch (const nlohmann::json::exception& e) {
    // Edited or foreign: a user's file, not a bug.
    throw UserError(file.string(), "", std::string("not a run summary of this point: ") + e.what(),
                    "delete it to run the point again, or start the sweep over with --force");
  }
}

}  // namespace rpbc::sweep
