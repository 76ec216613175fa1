#pragma once
// What one sweep point produced: its status and the metrics of its row in sweep.csv.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/junit.hpp"

namespace rpbc::sweep {

struct PointResult {
  std::string status = "ok";         // "ok", "failed" (the run or a sample failed), "check_failed"
  std::string reason;                // why not ok
  std::vector<std::string> columns;  // metric column names, e.g. joints/knee/peak_square_error
  std::vector<double> values;        // one per column; NaN: no value (an empty cell)
  long samples_ok = 0, samples_failed = 0;  // campaigns
  // A single run: its summary.json exists (the sweep writes it as the point finishes, and
  // keeps only this result, not the summary, until its reports are written).
  bool has_summary = false;
  // The point's JUnit cases: its checks, then its run's status (a campaign: all samples ok).
  std::vector<io::CheckOutcome> outcomes;
  bool cancelled = false;  // interrupted: no result
};

}  // namespace rpbc::sweep
