// `rpbc sweep SPEC.json --vary /json/pointer=v1,v2,… [--vary …] --out DIR`: a grid over any
// spec fields, one `rpbc simulate` (or, with --samples, one `rpbc montecarlo`) per point.
// Every point is validated before any runs; sweep.csv, points/<i>/ and manifest.json are
// written atomically (lib/io/sweep_report.hpp); --junit FILE adds every point's checks as a
// JUnit report. Exit 3 when a point or a check failed.
// --resume continues an interrupted sweep: the points it finished are read back, not rerun.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "interrupt.hpp"
#include "io/atomic_file.hpp"
#include "io/campaign_report.hpp"
#include "io/json_output.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/sweep_report.hpp"
#include "progress.hpp"
#include "spec/json_file.hpp"
#include "spec/json_pointer_util.hpp"
#include "sweep/sweep_runner.hpp"

namespace rpbc::cli {
namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string spec_file, out_dir, progress = "auto", seed, junit_file;
  std::vector<std::string> sets, vary;
  long samples = 0;  // 0: single runs
  int threads = 0;   // 0: every hardware thread
  bool force = false, quiet = false, dry_run = false, resume = false, junit_given = false;
};

// Every point's input files (a --vary may name another model or gait file), each once.
std::vector<fs::path> sweep_inputs(const std::vector<sweep::SweepPoint>& points) {
  std::vector<fs::path> inputs;
  for (const auto& p : points)
    for (const auto& f : p.inputs)
      if (std::find(inputs.begin(), inputs.end(), f) == inputs.end()) inputs.push_back(f);
  return inputs;
}

void write_junit(const std::string& file, const std::string& name,
                 const std::vector<sweep::SweepPoint>& points,
                 const std::vector<sweep::PointResult>& results, double wall_time_s) {
  if (!file.empty())
    io::write_file_atomically(file, io::sweep_junit_xml(name, points, results, wall_time_s));
}

int exit_code_of(const std::vector<sweep::PointResult>& results) {
  for (const auto& r : results)
    if (r.status != "ok") return kExitCheckFailed;
  return kExitOk;
}

void print_outcome(const std::string& name, const std::vector<sweep::PointResult>& results,
                   double wall_time_s, int threads, const fs::path& out) {
  long failed = 0;
  for (const auto& r : results) failed += r.status == "ok" ? 0 : 1;
  std::cout << name << ": " << static_cast<long>(results.size()) - failed << " of "
            << results.size() << " points ok, " << wall_time_s << " s on " << threads
            << " threads\n";
  for (std::size_t i = 0; i < results.size(); ++i)
    if (results[i].status != "ok")
      std::cout << "  point " << i << ": " << results[i].status << " (" << results[i].reason
                << ")\n";
  std::cout << "  table in " << (out / "sweep.csv").string() << '\n';
}

void print_grid(const sweep::SweepRequest& request, const std::vector<sweep::PointInfo>& points) {
  std::cout << points.front().name << ": " << points.size() << " point"
            << (points.size() == 1 ? "" : "s") << ", "
            << (request.campaign() ? std::to_string(request.samples) + " samples each"
                                   : std::string("one run each"))
            << '\n';
  for (const auto& p : points) {
    std::cout << "  " << p.index << ':';
    for (const auto& a : p.assignments) std::cout << ' ' << a;
    std::cout << '\n';
  }
}

