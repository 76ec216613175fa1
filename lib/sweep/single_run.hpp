#pragma once
// One sweep point as `rpbc simulate` runs it (without the time series): the same summary.json,
// objective and checks, and the summary's metrics flattened as samples.csv flattens them.
#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "sweep/point_result.hpp"
#include "sweep/sweep_points.hpp"

namespace rpbc::sweep {

// A point's run: its result and the summary.json to write for it (null when cancelled).
struct SinglePointRun {
  PointResult result;
  nlohmann::json summary;
};
SinglePointRun run_single_point(const SweepPoint& point, const std::atomic<bool>* cancel = nullptr);

// The point's result from its summary.json (as run_single_point made it): status, reason,
// checks and the flattened metrics. The checks are evaluated again into `summary` (for a
// summary read back, the same list; the file itself is not rewritten). run_single_point ends
// here too, so a result read back from disk is the one the run gave.
PointResult single_point_result(const SweepPoint& point, nlohmann::json& summary);

// A point whose run an internal error ended (`reason` says so): failed, with no summary and no
// metrics, and one JUnit case, its run's failed status, so that a report shows the failure.
PointResult failed_point_result(const std::string& reason);

// A point an interrupted sweep finished: from `dir`/summary.json, or nothing if it is not there.
std::optional<PointResult> finished_single_point(const SweepPoint& point,
                                                 const std::filesystem::path& dir);

}  // namespace rpbc::sweep
