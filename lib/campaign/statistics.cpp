#include "campaign/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rpbc::campaign {

double quantile_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw std::logic_error("quantile of no values");
  const double h = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

MetricStatistics describe(const std::vector<double>& values, const std::vector<long>& indices) {
  MetricStatistics s;
  const std::size_t n = values.size();
  s.count = static_cast<long>(n);
  if (n == 0) return s;
  double sum = 0;
  std::size_t imin = 0, imax = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sum += values[k];
    if (values[k] < values[imin]) imin = k;
    if (values[k] > values[imax]) imax = k;
  }
  s.mean = sum / static_cast<double>(n);
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  // One value has no spread to estimate: not 0, which would read as "no variation".
  s.std = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : NAN;
  s.min = values[imin], s.max = values[imax];
  s.min_sample = indices[imin], s.max_sample = indices[imax];
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  s.p5 = quantile_sorted(sorted, 0.05);
  s.p50 = quantile_sorted(sorted, 0.50);
  s.p95 = quantile_sorted(sorted, 0.95);
  const std::size_t tail = static_cast<std::size_t>(std::ceil(0.05 * static_cast<double>(n)));
  double tail_sum = 0;
  for (std::size_t k = n - tail; k < n; ++k) tail_sum += sorted[k];
  s.cvar95 = tail_sum / static_cast<double>(tail);
  return s;
}

}  // namespace rpbc::campaign
