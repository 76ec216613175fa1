#pragma once
// The subcommands of `rpbc`. To add one, say `rpbc simulate`:
//   1. Create app/cmd_simulate.cpp defining
//        void add_simulate_command(CLI::App& root, Context& ctx);
//      which calls root.add_subcommand("simulate", "..."), declares its options (keep their
//      storage in a std::shared_ptr captured by the callback; cli::add_set_option adds --set)
//      and sets a callback that does the work and stores the exit code in ctx.exit_code.
//   2. Declare the function below and add it to kCommands (the order is the --help order).
// Errors in the user's input are thrown as rpbc::UserError; main prints them and exits 2, so a
// callback only sets ctx.exit_code for other outcomes (e.g. kExitCheckFailed).
#include <CLI/CLI.hpp>

#include "cli_common.hpp"

namespace rpbc::cli {

void add_validate_command(CLI::App& root, Context& ctx);
void add_schema_command(CLI::App& root, Context& ctx);
void add_model_command(CLI::App& root, Context& ctx);
void add_simulate_command(CLI::App& root, Context& ctx);
void add_montecarlo_command(CLI::App& root, Context& ctx);
void add_merge_command(CLI::App& root, Context& ctx);
void add_optimize_command(CLI::App& root, Context& ctx);
void add_sweep_command(CLI::App& root, Context& ctx);

using AddCommand = void (*)(CLI::App& root, Context& ctx);
inline constexpr AddCommand kCommands[] = {
    &add_simulate_command, &add_montecarlo_command, &add_sweep_command,    &add_merge_command,
    &add_optimize_command, &add_model_command,      &add_validate_command, &add_schema_command,
};

}  // namespace rpbc::cli
