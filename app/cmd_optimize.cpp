// `rpbc optimize SPEC.json --out DIR`: NLopt chooses the schedule's (I, b, k) values to minimise
// the spec's /optimize objective, on the spec's plant or on an ensemble of perturbed plants,
// optionally as a Pareto front (--pareto). Every simulated evaluation is appended to
// evaluations.partial.jsonl as it finishes, so --resume replays them instead of simulating
// again; history.csv, summary.json, best.json (and pareto.csv) are written atomically at the end.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "interrupt.hpp"
#include "io/append_log.hpp"
#include "io/atomic_file.hpp"
#include "io/campaign_report.hpp"
#include "io/json_output.hpp"
#include "io/optimize_report.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/run_report.hpp"
#include "io/sha256.hpp"
#include "optimize/pareto_sweep.hpp"
#include "spec/json_file.hpp"
#include "spec/optimize_loader.hpp"
#include "spec/overrides.hpp"

namespace rpbc::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kLogPartial = "evaluations.partial.jsonl";
constexpr const char* kLog = "evaluations.jsonl";

struct OptimizeOptions {
  std::string spec_file, out_dir;
  std::vector<std::string> sets;
  int threads = 0;
  long max_evaluations = 0;
  bool resume = false, force = false, pareto = false, evaluate_only = false, quiet = false;
};

// What identifies the evaluations of a run: the resolved spec without the stopping settings
// (a resumed run may be given a larger budget).
std::string identity_header(const nlohmann::json& resolved, const fs::path& spec_dir, bool pareto) {
  // A cached outcome depends on the plants, the schedule's fixed part, the decision vector and
  // the terms, not on how NLopt searches: the search and stopping settings may change.
  nlohmann::json id = resolved;
  for (const char* key : {"max_evaluations", "max_time_s", "ftol_rel", "xtol_rel", "algorithm",
                          "local_algorithm", "seed", "initial_step", "population"})
    id["optimize"].erase(key);
  if (id["optimize"].contains("pareto")) {
    id["optimize"]["pareto"].erase("max_evaluations");
    if (!pareto) id["optimize"].erase("pareto");  // its objectives are not computed then
  }
  // The files it reads count too: a changed model must not reuse the old model's outcomes.
  id["inputs_sha256"] = io::input_file_hashes(resolved, spec_dir);
  return nlohmann::json{{"rpbc_evaluations", "1"},
                        {"spec_sha256", io::sha256_hex(io::compact_json(id))}}
             .dump() +
         "\n";
}

// The first line of a file ("" when it cannot be read).
std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line + "\n";
}

