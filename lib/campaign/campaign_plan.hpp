#pragma once
// A Monte Carlo campaign, fully resolved and immutable: the nominal experiment every sample
// perturbs, the uncertainty, the master seed and the sample count, and the layout of its
// samples.csv. Built by spec/campaign_loader.hpp; shared read-only by every worker thread.
#include <cstdint>

#include "campaign/samples_file.hpp"
#include "campaign/uncertainty.hpp"
#include "sim/experiment.hpp"

namespace rpbc::campaign {

struct CampaignPlan {
  sim::Experiment base;  // the controller's ρ already set as the campaign asks
  Uncertainty uncertainty;
  std::uint64_t seed = 1;
  long samples = 100;
  SamplesLayout layout;
};

// Samples [first, end) of shard `k` (1-based) of `count`: contiguous, disjoint, covering all.
struct SampleRange {
  long first = 0, end = 0;
};
inline SampleRange shard_range(long samples, int k, int count) {
  return {samples * (k - 1) / count, samples * k / count};
}

}  // namespace rpbc::campaign
