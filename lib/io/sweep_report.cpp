#include "io/sweep_report.hpp"

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/campaign_report.hpp"
#include "io/csv_cells.hpp"
#include "io/json_output.hpp"
#include "io/junit.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"
#include "spec/error.hpp"
#include "spec/overrides.hpp"
#include "sweep/single_run.hpp"
#include "sweep/sweep_runner.hpp"

namespace rpbc::io {

namespace {

std::string cell_value(const std::string& typed) {
  const nlohmann::json v = spec::parse_override_value(typed);
  return v.is_string() ? v.get<std::string>() : typed;
}

}  // namespace

std::vector<std::string> sweep_metric_columns(const std::vector<sweep::PointResult>& results) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& r : results)
    for (const auto& c : r.columns)
      if (seen.insert(c).second) out.push_back(c);
  return out;
}

std::string sweep_csv(const std::vector<sweep::SweepAxis>& axes,
                      const std::vector<sweep::PointResult>& results, bool campaign) {
  const std::vector<std::string> metrics = sweep_metric_columns(results);
  std::string out = "point";
  for (const auto& a : axes) append_text_cell(out += ',', a.pointer);
  out += campaign ? ",status,reason,samples_ok,samples_failed" : ",status,reason";
  for (const auto& m : metrics) append_text_cell(out += ',', m);
  out += '\n';
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    out += std::to_string(i);
    const auto coords = sweep::point_coordinates(axes, static_cast<long>(i));
    for (std::size_t k = 0; k < axes.size(); ++k)
      append_text_cell(out += ',', cell_value(axes[k].values[coords[k]]));
    append_text_cell(out += ',', r.status);
    append_text_cell(out += ',', r.reason);
    if (campaign)
      out += ',' + std::to_string(r.samples_ok) + ',' + std::to_string(r.samples_failed);
    std::map<std::string, double> values;
    for (std::size_t j = 0; j < r.columns.size(); ++j) values.emplace(r.columns[j], r.values[j]);
    for (const auto& m : metrics) {
      out += ',';
      if (const auto it = values.find(m); it != values.end()) append_number_cell(out, it->second);
    }
    out += '\n';
  }
  return out;
}

std::string sweep_junit_xml(const std::string& name, const std::vector<sweep::SweepPoint>& points,
                            const std::vector<sweep::PointResult>& results, double wall_time_s) {
  if (points.size() != results.size())
    throw std::logic_error("sweep_junit_xml: one result per point expected");
  std::vector<JUnitSuite> suites;
  suites.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    // (A --vary of /name names its points' suites; the document keeps the sweep's name.)
    std::string suite =
        points[i].spec.experiment.name + " point " + std::to_string(points[i].index) + ":";
    for (const auto& a : points[i].assignments) suite += " " + a;
    suites.push_back({std::move(suite), results[i].outcomes, 0.0});
  }
  return junit_xml_suites(name, suites, wall_time_s);
}

void check_finished_sweep_manifest(const std::filesystem::path& out_dir,
                                   const nlohmann::json& manifest) {
  const std::string file = (out_dir / "manifest.json").string();
  const std::string hint = "start the sweep over with --force";
  if (!manifest.is_object()) throw UserError(file, "", "not a JSON object", hint);
  if (!manifest.contains("files") || !manifest["files"].is_object())
    throw UserError(file, "/files", "missing or not an object", hint);
  if (manifest.contains("wall_time_s") && !manifest["wall_time_s"].is_number())
    throw UserError(file, "/wall_time_s", "not a number", hint);
  if (!manifest.contains("points") || !manifest["points"].is_array())
    throw UserError(file, "/points", "missing or not an array", hint);
  const nlohmann::json& points = manifest["points"];
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string where = "/points/" + std::to_string(i);
    if (!points[i].is_object()) throw UserError(file, where, "not an object", hint);
    if (!points[i].contains("status") || !points[i]["status"].is_string())
      throw UserError(file, where + "/status", "missing or not a string", hint);
  }
}

