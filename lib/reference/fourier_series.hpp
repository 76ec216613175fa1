#pragma once
// A periodic signal as a truncated Fourier series, so a reference and its first two
// derivatives are one smooth function of time with exact analytic derivatives.
#include <numbers>
#include <vector>

namespace rpbc::reference {

struct FourierSeries {
  double period_s = 1.0;
  double mean = 0.0;                         // constant term
  std::vector<double> cos_coeff, sin_coeff;  // index k-1 holds harmonic k = 1..H
  double fit_rms_residual = 0.0;             // RMS of (series - samples) at the fit samples

  int harmonics() const { return static_cast<int>(cos_coeff.size()); }

  // x(t) = mean + sum_k a_k cos(k w t) + b_k sin(k w t), w = 2 pi / period_s, with its exact
  // first and second derivatives. No allocation; one sin/cos pair per call (the harmonics come
  // from the angle-addition recurrence), and t is reduced modulo the period first so that
  // t and t + period give the same result to rounding.
  void evaluate(double t, double& x, double& xdot, double& xddot) const;
  // The fundamental's (cos, sin) at t for a period: every series of that period shares it.
  static void fundamental(double period_s, double t, double& c1, double& s1);
  // w = 2π / period_s; harmonic k's rate is k·w with k an exact double (FourierBank forms the
  // rates as evaluate() does from this).
  static double angular_frequency(double period_s) { return 2.0 * std::numbers::pi / period_s; }
  double value(double t) const;
};

// Least-squares fit of `harmonics` harmonics to samples (phase_i, values_i): the phase in
// [0, 1) of a stride is mapped to time phase * period_s, which is how one recorded stride is
// stretched to any period (the coefficients do not depend on period_s; only the time scale
// does). Solved with Eigen's ColPivHouseholderQR on the (n x 2H+1) design matrix rather than
// the normal equations, whose condition number is the square of the design matrix's.
// UserError (pointer "harmonics") if harmonics < 0, 2*harmonics + 1 > number of samples, or the
// samples do not determine the coefficients (repeated phases); pointer "period_s" if the
// period is not positive and finite; pointer "values" for mismatched or non-finite samples.
FourierSeries fit_fourier_series(const std::vector<double>& phase,
                                 const std::vector<double>& values, int harmonics, double period_s);

}  // namespace rpbc::reference
