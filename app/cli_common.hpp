#pragma once
// Helpers shared by the subcommands in app/cmd_*.cpp (see commands.hpp).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "spec/error.hpp"

namespace rpbc::spec {
struct LoadedSpec;
}

namespace rpbc::cli {

// State shared between main and the subcommand callbacks.
struct Context {
  int exit_code = kExitOk;  // what main returns when no exception escaped
};

// Adds the repeatable `--set /json/pointer=value` option to a subcommand.
CLI::Option* add_set_option(CLI::App& sub, std::vector<std::string>& sets);

// Loads a document, applies the --set overrides, checks that it is a `schema_name` document,
// validates it against that schema and runs its semantic checks; no defaults are filled in.
// Throws rpbc::UserError on any problem.
nlohmann::json load_spec_with_overrides(const std::filesystem::path& path,
                                        const std::vector<std::string>& sets,
                                        const std::string& schema_name);

// Schema validation plus semantic checks of an already loaded document. When the offending
// value came from one of `sets`, the error's hint says so.
void validate_document(const nlohmann::json& doc, const std::filesystem::path& path,
                       const std::string& schema_name, const std::vector<std::string>& sets = {});

// A CLI11 check for --out and other directory arguments: the empty string is refused.
const CLI::Validator& non_empty_path();

// Refuses an empty --seed (an unset variable), which would silently mean "the spec's seed".
const CLI::Validator& non_empty_seed();

// A CLI11 transform for integer options: decimal digits only (an optional '-'), leading zeros
// dropped, so that "010" is ten and not CLI11's octal eight; " 1", "+1", "0x10" are refused.
const CLI::Validator& decimal_integer();

// Checks a report path given with `option` (--junit) before any work, so that a bad one costs
// no run and leaves nothing behind: not empty, not a directory (nor `out_dir` itself, which the
// run may yet create), not one of the run's `inputs` (the spec and every file it reads), not
// one of the files `outputs` that the run writes into `out_dir`, not an existing file unless
// `force`, and in a writable directory, or in `out_dir` or a directory above it (which the run
// creates). `given`: the option was on the command line (an empty value is an error).
void check_report_path(const std::string& option, bool given, const std::string& path, bool force,
                       const std::filesystem::path& out_dir,
                       const std::vector<std::filesystem::path>& inputs,
                       const std::vector<std::string>& outputs);

// Refuses a run whose output `files` in `out_dir` would overwrite one of its `inputs` (a gait
// table named timeseries.csv inside --out, under --force).
void check_inputs_not_outputs(const std::filesystem::path& out_dir,
                              const std::vector<std::filesystem::path>& inputs,
                              const std::vector<std::string>& files);

// The warning of a campaign (or a replay of one) whose spec does not say how to perturb.
inline constexpr const char* kNoCampaignPerturbation =
    "the spec has no /campaign/perturbation: the default applies (the paper's 10 % model; "
    "the /campaign rows of docs/spec_reference.md)";

// At most this many worker threads (--threads): more is a mistake, not a machine.
inline constexpr int kMaxThreads = 1024;
// Throws UserError for a --threads value outside 0 (all hardware threads) … kMaxThreads.
void check_thread_count(int threads);

// --seed's text as the JSON integer it sets /campaign/seed to ("07" → "7"; "" stays ""). Throws
// UserError naming --seed unless `text` is empty or a decimal integer 0 … 2^53 − 1 (the
// schema's range of /campaign/seed: every such seed is exact in JSON).
std::string canonical_seed(const std::string& text);

// The message of an error as one line for stderr (control characters escaped).
std::string one_line(const std::string& text);

}  // namespace rpbc::cli
