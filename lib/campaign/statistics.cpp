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
  std::size_t imin = 0, imax = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (values[k] < values[imin]) imin = k;
    if (values[k] > values[imax]) imax = k;
  }
  s.min = values[imin], s.max = values[imax];
  s.min_sample = indices[imin], s.max_sample = indices[imax];
  // Sums of deviations from the smallest value: a metric that is the same in every sample gets
  // exactly that mean and a zero spread (a plain sum would leave rounding residue, a mean
  // above the max); the clamp holds the bound against the last rounding of the division.
  const auto mean_from = [](auto first, auto last, double base, double lo, double hi) {
    const double n = static_cast<double>(last - first);
    double sum = 0;
    for (auto it = first; it != last; ++it) sum += *it - base;
    if (!std::isfinite(sum)) {  // deviations beyond the double range (values near ±1e308)
      double mean = 0;
      for (auto it = first; it != last; ++it) mean += *it / n;
      return std::clamp(mean, lo, hi);
    }
    return std::clamp(base + sum / n, lo, hi);
  };
  s.mean = mean_from(values.begin(), values.end(), s.min, s.min, s.max);
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  // One value has no spread to estimate: not 0, which would read as "no variation".
  s.std = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : NAN;
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  s.p5 = quantile_sorted(sorted, 0.05);
  s.p50 = quantile_sorted(sorted, 0.50);
  s.p95 = quantile_sorted(sorted, 0.95);
  const std::size_t tail = static_cast<std::size_t>(std::ceil(0.05 * static_cast<double>(n)));
  const auto tail_begin = sorted.end() - static_cast<std::ptrdiff_t>(tail);
  s.cvar95 = mean_from(tail_begin, sorted.end(), *tail_begin, *tail_begin, s.max);
  return s;
}

}  // namespace rpbc::campaign
