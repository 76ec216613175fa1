#pragma once
// samples.csv.partial: a campaign's samples.csv while it grows, one row per finished sample
// (io::AppendLog, so a kill loses at most the row being written). Reopened for a resume, it
// keeps only the rows that are this campaign's next samples, index and seed, so a resumed
// campaign writes the same samples.csv as an uninterrupted one. `rpbc montecarlo --resume` and
// a resumed sweep's campaign point both read it here.
#include <filesystem>

#include "campaign/campaign_plan.hpp"
#include "io/append_log.hpp"

namespace rpbc::campaign {

inline constexpr const char* kSamplesPartial = "samples.csv.partial";

struct SamplesLog {
  io::AppendLog log;
  long failed_on_disk = 0;  // of the rows kept by a reopen, those of failed samples
};

// Creates `path` with the plan's header (also when a reopen finds it empty: killed before its
// header), or (reopen) keeps its rows of samples range.first,
// range.first + 1, … with their seeds; throws rpbc::UserError naming the first complete row
// that is not (a row from another campaign cannot come from a kill).
SamplesLog open_samples_log(const CampaignPlan& plan, const SampleRange& range,
                            const std::filesystem::path& path, bool reopen);

}  // namespace rpbc::campaign
