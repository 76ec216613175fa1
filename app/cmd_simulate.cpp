// `rpbc simulate SPEC.json --out DIR`: one closed-loop run of the paper's controller, with
// timeseries.csv, summary.json and manifest.json (and with --solver-trace solver_trace.csv)
// written atomically into DIR, the spec's checks evaluated (exit 3 when one fails or the run
// fails) and an optional JUnit report.
#include <charconv>
#include <iostream>
#include <memory>
#include <optional>

#include "campaign/sample_runner.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_writer.hpp"
#include "io/json_output.hpp"
#include "io/junit.hpp"
#include "io/optimize_report.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/run_report.hpp"
#include "io/sha256.hpp"
#include "io/solver_trace_csv.hpp"
#include "sim/metrics.hpp"
#include "sim/simulate.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/optimize_loader.hpp"

namespace rpbc::cli {
namespace {

struct SimulateOptions {
  std::string spec_file, out_dir, junit_file;
  std::vector<std::string> sets;
  long sample = -1;  // ≥ 0: replay this Monte Carlo sample
  std::string seed;  // with --sample: the campaign's master seed (sets /campaign/seed)
  bool force = false, quiet = false, junit_given = false;
  bool solver_trace = false;  // also write solver_trace.csv, one row per accepted step
};

class CsvSink : public sim::TimeseriesSink {
 public:
  explicit CsvSink(std::ostream& out) : out_(out) {}
  void header(const std::vector<std::string>& columns) override { writer_.emplace(out_, columns); }
  void row(std::span<const double> values) override { writer_->row(values); }

