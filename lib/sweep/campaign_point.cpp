#include "sweep/campaign_point.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "campaign/campaign_runner.hpp"
#include "campaign/samples_log.hpp"
#include "io/atomic_file.hpp"
#include "io/campaign_report.hpp"
#include "io/json_output.hpp"
#include "io/provenance.hpp"
#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "sweep/check_reason.hpp"

namespace rpbc::sweep {

PointResult run_campaign_point(const SweepPoint& point, const std::filesystem::path& dir,
                               const CampaignPointOptions& options) {
  const spec::LoadedSpec& spec = point.spec;
  const spec::LoadedCampaign& loaded = *point.campaign;
  const campaign::CampaignPlan& plan = loaded.plan;
  const campaign::SampleRange range{0, plan.samples};
  const std::string header = plan.layout.header_line();
  PointResult out;
  namespace fs = std::filesystem;
  const fs::path partial = dir / campaign::kSamplesPartial;
  const fs::path id_file = dir / kPointIdentity;
  const nlohmann::json identity = io::campaign_identity(
      spec.resolved, spec.path.parent_path(), plan.seed, plan.samples, 1, 1, range, header);
  // A resume continues the point's samples only if they are of this very campaign: its
  // identity hashes the input files, which a --vary may name. A point killed after samples.csv
  // was complete but before its reports continues from a copy of it (nothing is left to run).
  bool reopen = false, from_complete = false;
  if (options.resume && fs::exists(id_file)) {
    if (spec::load_json_file(id_file) != identity) {
      if (options.note)
        options.note(
            "its samples so far are of another campaign (an input file changed): "
            "starting it over");
    } else if (fs::exists(partial)) {
      reopen = true;
    } else if (fs::exists(dir / "samples.csv")) {
      fs::copy_file(dir / "samples.csv", partial, fs::copy_options::overwrite_existing);
      reopen = from_complete = true;
    }
  }
  if (!reopen) {
    fs::remove_all(dir);  // what an earlier run left goes
    fs::create_directories(dir);
    io::write_file_atomically(id_file, io::dump_json(identity));
  }
  io::remove_temporaries(
      dir, {"samples.csv", "summary.json", "sensitivity.csv", "manifest.json", kPointIdentity});
  nlohmann::json manifest = {{"rpbc_manifest", "1"},
                             {"kind", "montecarlo"},
                             {"spec_file", spec.path.string()},
                             {"resolved_spec", spec.resolved},
                             {"campaign", identity},
                             {"sweep_point", {{"index", point.index}, {"vary", point.assignments}}},
                             {"started_utc", io::utc_timestamp_now()}};

  std::optional<campaign::SamplesLog> opened;
  try {
    opened.emplace(campaign::open_samples_log(plan, range, partial, reopen));
  } catch (const OutputError&) {
    throw;  // the disk, not the file's content
  } catch (const UserError& e) {
    // A row that is not the point's next sample cannot come from a kill. Name the file the
    // user has (not the copy), and the remedy that keeps the rest of the sweep.
    if (from_complete) fs::remove(partial);
    throw UserError(from_complete ? (dir / "samples.csv").string() : e.file(), e.pointer(),
                    e.message(),
                    "delete " + (from_complete ? dir / "samples.csv" : partial).string() +
                        " to run this point again, or start the whole sweep over with --force");
  }
  // Named members, not a structured binding: the lambda below captures `log`, which C++20
  // allows for a binding but clang before 16 rejects (scripts/fuzz.sh builds rpbc with clang 14).
  io::AppendLog& log = opened->log;
  const long resumed_from = range.first + log.lines();
  if (reopen && options.samples_on_disk)
    options.samples_on_disk(log.lines(), opened->failed_on_disk);
  campaign::RunOptions ro;
  ro.threads = options.threads;
  ro.stop = options.stop;
  const auto start = std::chrono::steady_clock::now();
  const campaign::RunOutcome outcome = campaign::run_samples(
      plan, resumed_from, range.end, ro, [&](const campaign::SampleRecord& r) {
        log.append(campaign::format_sample_row(r));
        if (options.sample_done) options.sample_done(r.status != "ok");
      });
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (outcome.interrupted) {
    out.cancelled = true;  // the finished samples stay in samples.csv.partial, for a resume
    return out;
  }
  log.commit(dir / "samples.csv");

  const campaign::AggregateInput in =
      spec::aggregate_input(spec, loaded, dir / "samples.csv", range);
  const campaign::Aggregate agg = io::write_campaign_reports(
      dir, in, {wall, outcome.next_index - resumed_from, options.threads}, std::move(manifest), "");
  fs::remove(id_file);  // the point is finished: its manifest.json names it

  return campaign_point_result(point, agg);
}

PointResult campaign_point_result(const SweepPoint& point, const campaign::Aggregate& agg) {
  PointResult out;
  const nlohmann::json& metrics = agg.summary.at("metrics");
  for (const auto& m : point.campaign->plan.layout.metrics) {
    const nlohmann::json& stats = metrics.at(nlohmann::json::json_pointer(m));
    for (const char* s : kCampaignStatistics) {
      out.columns.push_back(m.substr(1) + "." + s);
      const auto& v = stats.at(s);
      out.values.push_back(v.is_number() ? v.get<double>() : NAN);
    }
  }
  out.samples_failed = agg.failed;
  out.samples_ok = agg.completed - agg.failed;
  if (agg.failed > 0) {
    out.status = "failed";
    out.reason =
        std::to_string(agg.failed) + " of " + std::to_string(agg.completed) + " samples failed";
    std::string kinds;
    for (const auto& [kind, f] : agg.summary.at("failures").items())
      kinds += (kinds.empty() ? "" : ", ") + kind + " " + f.at("count").dump();
    if (!kinds.empty()) out.reason += " (" + kinds + ")";
  } else if (const std::string failed = failed_checks_reason(agg.outcomes); !failed.empty()) {
    out.status = "check_failed";
    out.reason = failed;
  }
  out.outcomes = agg.outcomes;  // the checks and "all samples succeeded"
  return out;
}

std::optional<PointResult> finished_campaign_point(const SweepPoint& point,
                                                   const std::filesystem::path& dir) {
  if (!std::filesystem::exists(dir / "manifest.json")) return std::nullopt;
  const campaign::SampleRange range{0, point.campaign->plan.samples};
  return campaign_point_result(
      point, campaign::aggregate_samples(
                 spec::aggregate_input(point.spec, *point.campaign, dir / "samples.csv", range)));
}

}  // namespace rpbc::sweep