int run_sweep(const SweepOptions& o) {
  const ProgressMode progress_mode = parse_progress_mode(o.progress);
  check_thread_count(o.threads);
  const std::string seed = canonical_seed(o.seed);
  if (!seed.empty() && o.samples == 0)
    throw UserError("", "--seed", "--seed is the campaign's master seed: give --samples too");
  sweep::SweepRequest request;
  request.spec_file = o.spec_file;
  request.sets = o.sets;
  request.axes = sweep::parse_axes(o.vary);
  // A --set of a varied field, or of one inside a varied block, would be overwritten at every
  // point without a word (the --set values are applied first).
  for (const auto& set : o.sets) {
    const std::string pointer = set.substr(0, set.find('='));
    for (const auto& axis : request.axes) {
      if (axis.pointer == pointer)
        throw UserError("", "--set", pointer + " is also varied by --vary",
                        "drop the --set, or the axis");
      if (spec::pointer_within(pointer, axis.pointer))  // (equal: refused above)
        throw UserError(
            "", "--set",
            pointer + " lies inside " + axis.pointer + ", which --vary replaces at every point",
            "put the field into the --vary values, or vary " + pointer + " itself");
    }
  }
  request.samples = o.samples;
  request.seed = seed;
  if (o.dry_run) {
    print_grid(request, sweep::validate_points(request));
    return kExitOk;
  }
  const std::vector<sweep::SweepPoint> points = sweep::load_points(request);
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string name = points.front().spec.experiment.name;
  const fs::path out =
      o.out_dir.empty() ? fs::path("results") / (name + "_sweep") : fs::path(o.out_dir);
  const auto outputs = io::sweep_output_names();
  io::SweepRun run{&request, sweep::resolved_base_spec(request), io::utc_timestamp_now(), 0,
                   threads};
  const nlohmann::json identity = io::sweep_identity(run, points.size());
  const fs::path partial = out / io::kSweepPartialIdentity;
  // A resume repeats the same command, so it may rewrite its own report.
  check_report_path("--junit", o.junit_given, o.junit_file, o.force || o.resume, out,
                    sweep_inputs(points), outputs);
  // What is already in the directory decides between a fresh start and a resume; nobody else
  // may be changing it meanwhile.
  if (fs::is_directory(out)) io::lock_output_dir(out);
  if (o.resume && fs::exists(out / "manifest.json") && !fs::exists(partial)) {
    const nlohmann::json old = spec::load_json_file(out / "manifest.json");
    // (A hand-edited manifest may be any JSON: no member is read before its type is checked.)
    if (!(old.is_object() && old.contains("kind") && old["kind"] == "sweep"))
      throw UserError((out / "manifest.json").string(), "",
                      "this directory holds the results of another command, not a sweep",
                      "use another --out");
    if (io::sweep_identity_of_manifest(old) != identity)
      throw UserError((out / "manifest.json").string(), "",
                      "this directory holds a different sweep (spec, axes, samples or seed)",
                      "use another --out, or --force to start over");
    // The exit code and any report come from its files: each must be the one the sweep
    // finished with (a Slurm requeue resumes every task, finished or not).
    io::check_finished_sweep_manifest(out, old);
    for (const auto& item : old["files"].items()) {
      const std::string& file = item.key();
      std::error_code ec;
      const bool present = fs::is_regular_file(out / file, ec);
      if (!present || !io::matches_manifest_hash(out, old, file))
        throw UserError((out / file).string(), "",
                        present ? "changed since the sweep finished (its SHA-256 differs from "
                                  "manifest.json's)"
                                : "missing from the finished sweep",
                        "restore it, or rerun with --force");
    }
    if (!o.quiet) std::cout << "sweep already complete in " << out.string() << '\n';
    if (!o.junit_file.empty()) {  // the report asked for, of the finished sweep's points
      const auto results = io::finished_sweep_results(points, request.campaign(), out, old);
      write_junit(o.junit_file, name, points, results, old.value("wall_time_s", 0.0));
    }
    // As the finished sweep exited: 3 if a point was not ok.
    for (const auto& p : old.at("points"))
      if (p.at("status") != "ok") return kExitCheckFailed;
    return kExitOk;
  }
  // --resume continues a sweep, so the directory must hold one (or nothing yet): another
  // command's interrupted run there (a campaign's, an optimisation's) is not to be written over.
  std::error_code ec;
  if (o.resume && fs::is_directory(out, ec) && !fs::is_empty(out, ec) && !fs::exists(partial) &&
      !fs::exists(out / "manifest.json"))
    throw UserError(out.string(), "",
                    "not a sweep directory: it holds no " + std::string(io::kSweepPartialIdentity) +
                        " or manifest.json",
                    "use another --out, or drop --resume");
  std::vector<std::optional<sweep::PointResult>> finished;
  if (fs::exists(partial)) {
    if (!o.resume && !o.force)
      throw UserError(
          out.string(), "",
          "an interrupted sweep is here (" + std::string(io::kSweepPartialIdentity) + ")",
          "continue it with the same command and --resume, or start over with --force");
    if (o.resume) {
      if (spec::load_json_file(partial) != identity)
        throw UserError(partial.string(), "",
                        "the interrupted sweep here is a different one (spec, axes, samples or "
                        "seed)",
                        "resume with the same command and options, or use --force");
      io::remove_stale_temporaries(out);  // as prepare_output_dir does for a fresh start
      finished = sweep::finished_points(points, request.campaign(), out);
    }
  }
  const bool resuming = o.resume && fs::exists(partial);
  if (!resuming) {
    io::prepare_output_dir(out, o.force, outputs, "sweep");
    // A forced restart must not leave an earlier sweep's points beside the new ones.
    if (o.force)
      for (const auto& f : outputs) fs::remove_all(out / f);
    io::write_file_atomically(partial, io::dump_json(identity));
  }
  for (const auto& w : points.front().spec.warnings) report_note(progress_mode, "warning", w);

  long done_before = 0, failed_before = 0, points_before = 0;
  for (const auto& f : finished) {
    if (!f) continue;
    ++points_before;
    done_before += request.campaign() ? o.samples : 1;
    // As the run counts them: a single run per point (a failed check counts), samples for a
    // campaign.
    failed_before += request.campaign() ? f->samples_failed : (f->status != "ok" ? 1 : 0);
  }
  if (resuming && !o.quiet)
    report_note(progress_mode, "resuming",
                "resuming: " + std::to_string(points_before) + " of " +
                    std::to_string(points.size()) + " points already finished");
  InterruptGuard interrupt;
  const long total = static_cast<long>(points.size()) * (request.campaign() ? o.samples : 1);
  ProgressReporter progress(progress_mode, total, done_before, failed_before);
  sweep::SweepRunOptions ro;
  ro.threads = threads;
  ro.stop = interrupt.flag();
  ro.done = [&](bool failed) { progress.sample_done(failed); };
  if (resuming) {
    ro.finished = &finished;
    ro.samples_on_disk = [&](long point, long kept, long failed) {
      progress.already_done(kept, failed);
      if (!o.quiet && kept > 0)
        report_note(progress_mode, "resuming",
                    "point " + std::to_string(point) + ": resuming at sample " +
                        std::to_string(kept) + " (" + std::to_string(kept) + " already done)");
    };
    ro.note = [&](long point, const std::string& text) {
      if (!o.quiet)
        report_note(progress_mode, "resuming", "point " + std::to_string(point) + ": " + text);
    };
  }
  const auto start = std::chrono::steady_clock::now();
  const sweep::SweepOutcome outcome = sweep::run_sweep(points, request.campaign(), out, ro);
  progress.finish();
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (outcome.interrupted) {
    const int sig = interrupt.signal_number();
    report_note(progress_mode, "interrupted",
                "sweep interrupted; no sweep.csv written (the finished points are in " +
                    (out / "points").string() + "); continue with the same command and --resume");
    return 128 + (sig > 0 ? sig : 2);
  }
  io::write_sweep_reports(out, run, outcome.results);
  fs::remove(partial);  // the sweep is complete: a --resume rewrites a report that failed below
  write_junit(o.junit_file, name, points, outcome.results, run.wall_time_s);
  if (!o.quiet) print_outcome(name, outcome.results, run.wall_time_s, threads, out);
  return exit_code_of(outcome.results);
}

}  // namespace

