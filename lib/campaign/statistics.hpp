#pragma once
// Descriptive statistics of one metric over a campaign's succeeded samples.
#include <vector>

namespace rpbc::campaign {

struct MetricStatistics {
  long count = 0;
  double mean = 0, min = 0, max = 0;
  double std = 0;  // the sample standard deviation (n − 1); NaN (null) for one value
  double p5 = 0, p50 = 0, p95 = 0;  // linear interpolation of order statistics (NumPy default)
  double cvar95 = 0;  // mean of the ⌈0.05·n⌉ largest values: the upper tail beyond the p95
  long min_sample = -1, max_sample = -1;  // sample index of the smallest and largest value
};

// The q-quantile (0 ≤ q ≤ 1) of sorted values, Hyndman–Fan type 7.
double quantile_sorted(const std::vector<double>& sorted, double q);

// `values[k]` belongs to sample `indices[k]`, in increasing index order; ties in min and max
// go to the lowest index. count == 0 gives all-zero statistics (reported as null).
MetricStatistics describe(const std::vector<double>& values, const std::vector<long>& indices);

}  // namespace rpbc::campaign
