// `rpbc sweep SPEC.json --vary /json/pointer=v1,v2,… [--vary …] --out DIR`: a grid over any
// spec fields, one `rpbc simulate` (or, with --samples, one `rpbc montecarlo`) per point.
// Every point is validated before any runs; sweep.csv, points/<i>/ and manifest.json are
// written atomically (lib/io/sweep_report.hpp). Exit 3 when a point or a check failed.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "interrupt.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/sweep_report.hpp"
#include "progress.hpp"
#include "sweep/sweep_runner.hpp"

namespace rpbc::cli {
namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string spec_file, out_dir, progress = "auto", seed;
  std::vector<std::string> sets, vary;
  long samples = 0;  // 0: single runs
  int threads = 0;   // 0: every hardware thread
  bool force = false, quiet = false, dry_run = false;
};

void print_grid(const sweep::SweepRequest& request, const std::vector<sweep::SweepPoint>& points) {
  std::cout << points.front().spec.experiment.name << ": " << points.size() << " point"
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
  check_seed_text(o.seed);
  if (!o.seed.empty() && o.samples == 0)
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
      if (pointer.starts_with(axis.pointer + "/"))
        throw UserError(
            "", "--set",
            pointer + " lies inside " + axis.pointer + ", which --vary replaces at every point",
            "put the field into the --vary values, or vary " + pointer + " itself");
    }
  }
  request.samples = o.samples;
  request.seed = o.seed;
  const std::vector<sweep::SweepPoint> points = sweep::load_points(request);
  if (o.dry_run) {
    print_grid(request, points);
    return kExitOk;
  }
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string name = points.front().spec.experiment.name;
  const fs::path out =
      o.out_dir.empty() ? fs::path("results") / (name + "_sweep") : fs::path(o.out_dir);
  const auto outputs = io::sweep_output_names();
  io::prepare_output_dir(out, o.force, outputs);
  // A forced restart must not leave an earlier sweep's points beside the new ones.
  if (o.force)
    for (const auto& f : outputs) fs::remove_all(out / f);
  for (const auto& w : points.front().spec.warnings) report_note(progress_mode, "warning", w);

  io::SweepRun run{&request, sweep::resolved_base_spec(request), io::utc_timestamp_now(), 0,
                   threads};
  InterruptGuard interrupt;
  const long total = static_cast<long>(points.size()) * (request.campaign() ? o.samples : 1);
  ProgressReporter progress(progress_mode, total, 0);
  sweep::SweepRunOptions ro;
  ro.threads = threads;
  ro.stop = interrupt.flag();
  ro.done = [&](bool failed) { progress.sample_done(failed); };
  const auto start = std::chrono::steady_clock::now();
  const sweep::SweepOutcome outcome = sweep::run_sweep(points, request.campaign(), out, ro);
  progress.finish();
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (outcome.interrupted) {
    const int sig = interrupt.signal_number();
    report_note(
        progress_mode, "interrupted",
        "sweep interrupted; no sweep.csv written" +
            (request.campaign() ? " (finished points are in " + (out / "points").string() + ")"
                                : std::string()));
    return 128 + (sig > 0 ? sig : 2);
  }
  io::write_sweep_reports(out, run, outcome.results);

  long failed = 0;
  for (const auto& r : outcome.results) failed += r.status == "ok" ? 0 : 1;
  if (!o.quiet) {
    std::cout << name << ": " << outcome.results.size() - failed << " of " << outcome.results.size()
              << " points ok, " << run.wall_time_s << " s on " << threads << " threads\n";
    for (std::size_t i = 0; i < outcome.results.size(); ++i)
      if (outcome.results[i].status != "ok")
        std::cout << "  point " << i << ": " << outcome.results[i].status << " ("
                  << outcome.results[i].reason << ")\n";
    std::cout << "  table in " << (out / "sweep.csv").string() << '\n';
  }
  return failed == 0 ? kExitOk : kExitCheckFailed;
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
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--samples", o->samples,
                  "A Monte Carlo campaign of N samples at each point (sets /campaign/samples)")
      ->check(CLI::Range(1L, 10000000L));
  sub->add_option("--seed", o->seed, "With --samples: the master seed (sets /campaign/seed)");
  sub->add_option("--threads", o->threads, "Worker threads (default 0: all hardware threads)");
  for (const char* name : {"--samples", "--seed", "--threads"})
    sub->get_option(name)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  sub->add_option("--out", o->out_dir, "Output directory (default: results/<name>_sweep)");
  sub->add_option("--progress", o->progress, "auto, bar, jsonl (stderr) or none");
  sub->add_flag("--dry-run", o->dry_run, "Validate every point, print the grid and stop");
  sub->add_flag("--force", o->force, "Overwrite results already in the output directory");
  sub->add_flag("--quiet", o->quiet, "Print nothing but warnings and errors");
  add_set_option(*sub, o->sets);
  sub->callback([o, &ctx] { ctx.exit_code = run_sweep(*o); });
}

}  // namespace rpbc::cli
