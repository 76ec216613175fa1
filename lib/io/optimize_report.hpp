#pragma once
// The files of rpbc optimize: history.csv (every evaluation), evaluations.jsonl (the cache of
// simulated outcomes that --resume reads back), pareto.csv, and best.json (a complete simulate
// spec with the chosen schedule).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "optimize/optimizer.hpp"
#include "optimize/pareto_sweep.hpp"

namespace rpbc::io {

std::vector<std::string> history_columns(const optimize::OptimizationPlan& plan);
std::string history_csv(const optimize::OptimizationPlan& plan,
                        const std::vector<optimize::HistoryRow>& rows);

// One line of evaluations.jsonl (with its newline), and its inverse; parse returns false on a
// line that is not one of `plan`'s (wrong sizes, not JSON).
std::string evaluation_line(const std::vector<double>& u, const optimize::CandidateOutcome& o);
bool parse_evaluation_line(std::string_view line, const optimize::OptimizationPlan& plan,
                           std::vector<double>& u, optimize::CandidateOutcome& o);

std::string pareto_csv(const optimize::OptimizationPlan& plan, const optimize::ParetoResult& r);
nlohmann::json pareto_summary(const optimize::OptimizationPlan& plan,
                              const optimize::ParetoResult& r);

// The scored terms and constraints of a row, keyed by name.
// The objective J of one run and its terms, as summary.json's "objective" (rpbc simulate and
// rpbc sweep of a spec with an /optimize block; J as rpbc optimize computes it for one plant).
nlohmann::json run_objective_json(const std::vector<optimize::Term>& terms,
                                  const sim::Experiment& experiment, const sim::RunResult& run,
                                  const nlohmann::json& summary);

nlohmann::json scored_json(const optimize::OptimizationPlan& plan, const optimize::HistoryRow& row);

// The spec with the schedule values `values` and every term's resolved scale written in, its
// relative paths rebased from spec_dir to out_dir: `rpbc simulate out_dir/best.json` runs it.
nlohmann::json best_spec(const nlohmann::json& resolved, const optimize::OptimizationPlan& plan,
                         const std::vector<double>& values, const std::filesystem::path& spec_dir,
                         const std::filesystem::path& out_dir);

}  // namespace rpbc::io
