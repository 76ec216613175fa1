// `rpbc montecarlo SPEC.json --samples N --seed S --threads T --out DIR`: a robustness
// campaign over the spec's /campaign uncertainty. Samples stream into samples.csv.partial in
// index order as they finish; at the end it becomes samples.csv and the aggregates are
// written (lib/io/campaign_report.hpp). --shard K/N runs one slice for `rpbc merge`; --resume
// continues an interrupted campaign; SIGINT/SIGTERM stop it cleanly (exit 130/143).
#include <charconv>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "campaign/campaign_runner.hpp"
#include "campaign/random.hpp"
#include "campaign/samples_log.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "io/append_log.hpp"
#include "io/atomic_file.hpp"
#include "io/campaign_report.hpp"
#include "io/json_output.hpp"
#include "io/junit.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/run_report.hpp"
#include "progress.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/json_file.hpp"

namespace rpbc::cli {
namespace {

namespace fs = std::filesystem;

struct MonteCarloOptions {
  std::string spec_file, out_dir, junit_file, shard = "1/1", progress = "auto";
  std::vector<std::string> sets;
  long samples = 0;  // 0: the spec's
  std::string seed;  // empty: the spec's
  int threads = 0;   // 0: every hardware thread
  bool force = false, resume = false, quiet = false, junit_given = false;
};

constexpr const char* kPartial = campaign::kSamplesPartial;
constexpr const char* kPartialIdentity = "campaign.partial.json";

std::pair<int, int> parse_shard(const std::string& text, long samples) {
  // Digits, '/', digits and nothing else (sscanf would take " 1/2" and "+1/2").
  int k = 0, n = 0;
  const char* end = text.data() + text.size();
  const auto [k_end, k_ec] = std::from_chars(text.data(), end, k);
  const bool slash = k_ec == std::errc() && k_end != end && *k_end == '/';
  const auto [n_end, n_ec] = slash ? std::from_chars(k_end + 1, end, n)
                                   : std::from_chars_result{end, std::errc::invalid_argument};
  if (!slash || n_ec != std::errc() || n_end != end || n < 1 || k < 1 || k > n)
    throw UserError("", "--shard", "\"" + text + "\" is not K/N with 1 ≤ K ≤ N",
                    "e.g. --shard 2/8 runs the second of eight slices");
  if (n > samples)
    throw UserError(
        "", "--shard",
        "more shards (" + std::to_string(n) + ") than samples (" + std::to_string(samples) + ")");
  return {k, n};
}

int exit_code_of(const campaign::Aggregate& agg) {
  for (const auto& c : agg.outcomes)
    if (!c.passed) return kExitCheckFailed;
  return kExitOk;
}

void print_result(const campaign::Aggregate& agg, const fs::path& out) {
  const auto& s = agg.summary;
  std::cout << s["name"].get<std::string>() << ": " << s["succeeded"] << " of " << s["completed"]
            << " samples succeeded";
  if (agg.failed > 0) {
    std::cout << " (failed:";
    for (auto it = s["failures"].begin(); it != s["failures"].end(); ++it)
      std::cout << ' ' << it.key() << ' ' << it.value()["count"];
    std::cout << ')';
  }
  const auto& t = s["timing"];
  const int threads = t["threads"].get<int>();
  std::cout << ", " << t["samples_per_second"].get<double>() << " samples/s on " << threads
            << (threads == 1 ? " thread\n" : " threads\n");
  const auto& metrics = s["metrics"];
  if (metrics.contains("contacts"))
    for (auto it = metrics["contacts"].begin(); it != metrics["contacts"].end(); ++it) {
      const auto& f = it.value()["peak_normal_force_N"];
      if (f["count"].get<long>() > 0)
        std::cout << "  " << it.key() << " peak normal force: median " << f["p50"] << " N, p95 "
                  << f["p95"] << " N, max " << f["max"] << " N (sample " << f["max_sample"]
                  << ")\n";
    }
  for (const auto& c : agg.outcomes)
    std::cout << "  check " << c.name << ": " << io::check_comparison(c)
              << (c.passed ? " passed" : " FAILED") << '\n';
  std::cout << "  reports in " << out.string() << '\n';
}

int run_montecarlo(const MonteCarloOptions& o) {
  const ProgressMode progress_mode = parse_progress_mode(o.progress);
  std::vector<std::string> sets = o.sets;
  if (o.samples > 0) sets.push_back("/campaign/samples=" + std::to_string(o.samples));
  const std::string seed = canonical_seed(o.seed);
  if (!seed.empty()) sets.push_back("/campaign/seed=" + seed);
  const spec::LoadedSpec spec = spec::load_experiment(o.spec_file, sets);
  const spec::LoadedCampaign loaded = spec::build_campaign(spec);
  const campaign::CampaignPlan& plan = loaded.plan;
  campaign::validate_campaign_checks(plan.layout, spec.checks, loaded.campaign_checks,
                                     spec.path.string());
  const auto [shard, shard_count] = parse_shard(o.shard, plan.samples);
  const campaign::SampleRange range = campaign::shard_range(plan.samples, shard, shard_count);
  check_thread_count(o.threads);
  // No more threads than samples to run: the report says how many worked.
  const int threads = static_cast<int>(std::clamp<long>(
      o.threads > 0 ? o.threads : static_cast<long>(std::thread::hardware_concurrency()), 1L,
      std::max(1L, range.end - range.first)));

  fs::path out = o.out_dir.empty() ? fs::path("results") / (spec.experiment.name + "_montecarlo")
                                   : fs::path(o.out_dir);
  if (shard_count > 1 && o.out_dir.empty())
    out += "_shard" + std::to_string(shard) + "of" + std::to_string(shard_count);
  const std::string header = plan.layout.header_line();
  const nlohmann::json identity =
      io::campaign_identity(spec.resolved, spec.path.parent_path(), plan.seed, plan.samples, shard,
                            shard_count, range, header);
  const std::vector<std::string> finals{"samples.csv", "summary.json", "sensitivity.csv",
                                        "manifest.json"};
  std::vector<std::string> all = finals;
  all.insert(all.end(), {kPartial, kPartialIdentity});
  nlohmann::json manifest = {{"rpbc_manifest", "1"},
                             {"kind", "montecarlo"},
                             {"spec_file", spec.path.string()},
                             {"set", spec.overrides},
                             {"resolved_spec", spec.resolved},
                             {"campaign", identity},
                             {"started_utc", io::utc_timestamp_now()}};
  campaign::AggregateInput agg_in = spec::aggregate_input(spec, loaded, out / "samples.csv", range);

  // A resume repeats the same command, so it may rewrite its own report.
  check_report_path("--junit", o.junit_given, o.junit_file, o.force || o.resume, out,
                    io::spec_input_files(spec), all);
  check_inputs_not_outputs(out, io::spec_input_files(spec), all);
  // What is already in the directory decides between a fresh start and a resume; nobody else
  // may be changing it meanwhile.
  if (fs::is_directory(out)) io::lock_output_dir(out);
  bool reopen = false;
  if (o.resume && fs::exists(out / "manifest.json")) {
    const nlohmann::json old = spec::load_json_file(out / "manifest.json");
    if (!old.contains("campaign"))
      throw UserError((out / "manifest.json").string(), "",
                      "this directory holds the results of another command, not a campaign",
                      "use another --out");
    if (old["campaign"] != identity)
      throw UserError((out / "manifest.json").string(), "",
                      "this directory holds a different campaign (spec, seed, samples or shard)",
                      "use another --out, or --force to start over");
    // The exit code and any report come from samples.csv: it must be the file the campaign
    // finished with (a Slurm requeue resumes every task, finished or not).
    const auto intact = [&](const char* file) {
      std::error_code ec;
      return fs::is_regular_file(out / file, ec) && io::matches_manifest_hash(out, old, file);
    };
    if (!intact("samples.csv"))
      throw UserError((out / "samples.csv").string(), "",
                      fs::exists(out / "samples.csv")
                          ? "changed since the campaign finished (its SHA-256 differs from "
                            "manifest.json's)"
                          : "missing from the finished campaign",
                      "restore it, or rerun with --force");
    // A kill after manifest.json was written but before the identity was removed, or in the
    // middle of a report's write.
    fs::remove(out / kPartialIdentity);
    io::remove_stale_temporaries(out);
    if (!intact("summary.json") || !intact("sensitivity.csv")) {
      // Lost or damaged reports: derived from samples.csv alone, so written again.
      const campaign::Aggregate agg = io::write_campaign_reports(
          out, agg_in,
          {old.value("wall_time_s", 0.0), old.value("samples_computed", 0L),
           old.value("threads", threads)},
          manifest, o.junit_file);
      if (!o.quiet) print_result(agg, out);
      return exit_code_of(agg);
    }
    const campaign::Aggregate agg = campaign::aggregate_samples(agg_in);
    if (!o.junit_file.empty())  // the report asked for, of the finished campaign
      io::write_file_atomically(
          o.junit_file, io::junit_xml(agg_in.name, agg.outcomes, old.value("wall_time_s", 0.0)));
    if (!o.quiet) std::cout << "campaign already complete in " << out.string() << '\n';
    return exit_code_of(agg);
  }
  if (o.resume && fs::exists(out / kPartialIdentity) && !fs::exists(out / kPartial) &&
      fs::exists(out / "samples.csv")) {
    // Killed after samples.csv was complete but before the reports: write them now.
    if (spec::load_json_file(out / kPartialIdentity) != identity)
      throw UserError((out / kPartialIdentity).string(), "",
                      "the campaign here is a different one (spec, seed, samples or shard)",
                      "resume with the same command and options, or use --force");
    io::remove_stale_temporaries(out);
    const campaign::Aggregate agg =
        io::write_campaign_reports(out, agg_in, {0.0, 0, threads}, manifest, o.junit_file);
    fs::remove(out / kPartialIdentity);
    if (!o.quiet) print_result(agg, out);
    return exit_code_of(agg);
  }
  if (o.resume && fs::exists(out / kPartial) && !fs::exists(out / kPartialIdentity))
    throw UserError(out.string(), "",
                    "the interrupted campaign's samples are here (" + std::string(kPartial) +
                        ") without its identity (" + kPartialIdentity +
                        "): they cannot be checked against this command",
                    "start over with --force");
  if (o.resume && fs::exists(out / kPartialIdentity) && fs::exists(out / kPartial)) {
    const nlohmann::json old = spec::load_json_file(out / kPartialIdentity);
    if (old != identity)
      throw UserError((out / kPartialIdentity).string(), "",
                      "the interrupted campaign here is a different one (spec, seed, samples or "
                      "shard)",
                      "resume with the same command and options, or use --force");
    io::remove_stale_temporaries(out);
    reopen = true;
  } else {
    // Its rows, or (killed while writing the reports) its identity beside a full samples.csv.
    const char* interrupted = fs::exists(out / kPartial)           ? kPartial
                              : fs::exists(out / kPartialIdentity) ? kPartialIdentity
                                                                   : nullptr;
    if (!o.resume && !o.force && interrupted)
      throw UserError(out.string(), "",
                      "an interrupted campaign is here (" + std::string(interrupted) + ")",
                      "continue it with the same command and --resume, or start over with --force");
    io::prepare_output_dir(out, o.force, o.resume ? finals : all, "montecarlo");
    // A forced restart must not leave the old campaign's reports beside the new samples.
    if (o.force)
      for (const auto& f : all) fs::remove(out / f);
  }
  for (const auto& w : spec.warnings) report_note(progress_mode, "warning", w);
  if (!spec.has_campaign_perturbation)
    report_note(progress_mode, "warning", kNoCampaignPerturbation);

  if (!reopen) io::write_file_atomically(out / kPartialIdentity, io::dump_json(identity));
  // Of the samples a resume keeps, the failed ones: the progress counts them too.
  // Named members, not a structured binding: the lambda below captures `log` (clang 14 rejects
  // a captured binding; scripts/fuzz.sh builds rpbc with it).
  campaign::SamplesLog opened = campaign::open_samples_log(plan, range, out / kPartial, reopen);
  io::AppendLog& log = opened.log;
  const long failed_on_disk = opened.failed_on_disk;
  const long resumed_from = range.first + log.lines();
  if (reopen && !o.quiet)
    report_note(progress_mode, "resuming",
                "resuming at sample " + std::to_string(resumed_from) + " (" +
                    std::to_string(log.lines()) + " already done)");

  InterruptGuard interrupt;
  ProgressReporter progress(progress_mode, range.end - range.first, log.lines(), failed_on_disk);
  campaign::RunOptions ro;
  ro.threads = threads;
  ro.stop = interrupt.flag();
  const auto wall_start = std::chrono::steady_clock::now();
  const campaign::RunOutcome outcome = campaign::run_samples(
      plan, resumed_from, range.end, ro, [&](const campaign::SampleRecord& r) {
        log.append(campaign::format_sample_row(r));
        progress.sample_done(r.status != "ok");
      });
  progress.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (outcome.interrupted) {
    const int sig = interrupt.signal_number();
    report_note(progress_mode, "interrupted",
                "interrupted before sample " + std::to_string(outcome.next_index) + " of [" +
                    std::to_string(range.first) + ", " + std::to_string(range.end) +
                    "); the finished samples are in " + (out / kPartial).string() +
                    "; continue with the same command and --resume");
    return 128 + (sig > 0 ? sig : 2);
  }
  log.commit(out / "samples.csv");
  const campaign::Aggregate agg = io::write_campaign_reports(
      out, agg_in, {wall, outcome.next_index - resumed_from, threads}, manifest, o.junit_file);
  fs::remove(out / kPartialIdentity);
  if (!o.quiet) print_result(agg, out);
  return exit_code_of(agg);
}

}  // namespace

void add_montecarlo_command(CLI::App& root, Context& ctx) {
  auto o = std::make_shared<MonteCarloOptions>();
  CLI::App* sub = root.add_subcommand(
      "montecarlo", "Run a Monte Carlo campaign over the spec's parameter uncertainty");
  sub->add_option(
         "spec", o->spec_file,
         "Experiment spec (JSON); its /campaign block (or the defaults) sets the uncertainty")
      ->required();
  sub->add_option("--samples", o->samples, "Number of samples (sets /campaign/samples)")
      ->transform(decimal_integer())
      ->check(CLI::Range(1L, 10000000L));
  sub->add_option("--seed", o->seed, "Master seed (sets /campaign/seed)")->check(non_empty_seed());
  sub->add_option("--threads", o->threads, "Worker threads (default 0: all hardware threads)")
      ->transform(decimal_integer());
  // Given twice, the last value wins (a script may append to a stored command line).
  for (const char* name : {"--samples", "--seed", "--threads"})
    sub->get_option(name)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  sub->add_option("--out", o->out_dir, "Output directory (default: results/<name>_montecarlo)")
      ->check(non_empty_path());
  sub->add_option("--shard", o->shard, "Run only slice K of N (K/N) for `rpbc merge`");
  sub->add_option("--progress", o->progress, "auto, bar, jsonl (stderr) or none");
  sub->add_option("--junit", o->junit_file, "Also write the checks as a JUnit XML report");
  CLI::Option* resume =
      sub->add_flag("--resume", o->resume, "Continue an interrupted campaign in --out");
  sub->add_flag("--force", o->force, "Overwrite results already in the output directory")
      ->excludes(resume);
  sub->add_flag("--quiet", o->quiet, "Print nothing but warnings and errors");
  add_set_option(*sub, o->sets);
  sub->callback([o, sub, &ctx] {
    o->junit_given = sub->get_option("--junit")->count() > 0;
    ctx.exit_code = run_montecarlo(*o);
  });
}

}  // namespace rpbc::cli