 private:
  std::ostream& out_;
  std::optional<io::CsvWriter> writer_;
};

// A run stopped by SIGINT/SIGTERM writes nothing; the exit code is 128 + the signal.
int interrupted_exit(const InterruptGuard& interrupt, const std::filesystem::path& out) {
  std::cerr << "rpbc: interrupted: nothing written to " << out.string() << '\n';
  return 128 + interrupt.signal_number();
}

int run_simulate(const SimulateOptions& o) {
  std::vector<std::string> sets = o.sets;
  const std::string seed = canonical_seed(o.seed);
  if (!seed.empty()) {
    if (o.sample < 0)
      throw UserError("", "--seed", "--seed selects a campaign's sample: give --sample too");
    sets.push_back("/campaign/seed=" + seed);
  }
  const spec::LoadedSpec spec = spec::load_experiment(o.spec_file, sets);
  io::validate_check_metrics(spec);
  // The experiment run: the spec's, or Monte Carlo sample i's plant and belt (as in a campaign).
  sim::Experiment experiment_copy;
  const sim::Experiment* experiment = &spec.experiment;
  spec::PlantInfo plant = spec.plant;
  std::optional<spec::LoadedCampaign> loaded_campaign;
  std::optional<campaign::SampleDraw> draw;
  std::string default_name = spec.experiment.name;
  if (o.sample >= 0) {
    loaded_campaign = spec::build_campaign(spec);
    const auto& plan = loaded_campaign->plan;
    // Sample i depends on (seed, i) only, so any i replays, also beyond /campaign/samples.
    draw = campaign::draw_sample(plan.base, plan.uncertainty, plan.seed, o.sample);
    experiment_copy = draw->physical ? campaign::sample_experiment(plan.base, *draw) : plan.base;
    experiment = &experiment_copy;
    plant = campaign::sample_plant_info(plan, *draw);
    default_name += "_sample" + std::to_string(o.sample);
  }
  const std::filesystem::path out = o.out_dir.empty()
                                        ? std::filesystem::path("results") / default_name
                                        : std::filesystem::path(o.out_dir);
  // Every file simulate may write: a forced run removes, once its own are written, the ones it
  // did not write this time (a time series turned off), so nothing beside the new summary is
  // from an older run, and an interrupted run leaves the older results whole.
  const std::vector<std::string> files{"summary.json", "manifest.json", "timeseries.csv",
                                       "solver_trace.csv"};
  check_report_path("--junit", o.junit_given, o.junit_file, o.force, out,
                    io::spec_input_files(spec), files);
  check_inputs_not_outputs(out, io::spec_input_files(spec), files);
  io::prepare_output_dir(out, o.force, files, "simulate");
  for (const auto& w : spec.warnings) std::cerr << "rpbc: warning: " << w << '\n';
  if (o.sample >= 0 && !spec.has_campaign_perturbation)
    std::cerr << "rpbc: warning: " << kNoCampaignPerturbation << '\n';

  const std::string started = io::utc_timestamp_now();
  // SIGINT/SIGTERM stop the run: nothing of it is written, older results stay whole.
  InterruptGuard interrupt;
  sim::RunResult result;
  std::vector<io::WrittenFile> written;
  // Every file of the run, and its JUnit report, is written before any replaces an older
  // run's (a full disk then leaves the older results whole), the manifest renamed last.
  io::StagedFiles staged;
  if (draw && !draw->physical) {
    result = sim::MetricsAccumulator::never_run(*experiment, "non_physical_plant",
                                                "no physical plant in " +
                                                    std::to_string(draw->redraws + 1) +
                                                    " draws (last: " + draw->rejection + ")");
  } else {
    std::unique_ptr<io::AtomicFile> timeseries_file, trace_file;
    std::optional<CsvSink> sink;
    std::optional<io::SolverTraceCsv> trace;
    if (spec.write_timeseries) {
      timeseries_file = std::make_unique<io::AtomicFile>(out / "timeseries.csv");
      sink.emplace(timeseries_file->stream());
    }
    if (o.solver_trace) {
      trace_file = std::make_unique<io::AtomicFile>(out / "solver_trace.csv");
      trace.emplace(trace_file->stream());
    }
    result = sim::simulate(*experiment, sink ? &*sink : nullptr, interrupt.flag(),
                           trace ? &*trace : nullptr);
    if (interrupt.signal_number() != 0) return interrupted_exit(interrupt, out);
    sink.reset();  // the writers go before their files' buffers do
    trace.reset();
    for (auto* file : {&timeseries_file, &trace_file}) {
      if (!*file) continue;
      (*file)->prepare();
      written.push_back(
          {(*file)->target().filename().string(), io::sha256_file_hex((*file)->temp_path())});
      staged.add(std::move(*file));
    }
  }
  result.warnings.insert(result.warnings.begin(), spec.warnings.begin(), spec.warnings.end());
  nlohmann::json summary = io::summary_json(*experiment, plant, result);
  if (draw) {
    const auto record = campaign::sample_record(loaded_campaign->plan, *draw, *experiment, result);
    summary["sample"] = {{"index", o.sample},
                         {"seed", draw->seed},
                         {"master_seed", loaded_campaign->plan.seed},
                         {"within_rho", draw->physical ? nlohmann::json(record.within_rho)
                                                       : nlohmann::json(nullptr)}};
  }
  // A spec with an /optimize block (e.g. rpbc optimize's best.json): the run's objective J,
  // computed as rpbc optimize computes it for one plant.
  if (spec.resolved.contains("optimize"))
    summary["objective"] =
        io::run_objective_json(spec::parse_objective_terms(spec), *experiment, result, summary);
  const auto outcomes = io::evaluate_checks(summary, spec.checks);
  const std::string summary_text = io::dump_json(summary);
  staged.add(out / "summary.json", summary_text);
  written.push_back({"summary.json", io::sha256_hex(summary_text)});
  nlohmann::json manifest = io::manifest_json(spec, result, started, written);
  // A replay ran sample i's plant, not the resolved spec's: say which.
  if (draw) {
    manifest["sample"] = summary["sample"];
    manifest["seed"] = draw->seed;  // the plant's seed: sample i's, not the spec's /plant one
  }
  if (!o.junit_file.empty()) {
    // The checks, and the run itself: a failed run fails the report even with no check.
    staged.add(o.junit_file, io::junit_xml(spec.experiment.name,
                                           io::run_cases(outcomes, result.status, result.reason),
                                           result.wall_time_s));
  }
  staged.add(out / "manifest.json", io::dump_json(manifest));
  staged.commit();
  // An older run's time series or trace that this run did not write (turned off, or a sample
  // that never ran) goes, so that every file in DIR is of this run.
  for (const char* name : {"timeseries.csv", "solver_trace.csv"}) {
    bool ours = false;
    for (const auto& w : written) ours |= w.name == name;
    if (ours) continue;
    std::error_code ec;
    std::filesystem::remove(out / name, ec);
    if (ec)
      throw OutputError((out / name).string(), "",
                        std::string("cannot remove an older run's ") + name + ": " + ec.message());
  }

  int failed_checks = 0;
  for (const auto& c : outcomes) failed_checks += c.passed ? 0 : 1;
  if (!o.quiet) {
    std::cout << default_name << ": " << result.status;
    if (!result.ok) std::cout << " (" << result.reason << ")";
    std::cout << ", " << result.solver.steps << " steps, " << result.solver.rhs_evals
              << " rhs evaluations, " << result.wall_time_s * 1e3 << " ms\n";
    for (const auto& j : result.joints)
      std::cout << "  " << j.name << " (" << (j.impedance_controlled ? "IC" : "MC")
                << "): peak square error " << j.peak_square_error << ", max |u| "
                << j.max_abs_torque << '\n';
    for (const auto& c : result.contacts)
      std::cout << "  " << c.name << ": peak normal force " << c.peak_normal_force_N << " N, "
                << c.touchdowns << " touchdowns\n";
    for (const auto& c : outcomes)
      std::cout << "  check " << c.name << ": " << io::check_comparison(c)
                << (c.passed ? " passed" : " FAILED") << '\n';
    std::cout << "  reports in " << out.string() << '\n';
  }
  if (!result.ok) std::cerr << "rpbc: run failed: " << result.reason << '\n';
  return result.ok && failed_checks == 0 ? kExitOk : kExitCheckFailed;
}

}  // namespace

void add_simulate_command(CLI::App& root, Context& ctx) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub =
      root.add_subcommand("simulate", "Simulate one closed-loop experiment and write its reports");
  sub->add_option("spec", o->spec_file, "Experiment spec (JSON)")->required();
  sub->add_option("--out", o->out_dir, "Output directory (default: results/<spec name>)")
      ->check(non_empty_path());
  sub->add_option("--junit", o->junit_file, "Also write the checks as a JUnit XML report");
  sub->add_flag("--solver-trace", o->solver_trace,
                "Also write solver_trace.csv: every accepted solver step, its size and order and "
                "the state that limited it");
  sub->add_flag("--force", o->force, "Overwrite results already in the output directory");
  sub->add_flag("--quiet", o->quiet, "Print nothing but warnings and errors");
  sub->add_option("--sample", o->sample,
                  "Replay Monte Carlo sample I of the spec's /campaign (plant and belt as in "
                  "`rpbc montecarlo`), with its full time series")
      ->transform(decimal_integer())
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            long index = 0;
            const char* end = text.data() + text.size();
            const auto [ptr, ec] = std::from_chars(text.data(), end, index);
            return ec == std::errc() && ptr == end && index >= 0
                       ? ""
                       : "expected a sample index 0, 1, 2, …, got \"" + text + "\"";
          },
          "INDEX"));
  sub->add_option("--seed", o->seed, "With --sample: the campaign's master seed (/campaign/seed)")
      ->check(non_empty_seed());
  add_set_option(*sub, o->sets);
  sub->callback([o, sub, &ctx] {
    o->junit_given = sub->get_option("--junit")->count() > 0;
    ctx.exit_code = run_simulate(*o);
  });
}

}  // namespace rpbc::cli
