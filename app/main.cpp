// rpbc command-line entry point: builds the CLI from app/commands.hpp and maps every outcome to
// the documented exit codes (0 ok, 2 bad input, 3 check failed, 70 internal error).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <rpbc/version.hpp>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "spec/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rpbc: model, simulate and check controllers of robotic chains", "rpbc"};
  app.set_version_flag(
      "--version", std::string("rpbc ") + rpbc::kVersion + " (commit " + rpbc::kGitCommit + ")");
  app.require_subcommand(1);

  rpbc::cli::Context ctx;
  for (const auto add : rpbc::cli::kCommands) add(app, ctx);

  // Semantic checks (rpbc::spec::register_semantic_check) are registered here, before parsing,
  // by the modules that own them.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; the rest is bad usage.
    const int code = app.exit(e);
    return code == 0 ? rpbc::kExitOk : rpbc::kExitUserError;
  } catch (const rpbc::UserError& e) {
    std::cerr << "rpbc: error: " << rpbc::cli::one_line(e.what()) << '\n';
    return rpbc::kExitUserError;
  } catch (const std::exception& e) {
    std::cerr << "rpbc: internal error: " << rpbc::cli::one_line(e.what()) << '\n';
    return rpbc::kExitInternalError;
  }
  return ctx.exit_code;
}
