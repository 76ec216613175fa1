#include "campaign/sample_runner.hpp"

#include <cmath>

#include "campaign/random.hpp"
#include "campaign/run_metrics.hpp"
#include "io/run_report.hpp"

namespace rpbc::campaign {

namespace {
// Reasons are one line in samples.csv.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

void identify(const CampaignPlan& plan, const SampleDraw& draw, SampleRecord& r) {
  r.index = draw.index;
  r.seed = draw.seed;
  r.redraws = draw.redraws;
  r.factors = draw.factors;
  r.factors.resize(plan.layout.factors.size(), NAN);
  r.metrics.assign(plan.layout.metrics.size(), NAN);
  const ParamVector& theta0 = plan.base.controller.theta0;
  if (draw.physical) {
    const double distance = (draw.plant.theta - theta0).norm();
    r.plant_relative_norm = distance / theta0.norm();
    // Relative slack for the paper model, whose ‖Θ̃‖ equals ρ up to rounding.
    r.within_rho = distance <= plan.base.controller.config.rho * (1 + 1e-12);
  } else {
    r.plant_relative_norm = NAN;
  }
}
}  // namespace

spec::PlantInfo sample_plant_info(const CampaignPlan& plan, const SampleDraw& draw) {
  spec::PlantInfo info;
  info.kind = "campaign_sample";
  info.seed = draw.seed;
  info.redraws = draw.redraws;
  const ParamVector& theta0 = plan.base.controller.theta0;
  // A plant never drawn (non_physical_plant) has no distance: NaN, null in summary.json.
  info.relative_norm =
      draw.physical ? (draw.plant.theta - theta0).norm() / theta0.norm() : std::nan("");
  return info;
}

SampleRecord sample_record(const CampaignPlan& plan, const SampleDraw& draw,
                           const sim::Experiment& experiment, const sim::RunResult& result) {
  SampleRecord r;
  identify(plan, draw, r);
  r.cancelled = result.status == "cancelled";
  if (!result.ok) {
    r.status = "failed";
    r.failure = result.failure.empty() ? "failed" : result.failure;
    r.reason = one_line(result.reason);
    return r;
  }
  const nlohmann::json summary =
      io::summary_json(experiment, sample_plant_info(plan, draw), result);
  metric_values(summary, plan.layout.metrics, r.metrics);
  return r;
}

SampleRecord run_sample(const CampaignPlan& plan, long index, const std::atomic<bool>* cancel) {
  SampleDraw draw;
  try {
    draw = draw_sample(plan.base, plan.uncertainty, plan.seed, index);
    if (!draw.physical) {
      SampleRecord r;
      identify(plan, draw, r);
      r.status = "failed";
      r.failure = "non_physical_plant";
      r.reason = one_line("no physical plant in " + std::to_string(draw.redraws + 1) +
                          " draws (last: " + draw.rejection + ")");
      return r;
    }
    const sim::Experiment e = sample_experiment(plan.base, draw);
    const sim::RunResult result = sim::simulate(e, nullptr, cancel);
    return sample_record(plan, draw, e, result);
  } catch (const std::exception& ex) {
    // A bug, not a user error: recorded loudly, and the other samples still run. A plant that
    // was drawn keeps its distance and ρ verdict in the record (and in /plants).
    const std::string reason = std::string("internal error: ") + ex.what();
    if (!(draw.index == index && draw.physical))
      return failed_record(plan, index, "internal_error", reason);
    SampleRecord r;
    identify(plan, draw, r);
    r.status = "failed";
    r.failure = "internal_error";
    r.reason = one_line(reason);
    return r;
  }
}

SampleRecord failed_record(const CampaignPlan& plan, long index, const std::string& failure,
                           const std::string& reason) {
  SampleDraw draw;
  draw.index = index;
  draw.seed = RandomStream::sample_seed(plan.seed, static_cast<std::uint64_t>(index));
  SampleRecord r;
  identify(plan, draw, r);
  r.status = "failed";
  r.failure = failure;
  r.reason = one_line(reason);
  return r;
}

}  // namespace rpbc::campaign
