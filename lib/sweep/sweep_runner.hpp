#pragma once
// Runs the points of a sweep. Single runs go in parallel over the points; campaigns run one
// point after another with the threads inside each campaign. Results are kept by point
// index, so nothing written depends on the thread count or on which point finished first.
#include <atomic>
#include <filesystem>
#include <functional>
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
};

struct SweepOutcome {
  std::vector<PointResult> results;  // one per point, in index order
  bool interrupted = false;
};

// The directory of point `index` inside a sweep's output directory: points/<index>.
std::filesystem::path point_dir(const std::filesystem::path& out_dir, long index);

// Campaign points write their files into point_dir(out_dir, i) as they finish.
SweepOutcome run_sweep(const std::vector<SweepPoint>& points, bool campaign,
                       const std::filesystem::path& out_dir, const SweepRunOptions& options);

}  // namespace rpbc::sweep
