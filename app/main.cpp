// rpbc command-line entry point: builds the CLI from app/commands.hpp and maps every outcome to
// the documented exit codes (0 ok, 2 bad input, 3 check failed, 70 internal error, 74 an
// output that could not be written).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>
#include <rpbc/version.hpp>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "model/model_loader.hpp"
#include "spec/error.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/name_hint.hpp"
#include "spec/semantic_checks.hpp"

namespace {

// `--progress jsonl` promises JSON on every stderr line, errors included. Read from argv
// itself, so that a parse error is said in JSON too.
bool jsonl_requested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--progress=jsonl" ||
        (arg == "--progress" && i + 1 < argc && std::string(argv[i + 1]) == "jsonl"))
      return true;
  }
  return false;
}

// One error line on stderr: "rpbc: <kind>: <text>", or its JSON object under jsonl.
void report_error(bool jsonl, const char* kind, const std::string& text, int exit_code) {
  if (jsonl)
    std::cerr << nlohmann::json{{"event",
                                 std::string(kind) == "error" ? "error" : "internal_error"},
                                {"message", text},
                                {"exit_code", exit_code}}
                     // A file name or argument need not be UTF-8: replace what is not.
                     .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
              << '\n';
  else
    std::cerr << "rpbc: " << kind << ": " << rpbc::cli::one_line(text) << '\n';
}

// The hint for a command line CLI11 refused: `sweep --vary /a=1,2 /b=3 SPEC` reads /b=3 as the
// spec and SPEC as a stray argument, so point at the axis that lacks its flag.
std::string parse_error_hint(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "sweep")
    for (int i = 2; i + 2 < argc; ++i) {
      const std::string next = argv[i + 2];
      if (std::string(argv[i]) == "--vary" && next.size() > 1 && next[0] == '/' &&
          next.find('=') != std::string::npos)
        return "each --vary takes one axis: write --vary before " + next;
    }
  return "rpbc --help, or rpbc COMMAND --help";
}

}  // namespace

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) then fails the write with EFBIG, which the writers report as
  // an output error (exit 74, temporary files removed), instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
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
  const bool jsonl = jsonl_requested(argc, argv);
  try {
    // CLI11 reads an unknown first word as a stray argument ("A subcommand is required"):
    // name it as the unknown command it is.
    if (argc > 1 && argv[1][0] != '-') {
      std::vector<std::string> commands;
      for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
      if (std::find(commands.begin(), commands.end(), argv[1]) == commands.end())
        throw rpbc::UserError(
            "", "", std::string("unknown command \"") + argv[1] + "\"",
            rpbc::spec::name_hint(argv[1], commands, "commands") + "; rpbc --help");
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; the rest is bad usage, said as
    // every other user error is.
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? rpbc::kExitOk : rpbc::kExitUserError;
    report_error(jsonl, "error",
                 std::string(e.what()) + " (hint: " + parse_error_hint(argc, argv) + ")",
                 rpbc::kExitUserError);
    return rpbc::kExitUserError;
  } catch (const rpbc::OutputError& e) {
    report_error(jsonl, "error", e.what(), rpbc::kExitOutputError);
    return rpbc::kExitOutputError;
  } catch (const rpbc::UserError& e) {
    report_error(jsonl, "error", e.what(), rpbc::kExitUserError);
    return rpbc::kExitUserError;
  } catch (const std::exception& e) {
    report_error(jsonl, "internal error", e.what(), rpbc::kExitInternalError);
    return rpbc::kExitInternalError;
  }
  // A report printed to a full disk is lost: say so rather than exit 0 (a closed pipe ends the
  // process with SIGPIPE before this).
  if (!std::cout.flush()) {
    // For the commands whose output is what they print, that is a failure; the others have
    // written their results, and keep their exit code.
    const bool printing = app.got_subcommand("schema") || app.got_subcommand("model") ||
                          app.got_subcommand("validate");
    const std::string text = "cannot write to standard output";
    if (printing) {
      report_error(jsonl, "error", text, rpbc::kExitUserError);
      if (ctx.exit_code == rpbc::kExitOk) return rpbc::kExitUserError;
    } else if (jsonl) {
      std::cerr << nlohmann::json{{"event", "warning"}, {"message", text}}.dump() << '\n';
    } else {
      std::cerr << "rpbc: warning: " << text << '\n';
    }
  }
  return ctx.exit_code;
}