std::vector<sweep::PointResult> finished_sweep_results(const std::vector<sweep::SweepPoint>& points,
                                                       bool campaign,
                                                       const std::filesystem::path& out_dir,
                                                       const nlohmann::json& manifest) {
  std::vector<sweep::PointResult> results;
  check_finished_sweep_manifest(out_dir, manifest);
  const std::string manifest_file = (out_dir / "manifest.json").string();
  const nlohmann::json& listed = manifest["points"];
  const nlohmann::json& files = manifest["files"];
  auto found = sweep::finished_points(points, campaign, out_dir);
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (found[i]) {
      results.push_back(std::move(*found[i]));
      continue;
    }
    // A single run that an internal error ended wrote no summary: its status and reason are
    // the manifest's (which a manifest before this field lacks).
    const std::string summary = "points/" + std::to_string(i) + "/summary.json";
    const nlohmann::json* entry = i < listed.size() ? &listed[i] : nullptr;
    const bool never_had_one =
        !campaign && !files.contains(summary) && entry && entry->at("status") == "failed";
    if (!never_had_one)
      throw UserError(
          out_dir.string(), "",
          "a point of this finished sweep has lost its results (points/" + std::to_string(i) + ")",
          "start the sweep over with --force");
    if (entry->contains("reason") && !entry->at("reason").is_string())
      throw UserError(manifest_file, "/points/" + std::to_string(i) + "/reason", "not a string",
                      "start the sweep over with --force");
    if (!entry->contains("reason"))
      throw UserError(manifest_file, "/points/" + std::to_string(i),
                      "this manifest predates the points' reasons (an older rpbc), so point " +
                          std::to_string(i) + ", which has no summary, cannot be reported",
                      "start the sweep over with --force");
    results.push_back(sweep::failed_point_result(entry->at("reason").get<std::string>()));
  }
  return results;
}

std::vector<std::string> sweep_output_names() {
  return {"sweep.csv", "manifest.json", "points", kSweepPartialIdentity};
}

nlohmann::json sweep_identity(const SweepRun& run, std::size_t point_count) {
  const sweep::SweepRequest& request = *run.request;
  nlohmann::json id = {{"mode", request.campaign() ? "montecarlo" : "simulate"},
                       {"resolved_base_spec_sha256", sha256_hex(compact_json(run.resolved_base))},
                       // The base spec's files; null for one it cannot read (a --vary may name
                       // another at every point).
                       {"inputs_sha256", input_file_hashes(run.resolved_base,
                                                           request.spec_file.parent_path(), true)},
                       {"axes", sweep::axes_json(request.axes)},
                       {"point_count", point_count}};
  if (request.campaign()) {
    id["samples"] = request.samples;
    id["seed"] =
        request.seed.empty() ? nlohmann::json(nullptr) : spec::parse_override_value(request.seed);
  }
  return id;
}

nlohmann::json sweep_identity_of_manifest(const nlohmann::json& manifest) {
  nlohmann::json id = nlohmann::json::object();
  for (const char* key : {"mode", "resolved_base_spec_sha256", "inputs_sha256", "axes",
                          "point_count", "samples", "seed"})
    if (manifest.contains(key)) id[key] = manifest[key];
  return id;
}

void write_sweep_reports(const std::filesystem::path& out_dir, const SweepRun& run,
                         const std::vector<sweep::PointResult>& results) {
  const sweep::SweepRequest& request = *run.request;
  nlohmann::json files = nlohmann::json::object();
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const long index = static_cast<long>(i);
    const std::filesystem::path dir = sweep::point_dir(out_dir, index);
    const std::string relative = "points/" + std::to_string(i) + "/summary.json";
    // Every point's summary.json was written as it finished (a resumed point's by the run
    // before). A single run that an internal error ended has none: a resume runs it again.
    if (request.campaign() || results[i].has_summary)
      files[relative] = {{"sha256", sha256_file_hex(dir / "summary.json")}};
    points.push_back({{"index", index},
                      {"vary", sweep::point_overrides_json(request.axes, index)},
                      {"status", results[i].status},
                      {"reason", results[i].reason},
                      {"dir", "points/" + std::to_string(i)}});
  }
  const std::string csv = sweep_csv(request.axes, results, request.campaign());
  // Both written before either replaces an older sweep's, the manifest renamed last.
  StagedFiles staged;
  staged.add(out_dir / "sweep.csv", csv);
  files["sweep.csv"] = {{"sha256", sha256_hex(csv)}};

  nlohmann::json manifest = {{"rpbc_manifest", "1"},
                             {"kind", "sweep"},
                             {"spec_file", request.spec_file.string()},
                             {"set", request.sets},
                             {"resolved_base_spec", run.resolved_base},
                             {"points", points},
                             {"provenance", provenance()},
                             {"started_utc", run.started_utc},
                             {"wall_time_s", run.wall_time_s},
                             {"threads", run.threads},
                             {"files", files}};
  manifest.update(sweep_identity(run, results.size()));
  staged.add(out_dir / "manifest.json", dump_json(manifest));
  staged.commit();
}

}  // namespace rpbc::io
