#pragma once
// One sweep point as `rpbc montecarlo` runs it: its samples on the campaign runner (parallel
// inside the point, delivered in index order), then samples.csv, summary.json,
// sensitivity.csv and manifest.json in the point's directory, exactly as montecarlo writes
// them, and the row of sweep.csv from the campaign summary's statistics.
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "campaign/aggregate.hpp"
#include "sweep/point_result.hpp"
#include "sweep/sweep_points.hpp"

namespace rpbc::sweep {

// The statistics of each metric in sweep.csv, in this order: columns <metric>.<statistic>.
inline constexpr const char* kCampaignStatistics[] = {"count", "mean", "std", "min",   "max",
                                                      "p5",    "p50",  "p95", "cvar95"};

struct CampaignPointOptions {
  int threads = 1;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(bool failed)> sample_done;  // progress, from one thread at a time
  // A resume: continue the samples.csv.partial in the point's directory (rpbc montecarlo
  // --resume's rules), and report the samples kept there (and how many of them failed).
  bool resume = false;
  std::function<void(long kept, long failed)> samples_on_disk;
  std::function<void(const std::string& text)> note;  // e.g. why a resume starts a point over
};

// A campaign point's identity while it runs (io::campaign_identity, as its manifest.json's
// "campaign"): a resume continues its samples only under the same identity.
inline constexpr const char* kPointIdentity = "campaign.partial.json";

// Writes into `dir`, which is emptied first unless a resume continues its samples (same
// identity); the samples go to samples.csv.partial as they finish, renamed to samples.csv when
// all are done, so a cancelled point leaves its finished samples for a resume.
PointResult run_campaign_point(const SweepPoint& point, const std::filesystem::path& dir,
                               const CampaignPointOptions& options);

// The point's row from its campaign's aggregate: the statistics, the sample counts, and the
// status (failed samples first, then the checks). run_campaign_point ends here too.
PointResult campaign_point_result(const SweepPoint& point, const campaign::Aggregate& aggregate);

// A point an interrupted sweep finished (its manifest.json, written last, is in `dir`): the
// aggregate of its samples.csv, or nothing if the point is not finished.
std::optional<PointResult> finished_campaign_point(const SweepPoint& point,
                                                   const std::filesystem::path& dir);

}  // namespace rpbc::sweep
