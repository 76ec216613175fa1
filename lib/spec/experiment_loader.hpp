#pragma once
// Experiment specs (schemas/spec.schema.json) → an immutable sim::Experiment. Parsing follows
// the schema (defaults are the schema's, filled before reading), then the semantic checks a
// schema cannot express: joint and point names exist, every joint has a gain and a reference,
// the target impedance is stable, A is Hurwitz. Every mistake is a UserError with file and
// JSON pointer.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/experiment.hpp"
#include "spec/error.hpp"

namespace rpbc::spec {

struct Check {
  std::string name;
  std::string metric;  // JSON pointer into summary.json
  bool has_max = false, has_min = false;
  double max = 0, min = 0;
};

struct PlantInfo {
  std::string kind;  // nominal, perturbed, explicit
  std::uint64_t seed = 0;
  int redraws = 0;           // non-physical draws rejected
  double relative_norm = 0;  // ‖Θ − Θ₀‖ / ‖Θ₀‖ attained
};

struct LoadedSpec {
  sim::Experiment experiment;
  nlohmann::json resolved;  // the spec with --set overrides and all defaults applied
  std::filesystem::path path;
  std::vector<std::string> overrides;  // the --set arguments applied to the file, in order
  std::vector<Check> checks;
  PlantInfo plant;
  std::vector<std::string> warnings;
  bool write_timeseries = true;
  // The file (with its overrides) says how a campaign perturbs the plant
  // (/campaign/perturbation); without it a campaign or a replay runs the schema's default,
  // which the commands say.
  bool has_campaign_perturbation = false;
};

// A checks array (schema-valid): bounds on the JSON pointers of a summary.
std::vector<Check> parse_checks(const nlohmann::json& list, const std::string& file,
                                const std::string& pointer);

// A schema error inside a map keyed by joint name ("missing required key k" at
// /controller/impedance/kne) is often a misspelt joint: the "no joint named" error then, if the
// spec's model is readable and has no such joint; otherwise e itself. Every command that checks
// a spec against its schema passes its error through this, so validate and a run agree.
UserError with_joint_name_hint(const nlohmann::json& doc, const std::filesystem::path& path,
                               const UserError& e);

// Validates a spec document (overrides applied) against the schema and builds it, with the path
// it came from (its label, and the directory relative paths resolve against); an error passes
// through with_joint_name_hint. The path and overrides of the result are the caller's to set.
LoadedSpec build_checked_experiment(const nlohmann::json& doc, const std::filesystem::path& path);

// Loads the file, applies `--set` overrides, validates and builds.
LoadedSpec load_experiment(const std::filesystem::path& path,
                           const std::vector<std::string>& overrides = {});

// Builds from a schema-valid document; relative paths resolve against base_dir.
LoadedSpec build_experiment(const nlohmann::json& doc, const std::string& file_label,
                            const std::filesystem::path& base_dir);

}  // namespace rpbc::spec
