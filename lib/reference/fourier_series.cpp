#include "reference/fourier_series.hpp"

#include <Eigen/QR>
#include <cmath>
#include <numbers>
#include <string>

#include "spec/error.hpp"

namespace rpbc::reference {

void FourierSeries::evaluate(double t, double& x, double& xdot, double& xddot) const {
  double c1, s1;
  fundamental(period_s, t, c1, s1);
  const double w = angular_frequency(period_s);
  double ck = c1;
  double sk = s1;
  double sum = mean, sum_dot = 0.0, sum_ddot = 0.0;
  const double* a = cos_coeff.data();
  const double* b = sin_coeff.data();
  const int h = harmonics();
  double k = 1.0;  // the harmonic's number as a double: exact, and no integer conversion
  for (int i = 0; i < h; ++i, k += 1.0) {
    const double kw = k * w;
    const double harmonic = a[i] * ck + b[i] * sk;
    sum += harmonic;
    sum_dot += kw * (b[i] * ck - a[i] * sk);
    sum_ddot -= kw * kw * harmonic;
    // cos/sin of (k+1) theta from those of k theta and theta.
    const double c_next = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = c_next;
  }
  x = sum, xdot = sum_dot, xddot = sum_ddot;
}

void FourierSeries::fundamental(double period_s, double t, double& c1, double& s1) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double u = t / period_s;
  u -= std::floor(u);  // fraction of the period: keeps the angle small for large t
  const double theta = kTwoPi * u;
  c1 = std::cos(theta);
  s1 = std::sin(theta);
}

double FourierSeries::value(double t) const {
  double x, xd, xdd;
  evaluate(t, x, xd, xdd);
  return x;
}

FourierSeries fit_fourier_series(const std::vector<double>& phase,
                                 const std::vector<double>& values, int harmonics,
                                 double period_s) {
  const std::size_t n = phase.size();
  if (values.size() != n) {
    throw UserError("", "values",
                    std::to_string(values.size()) + " values for " + std::to_string(n) + " phases");
  }
  if (!(std::isfinite(period_s) && period_s > 0.0)) {
    throw UserError("", "period_s",
                    "period must be positive and finite, got " + std::to_string(period_s));
  }
  if (harmonics < 0) {
    throw UserError("", "harmonics",
                    "number of harmonics must be >= 0, got " + std::to_string(harmonics));
  }
  const std::size_t unknowns = 2 * static_cast<std::size_t>(harmonics) + 1;
  if (unknowns > n) {
    throw UserError("", "harmonics",
                    std::to_string(harmonics) + " harmonics need at least " +
                        std::to_string(unknowns) + " samples, have " + std::to_string(n),
                    n == 0 ? "give samples to fit"
                           : "use at most " + std::to_string((n - 1) / 2) + " harmonics");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(phase[i]) || !std::isfinite(values[i])) {
      throw UserError("", "values", "sample " + std::to_string(i) + " is not finite");
    }
  }

  const auto rows = static_cast<Eigen::Index>(n);
  const auto cols = static_cast<Eigen::Index>(unknowns);
  Eigen::MatrixXd a(rows, cols);
  Eigen::VectorXd y(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double theta = 2.0 * std::numbers::pi * phase[static_cast<std::size_t>(i)];
    a(i, 0) = 1.0;
    for (int k = 1; k <= harmonics; ++k) {  // direct sin/cos: accuracy matters more than speed here
      a(i, 2 * k - 1) = std::cos(k * theta);
      a(i, 2 * k) = std::sin(k * theta);
    }
    y(i) = values[static_cast<std::size_t>(i)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < cols) {
    throw UserError("", "harmonics",
                    "the samples do not determine " + std::to_string(harmonics) +
                        " harmonics (only " + std::to_string(qr.rank()) + " of " +
                        std::to_string(cols) + " coefficients are independent)",
                    "use fewer harmonics or samples at more distinct phases");
  }
  const Eigen::VectorXd c = qr.solve(y);

  FourierSeries s;
  s.period_s = period_s;
  s.mean = c(0);
  for (int k = 1; k <= harmonics; ++k) {
    s.cos_coeff.push_back(c(2 * k - 1));
    s.sin_coeff.push_back(c(2 * k));
  }
  s.fit_rms_residual = std::sqrt((a * c - y).squaredNorm() / static_cast<double>(n));
  return s;
}

}  // namespace rpbc::reference
