#pragma once
// The fuzzed paths, from bytes to a validated, typed object, shared by the libFuzzer targets
// (tests/fuzz/fuzz_*.cpp, built with -DRPBC_FUZZ=ON and clang) and the regression test that
// replays every corpus file and every past finding in the normal suite
// (tests/test_fuzz_regressions.cpp). A user mistake must end as rpbc::UserError; any other
// exception, a crash, a sanitizer report or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>

#include "campaign/aggregate.hpp"
#include "io/run_report.hpp"
#include "model/model_loader.hpp"
#include "model/parameters.hpp"
#include "reference/gait_table.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/error.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/json_file.hpp"
#include "spec/schema.hpp"

namespace rpbc::fuzz {

// Relative paths in fuzzed specs resolve against experiments/, so the seed corpus (the shipped
// specs) reaches the model and gait files and the fuzzer explores from there.
inline std::filesystem::path experiments_dir() {
  return std::filesystem::path(RPBC_SOURCE_DIR) / "experiments";
}

inline void spec_input(std::string_view bytes) {
  try {
    const std::string label = "fuzz_spec.json";
    nlohmann::json doc = spec::parse_json_text(bytes, label);
    spec::validate_against_schema(doc, "spec", label);
    spec::LoadedSpec loaded = spec::build_experiment(doc, label, experiments_dir());
    loaded.path = label;
    io::validate_check_metrics(loaded);
    const spec::LoadedCampaign campaign = spec::build_campaign(loaded);
    campaign::validate_campaign_checks(campaign.plan.layout, loaded.checks,
                                       campaign.campaign_checks, label);
  } catch (const UserError&) {
  }
}

inline void model_input(std::string_view bytes) {
  try {
    const std::string label = "fuzz_model.json";
    nlohmann::json doc = spec::parse_json_text(bytes, label);
    spec::validate_against_schema(doc, "model", label);
    const model::Model m = model::build_model(doc, label);
    (void)model::make_parameterization(m);
  } catch (const UserError&) {
  }
}

inline void gait_csv_input(std::string_view bytes) {
  try {
    std::istringstream in{std::string(bytes)};
    (void)reference::parse_gait_csv(in, "fuzz_gait.csv");
  } catch (const UserError&) {
  }
}

}  // namespace rpbc::fuzz
