#pragma once
// One campaign sample end to end: draw its plant and belt, simulate, extract the metrics.
// A failure of any kind (non-physical plant, solver error, divergence, an exception) is a
// failed record, never an abort of the campaign.
#include <atomic>

#include "campaign/campaign_plan.hpp"
#include "campaign/sample_draw.hpp"
#include "campaign/sample_record.hpp"
#include "sim/simulate.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::campaign {

SampleRecord run_sample(const CampaignPlan& plan, long index,
                        const std::atomic<bool>* cancel = nullptr);

// A failed record of sample `index` that has no draw (e.g. an exception escaped).
SampleRecord failed_record(const CampaignPlan& plan, long index, const std::string& failure,
                           const std::string& reason);

// What `rpbc simulate --sample i` reports as the plant of sample i.
spec::PlantInfo sample_plant_info(const CampaignPlan& plan, const SampleDraw& draw);

// The record of a finished simulation of sample `draw` (shared with the replay path).
SampleRecord sample_record(const CampaignPlan& plan, const SampleDraw& draw,
                           const sim::Experiment& experiment, const sim::RunResult& result);

}  // namespace rpbc::campaign
