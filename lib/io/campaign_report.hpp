#pragma once
// The reports of a finished campaign (or of merged shards), all derived from samples.csv:
// summary.json (the aggregates plus a "timing" block, the one part that varies between runs),
// sensitivity.csv, manifest.json (identity, provenance, file hashes) and an optional JUnit
// report; each written atomically, manifest.json last, so its presence marks a finished
// campaign.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "campaign/aggregate.hpp"

namespace rpbc::io {

struct CampaignTiming {
  double wall_time_s = 0;     // of the sampling (this invocation, or the sum over shards)
  long samples_computed = 0;  // samples simulated in that time
  int threads = 1;
};

// manifest must hold the campaign's identity; the file hashes and timing are added here.
campaign::Aggregate write_campaign_reports(const std::filesystem::path& dir,
                                           const campaign::AggregateInput& input,
                                           const CampaignTiming& timing, nlohmann::json manifest,
                                           const std::string& junit_file);

// True when dir/file hashes to the SHA-256 that manifest.json recorded for it
// (/files/<file>/sha256); false when none is recorded. Throws UserError if the file cannot be
// read. The check that a finished campaign's files are the ones it finished with.
bool matches_manifest_hash(const std::filesystem::path& dir, const nlohmann::json& manifest,
                           const std::string& file);

// The files a resolved spec reads (the model, the gait CSV if any), resolved against spec_dir.
std::vector<std::filesystem::path> input_file_paths(const nlohmann::json& resolved_spec,
                                                    const std::filesystem::path& spec_dir);

// SHA-256 of the files a resolved spec reads (the model and the gait CSV, paths relative to
// spec_dir): what a spec's own hash does not pin.
// With null_if_unreadable, a file that cannot be read gets null instead of a UserError.
nlohmann::json input_file_hashes(const nlohmann::json& resolved_spec,
                                 const std::filesystem::path& spec_dir,
                                 bool null_if_unreadable = false);

// The campaign's identity: equal identities mean the same samples. It holds the resolved
// spec's hash, the contents' hashes of the files it reads (model, gait CSV: a path says
// nothing about what is in it), the build (version, commit, compiler), the seed, the sample
// count, the shard (1-based) and the samples.csv columns.
nlohmann::json campaign_identity(const nlohmann::json& resolved_spec,
                                 const std::filesystem::path& spec_dir, std::uint64_t seed,
                                 long samples, int shard, int shard_count,
                                 const campaign::SampleRange& range,
                                 const std::string& header_line);

}  // namespace rpbc::io
