#pragma once
// One sweep point as `rpbc simulate` runs it (without the time series): the same summary.json,
// objective and checks, and the summary's metrics flattened as samples.csv flattens them.
#include <atomic>

#include "sweep/point_result.hpp"
#include "sweep/sweep_points.hpp"

namespace rpbc::sweep {

PointResult run_single_point(const SweepPoint& point, const std::atomic<bool>* cancel = nullptr);

}  // namespace rpbc::sweep
