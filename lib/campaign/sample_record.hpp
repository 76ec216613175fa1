#pragma once
// One row of samples.csv: a campaign sample's identity, plant, status and metrics.
#include <cstdint>
#include <string>
#include <vector>

namespace rpbc::campaign {

struct SampleRecord {
  long index = 0;
  std::uint64_t seed = 0;          // the sample's own stream seed
  std::string status = "ok";       // "ok" or "failed"
  std::string failure;             // category when failed (see sim::RunResult::failure)
  std::string reason;              // what, when, where
  int redraws = 0;                 // non-physical plant draws rejected
  double plant_relative_norm = 0;  // ‖Θ − Θ₀‖ / ‖Θ₀‖
  bool within_rho = false;  // ‖Θ − Θ₀‖ ≤ ρ: the robust bound of the paper's Eq. 13 holds
  std::vector<double> factors;  // relative deviations (layout.factors), NaN when unknown
  std::vector<double> metrics;  // layout.metrics; NaN for a failed sample or no value
  bool cancelled = false;       // interrupted: never written
};

}  // namespace rpbc::campaign
