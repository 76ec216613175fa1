#pragma once
// Helpers shared by the subcommands in app/cmd_*.cpp (see commands.hpp).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "spec/error.hpp"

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

// The message of an error as one line for stderr (control characters escaped).
std::string one_line(const std::string& text);

}  // namespace rpbc::cli
