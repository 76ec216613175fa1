#pragma once
// Which parameter perturbations explain a metric: standardised regression coefficients (SRC)
// of a linear model of the metric in all factors at once, y/σ_y ≈ Σ_k β_k x_k/σ_k, with its
// R² (how much of the metric's variance the linear model explains) and, per factor, the plain
// Pearson correlation. Moments are accumulated row by row (Welford), so memory does not grow
// with the number of samples; the result depends on the row order, which is the index order.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace rpbc::campaign {

struct FactorSensitivity {
  int factor = 0;
  double src = 0;          // β_k
  double correlation = 0;  // Pearson r(x_k, y)
};

struct MetricSensitivity {
  int metric = 0;
  long samples = 0;
  double r_squared = 0;
  std::vector<FactorSensitivity> factors;  // ranked by |β| (then factor order)
  std::string note;  // why there is no ranking (too few samples, constant metric, …)
};

class SensitivityAccumulator {
 public:
  SensitivityAccumulator(int factors, int metrics);
  // One succeeded sample. Non-finite metric values mark that metric as not analysable.
  void add(const double* x, const double* y);
  std::vector<MetricSensitivity> results() const;

 private:
  int p_, m_;
  long n_ = 0;
  Eigen::VectorXd mean_x_, mean_y_, var_y_, dx_, dy_;
  Eigen::MatrixXd cxx_, cxy_;
  std::vector<char> metric_ok_;
};

}  // namespace rpbc::campaign