int run_optimize(const OptimizeOptions& o) {
  std::vector<std::string> sets = o.sets;
  if (o.max_evaluations > 0) {
    // The flag sets a field of the spec's /optimize block; without one, say that, rather than
    // "missing key variables" in a block the flag's override created.
    const bool set_by_user = std::any_of(sets.begin(), sets.end(), [](const std::string& a) {
      return a.rfind("/optimize=", 0) == 0 || a.rfind("/optimize/", 0) == 0;
    });
    if (!set_by_user && !spec::load_json_file(o.spec_file).contains("optimize"))
      throw UserError(o.spec_file, "", "no /optimize block",
                      "--max-evaluations sets that block's max_evaluations; see docs/optimize.md");
    sets.push_back("/optimize/max_evaluations=" + std::to_string(o.max_evaluations));
    // Under --pareto the budget that counts is each sub-problem's: the flag sets that one too.
    if (o.pareto) {
      nlohmann::json doc = spec::load_json_file(o.spec_file);
      spec::apply_overrides(doc, o.sets, "--set");
      if (doc.contains("optimize") && doc["optimize"].is_object() &&
          doc["optimize"].contains("pareto") && doc["optimize"]["pareto"].is_object())
        sets.push_back("/optimize/pareto/max_evaluations=" + std::to_string(o.max_evaluations));
    }
  }
  const spec::LoadedSpec spec = spec::load_experiment(o.spec_file, sets);
  // The metric terms' pointers, and the checks that `rpbc simulate best.json` will apply.
  io::validate_check_metrics(spec);
  optimize::OptimizationPlan plan = spec::build_optimization(spec);
  if (o.pareto && !plan.pareto)
    throw UserError(spec.path.string(), "/optimize", "--pareto needs /optimize/pareto");
  if (!o.pareto) plan.pareto.reset();
  spec::validate_for_run(plan, spec.path.string());
  check_thread_count(o.threads);
  const int threads = o.threads > 0
                          ? o.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const fs::path out = o.out_dir.empty()
                           ? fs::path("results") / (spec.experiment.name + "_optimize")
                           : fs::path(o.out_dir);
  // The Pareto files too without --pareto: --force must not leave an earlier front beside a
  // plain run's results.
  std::vector<std::string> files{"history.csv",        "summary.json", "best.json",
                                 "manifest.json",      kLog,           "pareto.csv",
                                 "pareto_summary.json"};
  if (!o.resume) files.push_back(kLogPartial);
  // --resume continues an optimisation, so the directory must hold one (or nothing yet).
  std::error_code ec;
  if (o.resume && fs::is_directory(out, ec) && !fs::is_empty(out, ec) && !fs::exists(out / kLog) &&
      !fs::exists(out / kLogPartial))
    throw UserError(
        out.string(), "",
        "not an optimisation directory: it holds no " + std::string(kLog) + " or " + kLogPartial,
        "use another --out, or drop --resume");
  // An interrupted run's evaluations are worth keeping: say how, before the generic refusal.
  if (!o.resume && !o.force && fs::exists(out / kLogPartial, ec))
    throw UserError(out.string(), "",
                    "an interrupted optimisation is here (" + std::string(kLogPartial) + ")",
                    "continue it with --resume (the same command), or start over with --force");
  io::prepare_output_dir(out, o.force || o.resume, o.resume ? std::vector<std::string>{} : files,
                         "optimize");
  // --force starts afresh: the old results must not sit next to a new, unfinished run.
  if (o.force)
    for (const auto& f : files) fs::remove(out / f);
  for (const auto& w : spec.warnings) std::cerr << "rpbc: warning: " << w << '\n';

  // The evaluation cache: what a previous run of the same spec simulated.
  optimize::EvaluationCache cache;
  const std::string header =
      identity_header(spec.resolved, spec.path.parent_path(), plan.pareto.has_value());
  if (o.resume && !fs::exists(out / kLogPartial) && fs::exists(out / kLog)) {
    // A finished run continues only if it is this one; checked before anything is touched.
    if (first_line(out / kLog) != header)
      throw UserError((out / kLog).string(), "",
                      "these evaluations were made with a different spec (or --pareto setting)",
                      "use another --out, or --force to start afresh");
    // Every line whole and this run's, also before anything is touched.
    io::AppendLog::check(
        out / kLog, header,
        [&](std::string_view line, long) {
          std::vector<double> u;
          optimize::CandidateOutcome outcome;
          return io::parse_evaluation_line(line, plan, u, outcome);
        },
        /*finished=*/true);
    // Its results go before its log reopens: an interrupted continuation must not leave the
    // old, complete-looking results beside an unfinished log (the log keeps every evaluation,
    // so a later --resume writes them again).
    for (const auto& f : files)
      if (f != kLog) fs::remove(out / f);
    fs::rename(out / kLog, out / kLogPartial);
  }
  const bool reopen = o.resume && fs::exists(out / kLogPartial);
  io::AppendLog log = [&] {
    if (!reopen) return io::AppendLog::create(out / kLogPartial, header);
    return io::AppendLog::reopen(out / kLogPartial, header, [&](std::string_view line, long) {
      std::vector<double> u;
      optimize::CandidateOutcome outcome;
      if (!io::parse_evaluation_line(line, plan, u, outcome)) return false;
      cache.insert(u, std::move(outcome));
      return true;
    });
  }();
  if (reopen && !o.quiet)
    std::cerr << "rpbc: resuming with " << cache.size() << " finished evaluations\n";

  InterruptGuard interrupt;
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string started = io::utc_timestamp_now();
  std::vector<double> u0(plan.decision.size());
  const std::vector<double> values0 = plan.decision.values_of(*plan.base.controller.schedule);
  for (int i = 0; i < plan.decision.size(); ++i) u0[i] = plan.decision.to_unit(i, values0[i]);
  // The initial point first: it sets the scales of the terms left unscaled.
  long initial_simulated = 0;
  if (!cache.find(u0)) {
    initial_simulated = 1;
    auto initial = optimize::evaluate_candidate(plan, values0, threads, interrupt.flag());
    if (interrupt.flag()->load()) {
      std::cerr << "rpbc: interrupted before the initial point's evaluation finished; "
                << (out / kLogPartial).string()
                << " holds no new evaluation; continue with the same command and --resume\n";
      return 128 + std::max(2, interrupt.signal_number());
    }
    log.append(io::evaluation_line(u0, initial));
    cache.insert(u0, std::move(initial));
  }
  for (const auto& w : optimize::resolve_scales(plan, *cache.find(u0)))
    std::cerr << "rpbc: warning: " << w << '\n';

  double best_so_far = INFINITY;
  optimize::Optimizer::Callbacks callbacks;
  callbacks.on_simulated = [&](const std::vector<double>& u, const optimize::CandidateOutcome& c) {
    log.append(io::evaluation_line(u, c));
  };
  callbacks.on_row = [&](const optimize::HistoryRow& row) {
    if (row.feasible) best_so_far = std::min(best_so_far, row.objective);
    if (!o.quiet)
      std::cerr << "rpbc: evaluation " << row.evaluation << " (run " << row.run
                << "): " << row.objective << (row.feasible ? "" : " infeasible")
                << (row.status == "ok" ? "" : " [" + row.reason + "]") << ", best " << best_so_far
                << '\n';
  };
  optimize::Optimizer opt(plan, threads, cache, callbacks, interrupt.flag());
  opt.set_exact_values(u0, values0);  // the spec's schedule exactly, not its unit-box image
  optimize::SubProblem main_problem;
  main_problem.label = "optimize";
  main_problem.max_evaluations = plan.solver.max_evaluations;
  const optimize::HistoryRow initial = opt.evaluate(main_problem, u0);

  optimize::HistoryRow best = initial;
  std::vector<double> best_unit = u0;
  nlohmann::json solver_json = nullptr;
  std::optional<optimize::ParetoResult> front;
  bool interrupted = false;
  if (plan.pareto) {
    front = optimize::pareto_sweep(opt, plan, u0, 1);
    interrupted = front->interrupted;
    if (front->knee >= 0) {
      const auto& knee = front->front[front->knee];
      best = opt.history()[knee.evaluation];
      best_unit = knee.unit;
    }
  } else if (!o.evaluate_only) {
    const optimize::RunReport r = opt.run(main_problem, u0);
    interrupted = r.interrupted;
    solver_json = {{"algorithm", plan.solver.algorithm},
                   {"nlopt_result", r.solver.code_name},
                   {"nlopt_code", r.solver.nlopt_code},
                   {"message", r.solver.message},
                   {"constraint_method", r.solver.constraint_method},
                   {"evaluations", r.solver.evaluations}};
    // The solver's best (succeeded first, then feasible, then least violation or lowest J)
    // if it ranks strictly before the initial point: NLopt need not evaluate x0 itself (DIRECT
    // does not, BOBYQA moves it off the bounds), and a tie (x0 asked for again, or every
    // point failed) leaves the spec's own schedule.
    if (!r.best_unit.empty() &&
        optimize::ranks_before(r.best, initial, plan.solver.constraint_tolerance)) {
      best = r.best;
      best_unit = r.best_unit;
    } else if (!r.best_unit.empty()) {
      solver_json["message"] = r.solver.stop_reason + "; the initial point stayed the best";
    }
  }
  if (interrupted) {
    const int sig = interrupt.signal_number();
    std::cerr << "rpbc: interrupted; " << (opt.simulated() + initial_simulated)
              << " new evaluations are in " << (out / kLogPartial).string()
              << "; continue with the same command and --resume\n";
    return 128 + (sig > 0 ? sig : 2);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // Outputs.
  nlohmann::json summary;
  summary["rpbc_optimize_summary"] = "1";
  summary["name"] = spec.experiment.name;
  summary["mode"] = plan.pareto ? "pareto" : o.evaluate_only ? "evaluate" : "optimize";
  summary["solver"] = solver_json;
  summary["ensemble"] = {
      {"members", plan.members.size()},
      {"plants", plan.ensemble() ? "campaign samples 0…N−1 (common random numbers)" : "the spec's"},
      {"aggregate", plan.aggregate == optimize::Aggregate::Mean    ? "mean"
                    : plan.aggregate == optimize::Aggregate::Worst ? "worst"
                                                                   : "cvar"},
      {"cvar_level", plan.cvar_level}};
  summary["initial"] = io::scored_json(plan, initial);
  summary["best"] = io::scored_json(plan, best);
  summary["improvement"] = {{"absolute", initial.scored.objective - best.scored.objective},
                            {"relative", initial.scored.objective != 0
                                             ? (initial.scored.objective - best.scored.objective) /
                                                   std::abs(initial.scored.objective)
                                             : 0.0}};
  nlohmann::json active = nlohmann::json::array();
  for (int i = 0; i < plan.decision.size(); ++i) {
    if (best_unit[i] <= 1e-6)
      active.push_back({{"variable", plan.decision.variables[i].name}, {"bound", "lower"}});
    if (best_unit[i] >= 1 - 1e-6)
      active.push_back({{"variable", plan.decision.variables[i].name}, {"bound", "upper"}});
  }
  summary["active_bounds"] = active;
  nlohmann::json violations = nlohmann::json::object();
  for (std::size_t k = 0; k < plan.constraints.size(); ++k)
    if (!plan.satisfied(best.scored.constraints[k]))
      violations[plan.constraints[k].term.name] = best.scored.constraints[k];
  summary["constraint_violations"] = violations;
  // A robust schedule's objective on the spec's own plant too (what best.json reproduces).
  if (plan.ensemble()) {
    optimize::OptimizationPlan nominal = plan;
    nominal.members = {plan.base};
    nominal.member_samples.clear();
    nominal.member_failures = {""};
    const auto outcome = optimize::evaluate_candidate(nominal, best.values, 1);
    const auto s = optimize::score(nominal, outcome);
    summary["best_on_spec_plant"] = {
        {"objective", s.ok ? nlohmann::json(s.objective) : nlohmann::json(nullptr)},
        {"status", s.ok ? "ok" : "failed"}};
  }
  summary["evaluations"] = {{"total", opt.history().size()},
                            {"simulated", (opt.simulated() + initial_simulated)},
                            // The initial row reads the outcome simulated before the
                            // optimizer started, which "simulated" already counts.
                            {"from_cache", opt.cache_hits() - initial_simulated},
                            {"simulations", (opt.simulated() + initial_simulated) *
                                                static_cast<long>(plan.members.size())}};
  summary["timing"] = {
      {"wall_time_s", wall},
      {"threads", threads},
      {"evaluations_per_second", wall > 0 ? (opt.simulated() + initial_simulated) / wall : 0.0}};

  const std::string history = io::history_csv(plan, opt.history());
  const std::string summary_text = io::dump_json(summary);
  const std::string best_text =
      io::dump_json(io::best_spec(spec.resolved, plan, best.values, spec.path.parent_path(), out));
  // Every report is written before any replaces an older run's (a full disk leaves those
  // whole); then the log goes into place and the manifest last.
  io::StagedFiles reports;
  reports.add(out / "history.csv", history);
  reports.add(out / "best.json", best_text);
  reports.add(out / "summary.json", summary_text);
  nlohmann::json manifest = {
      {"rpbc_manifest", "1"},
      {"command", "optimize"},
      {"spec", spec.path.string()},
      {"set", spec.overrides},
      {"resolved_spec", spec.resolved},
      {"resolved_spec_sha256", io::sha256_hex(io::compact_json(spec.resolved))},
      {"inputs_sha256", io::input_file_hashes(spec.resolved, spec.path.parent_path())},
      {"started_utc", started},
      {"finished_utc", io::utc_timestamp_now()},
      {"provenance", io::provenance()}};
  manifest["files"] = {{"history.csv", {{"sha256", io::sha256_hex(history)}}},
                       {"best.json", {{"sha256", io::sha256_hex(best_text)}}},
                       {"summary.json", {{"sha256", io::sha256_hex(summary_text)}}}};
  if (front) {
    const std::string csv = io::pareto_csv(plan, *front);
    const std::string ps = io::dump_json(io::pareto_summary(plan, *front));
    reports.add(out / "pareto.csv", csv);
    reports.add(out / "pareto_summary.json", ps);
    manifest["files"]["pareto.csv"] = {{"sha256", io::sha256_hex(csv)}};
    manifest["files"]["pareto_summary.json"] = {{"sha256", io::sha256_hex(ps)}};
  }
  manifest["files"][kLog] = {{"sha256", io::sha256_file_hex(log.path())}};
  io::StagedFiles manifest_file;
  manifest_file.add(out / "manifest.json", io::dump_json(manifest));
  reports.commit();
  log.commit(out / kLog);
  manifest_file.commit();
  if (!o.quiet) {
    std::cout << spec.experiment.name << ": J " << initial.scored.objective << " → "
              << best.scored.objective << " in " << opt.history().size() << " evaluations ("
              << (opt.simulated() + initial_simulated) << " simulated), " << wall << " s";
    if (front)
      std::cout << "; front of " << front->front.size() << " points, hypervolume "
                << front->hypervolume;
    std::cout << "\nresults in " << out.string() << '\n';
  }
  return best.scored.feasible ? kExitOk : kExitCheckFailed;
}

}  // namespace

