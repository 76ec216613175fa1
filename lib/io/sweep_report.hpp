#pragma once
// The reports of a finished sweep: sweep.csv (tidy, one row per point: point, one column per
// varied pointer, status, reason, for campaigns the sample counts, then the metrics in a fixed
// order) and manifest.json (base spec, axes, points, provenance, wall time, the sweep's
// identity, the SHA-256 of every point's summary.json as it is on disk: the runner wrote those
// as each point finished, campaign points their whole directories), both written before
// either replaces an older one, manifest.json renamed last.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sweep/point_result.hpp"
#include "sweep/sweep_points.hpp"

namespace rpbc::io {

// The metric columns of the table: every point's columns, in first-seen order by point.
std::vector<std::string> sweep_metric_columns(const std::vector<sweep::PointResult>& results);

// sweep.csv (campaigns add samples_ok and samples_failed after reason); numbers in the shortest
// form that parses back to the same double, no value an empty cell. A varied value is written as
// typed, a string value without its JSON quotes.
std::string sweep_csv(const std::vector<sweep::SweepAxis>& axes,
                      const std::vector<sweep::PointResult>& results, bool campaign);

struct SweepRun {
  const sweep::SweepRequest* request = nullptr;
  nlohmann::json resolved_base;  // sweep::resolved_base_spec
  std::string started_utc;
  double wall_time_s = 0;
  int threads = 1;
};

void write_sweep_reports(const std::filesystem::path& out_dir, const SweepRun& run,
                         const std::vector<sweep::PointResult>& results);

// What makes two sweeps the same (so that one may resume the other): the mode, the resolved
// base spec's SHA-256 and those of its input files, the axes, the point count and, for
// campaigns, --samples and --seed. manifest.json carries these same keys.
nlohmann::json sweep_identity(const SweepRun& run, std::size_t point_count);
// The identity keys of a finished sweep's manifest.json.
nlohmann::json sweep_identity_of_manifest(const nlohmann::json& manifest);

// An interrupted sweep's identity, written when it starts and removed when its reports are.
inline constexpr const char* kSweepPartialIdentity = "sweep.partial.json";

// Every point's checks and run status as one JUnit document (`rpbc sweep --junit`): a testsuite
// per point, in point order, named "<the point's spec name> point <i>: <its --vary values>".
std::string sweep_junit_xml(const std::string& name, const std::vector<sweep::SweepPoint>& points,
                            const std::vector<sweep::PointResult>& results, double wall_time_s);

// A UserError naming the field unless a finished sweep's manifest.json (parsed) has the shape
// this rpbc writes, as a hand edit may break it: an object, /files an object, /wall_time_s a
// number if present, /points an array of objects each with a string status.
void check_finished_sweep_manifest(const std::filesystem::path& out_dir,
                                   const nlohmann::json& manifest);

// Every point's result as a finished sweep in `out_dir` left it (its manifest.json parsed and
// checked by check_finished_sweep_manifest, its files checked against their hashes): from each
// point's summary, and for a single run that an internal error ended (no summary) from the
// manifest's status and reason. A UserError when a point's results are gone.
std::vector<sweep::PointResult> finished_sweep_results(const std::vector<sweep::SweepPoint>& points,
                                                       bool campaign,
                                                       const std::filesystem::path& out_dir,
                                                       const nlohmann::json& manifest);

// The files a sweep writes into its output directory (for prepare_output_dir and --force).
std::vector<std::string> sweep_output_names();

}  // namespace rpbc::io
