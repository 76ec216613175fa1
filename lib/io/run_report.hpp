#pragma once
// The reports of one simulate run: summary.json (deterministic: same spec and seed, same
// bytes), manifest.json (provenance, timing, file hashes) and the checks' verdicts.
#include <nlohmann/json.hpp>
#include <vector>

#include "io/junit.hpp"
#include "sim/run_result.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::io {

nlohmann::json summary_json(const spec::LoadedSpec& spec, const sim::RunResult& result);
nlohmann::json summary_json(const sim::Experiment& experiment, const spec::PlantInfo& plant,
                            const sim::RunResult& result);

// A result with the experiment's shape (joints, contact points, IC joints) and zero values:
// its summary has every metric pointer a run of this experiment will have.
sim::RunResult skeleton_result(const sim::Experiment& experiment);

// Evaluates each check against the summary; writes the verdicts into summary["checks"].
std::vector<CheckOutcome> evaluate_checks(nlohmann::json& summary,
                                          const std::vector<spec::Check>& checks);

// Throws UserError when a check names a metric the summary does not have: run before any work.
void validate_check_metrics(const spec::LoadedSpec& spec);

// The spec file and the files it reads (model, gait CSV): the inputs a report may not replace.
std::vector<std::filesystem::path> spec_input_files(const spec::LoadedSpec& spec);

struct WrittenFile {
  std::string name;
  std::string sha256;
};

nlohmann::json manifest_json(const spec::LoadedSpec& spec, const sim::RunResult& result,
                             const std::string& started_utc, const std::vector<WrittenFile>& files);

}  // namespace rpbc::io