void add_sweep_command(CLI::App& root, Context& ctx) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub =
      root.add_subcommand("sweep", "Run a grid of simulations (or campaigns) over any spec fields");
  sub->add_option("spec", o->spec_file, "Experiment spec (JSON)")->required();
  sub->add_option("--vary", o->vary,
                  "One axis of the grid: /json/pointer=v1,v2,… (values as for --set); "
                  "repeatable, the first axis varies slowest")
      ->required()
      ->type_name("PTR=V1,V2,...")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);  // one axis per --vary: a spec path after it stays one
  sub->add_option("--samples", o->samples,
                  "A Monte Carlo campaign of N samples at each point (sets /campaign/samples)")
      ->transform(decimal_integer())
      ->check(CLI::Range(1L, 10000000L));
  sub->add_option("--seed", o->seed, "With --samples: the master seed (sets /campaign/seed)")
      ->check(non_empty_seed());
  sub->add_option("--threads", o->threads, "Worker threads (default 0: all hardware threads)")
      ->transform(decimal_integer());
  for (const char* name : {"--samples", "--seed", "--threads"})
    sub->get_option(name)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  sub->add_option("--out", o->out_dir, "Output directory (default: results/<name>_sweep)")
      ->check(non_empty_path());
  sub->add_option("--progress", o->progress, "auto, bar, jsonl (stderr) or none");
  sub->add_option("--junit", o->junit_file,
                  "Also write every point's checks as a JUnit XML report (a testsuite per point)");
  sub->add_flag("--dry-run", o->dry_run, "Validate every point, print the grid and stop")
      ->excludes("--junit");
  CLI::Option* force =
      sub->add_flag("--force", o->force, "Overwrite results already in the output directory");
  sub->add_flag("--resume", o->resume,
                "Continue an interrupted sweep in --out: its finished points are kept, the "
                "others run")
      ->excludes(force)
      ->excludes("--dry-run");
  sub->add_flag("--quiet", o->quiet, "Print nothing but warnings and errors");
  add_set_option(*sub, o->sets);
  sub->callback([o, sub, &ctx] {
    o->junit_given = sub->get_option("--junit")->count() > 0;
    ctx.exit_code = run_sweep(*o);
  });
}

}  // namespace rpbc::cli
