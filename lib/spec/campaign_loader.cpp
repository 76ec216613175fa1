#include "spec/campaign_loader.hpp"

#include "campaign/run_metrics.hpp"
#include "campaign/sample_draw.hpp"
#include "spec/error.hpp"

namespace rpbc::spec {

LoadedCampaign build_campaign(const LoadedSpec& spec) {
  const std::string file = spec.path.string();
  const nlohmann::json& c = spec.resolved.at("campaign");
  LoadedCampaign out;
  campaign::CampaignPlan& plan = out.plan;
  plan.base = spec.experiment;
  plan.samples = c["samples"].get<long>();
  plan.seed = c["seed"].get<std::uint64_t>();

  campaign::Uncertainty& u = plan.uncertainty;
  const auto& p = c["perturbation"];
  const std::string model = p["model"];
  u.model = model == "paper"  ? campaign::PerturbationModel::Paper
            : model == "base" ? campaign::PerturbationModel::Base
                              : campaign::PerturbationModel::Physical;
  u.relative = p["relative"];
  u.direction = p["direction"] == "sphere" ? campaign::PerturbationDirection::Sphere
                                           : campaign::PerturbationDirection::ScaledGaussian;
  u.distribution = p["distribution"] == "gaussian" ? campaign::Distribution::Gaussian
                                                   : campaign::Distribution::Uniform;
  u.physical = {p["physical"]["mass"], p["physical"]["com"], p["physical"]["inertia"],
                p["physical"]["friction"]};
  u.max_redraws = p["max_redraws"];
  const auto& env = c["environment"];
  u.environment = {env["stiffness_relative"], env["friction_relative"], env["belt_speed_relative"]};
  const bool belt = !spec.experiment.environment.points.empty();
  if (!belt && (u.environment.stiffness_relative > 0 || u.environment.friction_relative > 0 ||
                u.environment.belt_speed_relative > 0))
    throw UserError(file, "/campaign/environment",
                    "the belt is perturbed but the experiment has no contact",
                    "set the relative perturbations to 0 or use /environment/kind belt");

  // ρ enters the robust term only (no derived gain depends on it), so it is set in place; the
  // rest of the controller, its schedule included, stays as built.
  if (c["rho"] == "from_perturbation")
    plan.base.controller.config.rho = u.relative * plan.base.controller.theta0.norm();
  plan.layout.factors = campaign::factor_names(plan.base, u);
  plan.layout.metrics = campaign::metric_pointers(plan.base);
  out.campaign_checks = parse_checks(c["checks"], file, "/campaign/checks");
  return out;
}

campaign::AggregateInput aggregate_input(const LoadedSpec& spec, const LoadedCampaign& loaded,
                                         const std::filesystem::path& samples_csv,
                                         const campaign::SampleRange& range) {
  const campaign::CampaignPlan& plan = loaded.plan;
  return {samples_csv, spec.experiment.name,
          plan.seed,   plan.samples,
          range,       plan.base.controller.config.rho,
          spec.checks, loaded.campaign_checks};
}

}  // namespace rpbc::spec
