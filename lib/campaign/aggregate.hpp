#pragma once
// A campaign's aggregates, computed from its samples.csv alone: summary.json (per metric:
// mean, standard deviation, min, max, 5/50/95th percentiles, CVaR 95 %, the samples with the
// extreme values; failures by kind; ρ coverage), sensitivity.csv, and the checks. Because the
// single run, a resumed run and merged shards all end here from the same rows, they give the
// same bytes. The file is read in passes over groups of columns, so memory stays bounded.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "campaign/campaign_plan.hpp"
#include "io/junit.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::campaign {

struct AggregateInput {
  std::filesystem::path samples_csv;
  std::string name;
  std::uint64_t seed = 0;
  long total_samples = 0;  // of the whole campaign
  SampleRange range;       // the rows the file must hold, in order
  double rho = 0;
  // Per-run checks of the spec (/checks): must hold in every succeeded sample, i.e. on the
  // metric's max (for a max bound) or min (for a min bound).
  std::vector<spec::Check> run_checks;
  // Checks on the campaign summary itself (/campaign/checks), e.g. /metrics/…/p95.
  std::vector<spec::Check> campaign_checks;
  // Values per pass of the percentile computation; memory is about 16 bytes per value.
  long values_per_pass = 1L << 16;
};

struct Aggregate {
  nlohmann::json summary;  // summary.json without its "timing" block
  std::string sensitivity_csv;
  std::vector<io::CheckOutcome> outcomes;  // the checks, then "all samples succeeded"
  long completed = 0, failed = 0;
};

// Throws rpbc::UserError (naming `file`) when the file is missing rows, has rows out of
// order, or a malformed row.
Aggregate aggregate_samples(const AggregateInput& input);

// Checks, before any work, that every check names a metric the summary will have.
// Every failure category a sample can end in (sim::RunResult::failure and the campaign's own):
// /campaign/checks may bound /failures/<category>/count, 0 when none occurred.
const std::vector<std::string>& failure_categories();

void validate_campaign_checks(const SamplesLayout& layout, const std::vector<spec::Check>& run,
                              const std::vector<spec::Check>& campaign, const std::string& file);

}  // namespace rpbc::campaign
