#include "io/campaign_report.hpp"

#include <utility>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/json_output.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"
#include "spec/error.hpp"

namespace rpbc::io {

campaign::Aggregate write_campaign_reports(const std::filesystem::path& dir,
                                           const campaign::AggregateInput& input,
                                           const CampaignTiming& timing, nlohmann::json manifest,
                                           const std::string& junit_file) {
  campaign::Aggregate agg = campaign::aggregate_samples(input);
  agg.summary["timing"] = {
      {"wall_time_s", timing.wall_time_s},
      {"samples_computed", timing.samples_computed},
      {"samples_per_second",
       timing.wall_time_s > 0 ? timing.samples_computed / timing.wall_time_s : 0.0},
      {"threads", timing.threads}};
  const std::string summary_text = dump_json(agg.summary);
  // All written before any replaces an older report (a full disk leaves those whole), the
  // manifest renamed last.
  StagedFiles staged;
  staged.add(dir / "sensitivity.csv", agg.sensitivity_csv);
  staged.add(dir / "summary.json", summary_text);
  manifest["wall_time_s"] = timing.wall_time_s;
  manifest["threads"] = timing.threads;
  manifest["samples_computed"] = timing.samples_computed;  // for reports written again later
  manifest["provenance"] = provenance();
  manifest["files"] = {{"samples.csv", {{"sha256", sha256_file_hex(dir / "samples.csv")}}},
                       {"sensitivity.csv", {{"sha256", sha256_hex(agg.sensitivity_csv)}}},
                       {"summary.json", {{"sha256", sha256_hex(summary_text)}}}};
  if (!junit_file.empty())
    staged.add(junit_file, junit_xml(input.name, agg.outcomes, timing.wall_time_s));
  staged.add(dir / "manifest.json", dump_json(manifest));
  staged.commit();
  return agg;
}

bool matches_manifest_hash(const std::filesystem::path& dir, const nlohmann::json& manifest,
                           const std::string& file) {
  // Looked up by key, not by JSON pointer: a file under a folder ("points/0/summary.json") is
  // one key of /files.
  if (!manifest.contains("files") || !manifest["files"].is_object()) return false;
  const auto entry = manifest["files"].find(file);
  return entry != manifest["files"].end() && entry->is_object() && entry->contains("sha256") &&
         (*entry)["sha256"].is_string() &&
         (*entry)["sha256"].get<std::string>() == sha256_file_hex(dir / file);
}

namespace {

// (key, path) of each file a resolved spec reads: the one list behind input_file_paths and
// input_file_hashes.
std::vector<std::pair<std::string, std::filesystem::path>> spec_input_files(
    const nlohmann::json& resolved_spec, const std::filesystem::path& spec_dir) {
  auto resolve = [&](const std::string& relative) {
    const std::filesystem::path p(relative);
    return p.is_absolute() ? p : spec_dir / p;
  };
  // (A sweep's base document may be incomplete until its --vary values are in: read what is.)
  std::vector<std::pair<std::string, std::filesystem::path>> files;
  if (resolved_spec.contains("model") && resolved_spec["model"].is_string())
    files.emplace_back("model", resolve(resolved_spec["model"].get<std::string>()));
  if (resolved_spec.contains("reference") && resolved_spec["reference"].is_object()) {
    const auto& ref = resolved_spec["reference"];
    if (ref.contains("gait_csv") && ref["gait_csv"].is_string())
      files.emplace_back("gait_csv", resolve(ref["gait_csv"].get<std::string>()));
  }
  return files;
}

}  // namespace

std::vector<std::filesystem::path> input_file_paths(const nlohmann::json& resolved_spec,
                                                    const std::filesystem::path& spec_dir) {
  std::vector<std::filesystem::path> paths;
  for (const auto& [key, path] : spec_input_files(resolved_spec, spec_dir)) paths.push_back(path);
  return paths;
}

nlohmann::json input_file_hashes(const nlohmann::json& resolved_spec,
                                 const std::filesystem::path& spec_dir, bool null_if_unreadable) {
  nlohmann::json inputs = nlohmann::json::object();
  for (const auto& [key, path] : spec_input_files(resolved_spec, spec_dir)) {
    try {
      inputs[key] = sha256_file_hex(path);
    } catch (const UserError&) {
      if (!null_if_unreadable) throw;
      inputs[key] = nullptr;
    }
  }
  return inputs;
}

nlohmann::json campaign_identity(const nlohmann::json& resolved_spec,
                                 const std::filesystem::path& spec_dir, std::uint64_t seed,
                                 long samples, int shard, int shard_count,
                                 const campaign::SampleRange& range,
                                 const std::string& header_line) {
  const nlohmann::json inputs = input_file_hashes(resolved_spec, spec_dir);
  return {{"resolved_spec_sha256", sha256_hex(compact_json(resolved_spec))},
          {"inputs_sha256", inputs},
          {"build", provenance()},
          {"seed", seed},
          {"samples", samples},
          {"shard", {{"index", shard}, {"count", shard_count}}},
          {"range", {{"first", range.first}, {"end", range.end}}},
          {"samples_header_sha256", sha256_hex(header_line)}};
}

}  // namespace rpbc::io
