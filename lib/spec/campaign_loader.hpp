#pragma once
// The /campaign block of an experiment spec → an immutable CampaignPlan (schema-valid input:
// build_experiment has already filled the defaults and run the experiment's own checks).
#include <filesystem>
#include <vector>

#include "campaign/aggregate.hpp"
#include "campaign/campaign_plan.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::spec {

struct LoadedCampaign {
  campaign::CampaignPlan plan;
  std::vector<Check> campaign_checks;  // /campaign/checks, on the campaign's summary.json
};

LoadedCampaign build_campaign(const LoadedSpec& spec);

// What the aggregation of this campaign's samples file needs: the spec's name, seed, ρ and both
// sets of checks, for the rows in range.
campaign::AggregateInput aggregate_input(const LoadedSpec& spec, const LoadedCampaign& loaded,
                                         const std::filesystem::path& samples_csv,
                                         const campaign::SampleRange& range);

}  // namespace rpbc::spec
