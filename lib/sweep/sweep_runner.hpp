#pragma once
// Runs the points of a sweep. Single runs go in parallel over the points; campaigns run one
// point after another with the threads inside each campaign. Results are kept by point
// index, so nothing written depends on the thread count or on which point finished first.
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sweep/point_result.hpp"
#include "sweep/sweep_points.hpp"

namespace rpbc::sweep {

struct SweepRunOptions {
  int threads = 1;
  const std::atomic<bool>* stop = nullptr;  // SIGINT: stop cleanly
  // Progress, called from one thread at a time: per finished point for single runs, per
  // finished sample for campaigns.
  std::function<void(bool failed)> done;
  // A resume: the points an interrupted sweep finished (finished_points), which are not run
  // again; null or shorter than the grid: none.
  const std::vector<std::optional<PointResult>>* finished = nullptr;
  // A resume of a campaign point part-way: its index, the samples kept and how many failed.
  std::function<void(long point, long kept, long failed)> samples_on_disk;
  std::function<void(long point, const std::string& text)> note;  // for the user, on stderr
};

struct SweepOutcome {
  std::vector<PointResult> results;  // one per point, in index order
  bool interrupted = false;
};

// The directory of point `index` inside a sweep's output directory: points/<index>.
std::filesystem::path point_dir(const std::filesystem::path& out_dir, long index);

// The points whose results an interrupted sweep left in out_dir: a single run's
// points/<i>/summary.json, a campaign point's complete directory (manifest.json is written last).
std::vector<std::optional<PointResult>> finished_points(const std::vector<SweepPoint>& points,
                                                        bool campaign,
                                                        const std::filesystem::path& out_dir);

// Every point writes its files into point_dir(out_dir, i) as it finishes (a single run its
// summary.json, a campaign point its samples one by one), so that an interrupted sweep can be
// resumed: a single run that is not finished runs again, a campaign point continues its
// samples.
SweepOutcome run_sweep(const std::vector<SweepPoint>& points, bool campaign,
                       const std::filesystem::path& out_dir, const SweepRunOptions& options);

}  // namespace rpbc::sweep
