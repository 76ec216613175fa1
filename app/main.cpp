// rpbc command-line entry point: builds the CLI from app/commands.hpp and maps every outcome to
// the documented exit codes (0 ok, 2 bad input, 3 check failed, 70 internal error).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <rpbc/version.hpp>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "model/model_loader.hpp"
#include "spec/error.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/semantic_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rpbc: model, simulate and check controllers of robotic chains", "rpbc"};
  app.set_version_flag(
      "--version", std::string("rpbc ") + rpbc::kVersion + " (commit " + rpbc::kGitCommit + ")");
  app.require_subcommand(1);

  rpbc::cli::Context ctx;
  for (const auto add : rpbc::cli::kCommands) add(app, ctx);

  // Semantic checks: what a schema cannot express, run by `rpbc validate` after the schema.
  rpbc::spec::register_semantic_check("model", &rpbc::model::check_model_semantics);
  rpbc::spec::register_semantic_check(
      "spec", [](const nlohmann::json& doc, const std::filesystem::path& file) {
        // Building the experiment runs every check: names, gains, reference, plant, preload.
        (void)rpbc::spec::build_experiment(doc, file.string(), file.parent_path());
      });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; the rest is bad usage, said as
    // every other user error is.
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? rpbc::kExitOk : rpbc::kExitUserError;
    std::cerr << "rpbc: error: " << rpbc::cli::one_line(e.what())
              << " (hint: rpbc --help, or rpbc COMMAND --help)\n";
    return rpbc::kExitUserError;
  } catch (const rpbc::UserError& e) {
    std::cerr << "rpbc: error: " << rpbc::cli::one_line(e.what()) << '\n';
    return rpbc::kExitUserError;
  } catch (const std::exception& e) {
    std::cerr << "rpbc: internal error: " << rpbc::cli::one_line(e.what()) << '\n';
    return rpbc::kExitInternalError;
  }
  return ctx.exit_code;
}
