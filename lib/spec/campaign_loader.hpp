#pragma once
// The /campaign block of an experiment spec → an immutable CampaignPlan (schema-valid input:
// build_experiment has already filled the defaults and run the experiment's own checks).
#include <vector>

#include "campaign/campaign_plan.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::spec {

struct LoadedCampaign {
  campaign::CampaignPlan plan;
  std::vector<Check> campaign_checks;  // /campaign/checks, on the campaign's summary.json
};

LoadedCampaign build_campaign(const LoadedSpec& spec);

}  // namespace rpbc::spec
