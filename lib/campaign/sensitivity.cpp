#include "campaign/sensitivity.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace rpbc::campaign {

SensitivityAccumulator::SensitivityAccumulator(int factors, int metrics)
    : p_(factors),
      m_(metrics),
      mean_x_(Eigen::VectorXd::Zero(factors)),
      mean_y_(Eigen::VectorXd::Zero(metrics)),
      var_y_(Eigen::VectorXd::Zero(metrics)),
      dx_(factors),
      dy_(metrics),
      cxx_(Eigen::MatrixXd::Zero(factors, factors)),
      cxy_(Eigen::MatrixXd::Zero(factors, metrics)),
      metric_ok_(metrics, 1) {}

void SensitivityAccumulator::add(const double* x, const double* y) {
  for (int k = 0; k < p_; ++k)
    if (!std::isfinite(x[k])) return;  // a sample without a plant explains nothing
  ++n_;
  const double inv_n = 1.0 / static_cast<double>(n_);
  // Co-moment update: C += (x − x̄_old)(y − ȳ_new)ᵀ.
  for (int k = 0; k < p_; ++k) {
    dx_[k] = x[k] - mean_x_[k];
    mean_x_[k] += dx_[k] * inv_n;
  }
  for (int j = 0; j < m_; ++j) {
    if (!std::isfinite(y[j])) {
      metric_ok_[j] = 0;
      dy_[j] = 0;
      continue;
    }
    dy_[j] = y[j] - mean_y_[j];
    mean_y_[j] += dy_[j] * inv_n;
  }
  for (int a = 0; a < p_; ++a)
    for (int b = 0; b < p_; ++b) cxx_(a, b) += dx_[a] * (x[b] - mean_x_[b]);
  for (int j = 0; j < m_; ++j) {
    if (!metric_ok_[j]) continue;
    const double ey = y[j] - mean_y_[j];
    var_y_[j] += dy_[j] * ey;
    for (int a = 0; a < p_; ++a) cxy_(a, j) += dx_[a] * ey;
  }
}

std::vector<MetricSensitivity> SensitivityAccumulator::results() const {
  // Factors that vary at all (a parameter that is zero stays zero under relative draws).
  std::vector<int> active;
  for (int k = 0; k < p_; ++k)
    if (cxx_(k, k) > 1e-300 * std::max(1.0, static_cast<double>(n_))) active.push_back(k);
  const int q = static_cast<int>(active.size());
  Eigen::MatrixXd R(q, q);
  for (int a = 0; a < q; ++a)
    for (int b = 0; b < q; ++b)
      R(a, b) = cxx_(active[a], active[b]) /
                std::sqrt(cxx_(active[a], active[a]) * cxx_(active[b], active[b]));
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(R);
  const bool solvable = q > 0 && n_ >= q + 2 && ldlt.info() == Eigen::Success &&
                        ldlt.isPositive() &&
                        ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff();
  std::vector<MetricSensitivity> out;
  for (int j = 0; j < m_; ++j) {
    MetricSensitivity s;
    s.metric = j;
    s.samples = n_;
    if (n_ < 2) {  // no variance to explain: said as such, not as a constant metric
      s.note = n_ == 0 ? "no sample succeeded" : "only one sample succeeded";
    } else if (!metric_ok_[j]) {
      s.note = "the metric has no value in some succeeded samples";
    } else if (!(var_y_[j] > 0)) {
      s.note = "the metric is the same in every sample";
    } else if (!solvable) {
      // Too few rows, or factors that are (near) linear combinations of each other.
      s.note = q == 0       ? "no factor varies"
               : n_ < q + 2 ? "needs at least " + std::to_string(q + 2) +
                                  " succeeded samples for " + std::to_string(q) + " factors"
                            : "the factors are collinear: their effects cannot be separated";
    }
    if (!s.note.empty()) {
      out.push_back(s);
      continue;
    }
    Eigen::VectorXd r(q);
    for (int a = 0; a < q; ++a)
      r[a] = cxy_(active[a], j) / std::sqrt(cxx_(active[a], active[a]) * var_y_[j]);
    const Eigen::VectorXd beta = ldlt.solve(r);
    s.r_squared = r.dot(beta);
    for (int a = 0; a < q; ++a) s.factors.push_back({active[a], beta[a], r[a]});
    std::stable_sort(s.factors.begin(), s.factors.end(), [](const auto& x, const auto& y) {
      return std::abs(x.src) > std::abs(y.src);
    });
    out.push_back(s);
  }
  return out;
}

}  // namespace rpbc::campaign