void add_optimize_command(CLI::App& root, Context& ctx) {
  auto o = std::make_shared<OptimizeOptions>();
  CLI::App* sub = root.add_subcommand(
      "optimize", "Choose the impedance schedule that minimises the spec's /optimize objective");
  sub->add_option("spec", o->spec_file,
                  "Experiment spec (JSON) with /controller/schedule and /optimize")
      ->required();
  sub->add_option("--out", o->out_dir, "Output directory (default: results/<name>_optimize)")
      ->check(non_empty_path());
  sub->add_option("--threads", o->threads, "Threads for the ensemble members (default 0: all)")
      ->transform(decimal_integer());
  sub->add_option("--max-evaluations", o->max_evaluations, "Sets /optimize/max_evaluations")
      ->transform(decimal_integer())
      ->check(CLI::Range(1L, 1000000L));
  CLI::Option* resume =
      sub->add_flag("--resume", o->resume, "Continue an interrupted optimisation in --out");
  sub->add_flag("--force", o->force, "Overwrite results already in the output directory")
      ->excludes(resume);
  CLI::Option* pareto =
      sub->add_flag("--pareto", o->pareto, "Sweep /optimize/pareto into a Pareto front");
  sub->add_flag("--evaluate", o->evaluate_only, "Only evaluate the spec's own schedule")
      ->excludes(resume)
      ->excludes(pareto);
  sub->add_flag("--quiet", o->quiet, "Print nothing but warnings and errors");
  add_set_option(*sub, o->sets);
  sub->callback([o, &ctx] { ctx.exit_code = run_optimize(*o); });
}

}  // namespace rpbc::cli
