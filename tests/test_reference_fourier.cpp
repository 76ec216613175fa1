// Fourier fitting and evaluation: exact recovery, analytic derivatives, periodicity, stretching
// of one stride to another period, and the fit quality on the Winter stride.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "reference/fourier_series.hpp"
#include "reference/gait_table.hpp"
#include "spec/error.hpp"

using rpbc::reference::fit_fourier_series;
using rpbc::reference::FourierSeries;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

FourierSeries known_series(double period_s) {
  FourierSeries s;
  s.period_s = period_s;
  s.mean = 0.3;
  s.cos_coeff = {1.2, -0.5, 0.25, 0.0, 0.1};
  s.sin_coeff = {-0.7, 0.4, 0.0, 0.05, -0.2};
  return s;
}

// Unevenly spaced phases in [0, 1), like a recorded stride.
std::vector<double> uneven_phases(int n) {
  std::vector<double> p;
  for (int i = 0; i < n; ++i) p.push_back((i + 0.3 * std::sin(1.7 * i) * 0.5 + 0.15) / n);
  return p;
}

std::string winter_csv() {
  return std::string(RPBC_SOURCE_DIR) + "/experiments/data/winter_stride.csv";
}

}  // namespace

TEST_CASE("reference: fitting an exact trigonometric polynomial recovers it", "[reference]") {
  const FourierSeries truth = known_series(1.1);
  const auto phase = uneven_phases(37);
  std::vector<double> values;
  for (double p : phase) values.push_back(truth.value(p * truth.period_s));

  for (int h : {5, 9}) {  // 9: the extra harmonics must come out zero
    const FourierSeries fit = fit_fourier_series(phase, values, h, truth.period_s);
    REQUIRE(fit.harmonics() == h);
    CHECK(fit.mean == Approx(truth.mean).margin(1e-12));
    for (int k = 0; k < h; ++k) {
      const double a = k < 5 ? truth.cos_coeff[k] : 0.0;
      const double b = k < 5 ? truth.sin_coeff[k] : 0.0;
      CHECK(fit.cos_coeff[k] == Approx(a).margin(1e-12));
      CHECK(fit.sin_coeff[k] == Approx(b).margin(1e-12));
    }
    CHECK(fit.fit_rms_residual < 1e-12);
  }
}

TEST_CASE("reference: Fourier derivatives match central finite differences", "[reference]") {
  const FourierSeries s = known_series(1.1);
  // Step 1e-5 s; the error is truncation (h^2/6 |x'''|) plus rounding (eps |x| / h, or
  // 4 eps |x| / h^2 for the second difference). Measured maxima over this grid: 1.0e-7 on xdot
  // (peak |xdot| 18), 2.7e-6 on xddot from xdot (peak |xddot| 280), 5.6e-5 on xddot from the
  // second difference of x. Tolerances are about 10x those.
  const double h = 1e-5;
  for (double t = -0.4; t < 2.5; t += 0.0731) {
    double x, xd, xdd, xp, xdp, xddp, xm, xdm, xddm;
    s.evaluate(t, x, xd, xdd);
    s.evaluate(t + h, xp, xdp, xddp);
    s.evaluate(t - h, xm, xdm, xddm);
    CHECK((xp - xm) / (2 * h) == Approx(xd).margin(1e-6));
    CHECK((xdp - xdm) / (2 * h) == Approx(xdd).margin(3e-5));
    CHECK((xp - 2 * x + xm) / (h * h) == Approx(xdd).margin(5e-4));
  }
}

TEST_CASE("reference: evaluate matches the direct sum (recurrence accuracy)", "[reference]") {
  FourierSeries s = known_series(0.9);
  for (int k = 5; k < 40; ++k) {  // many harmonics to exercise the recurrence
    s.cos_coeff.push_back(1.0 / (k * k));
    s.sin_coeff.push_back(-0.5 / (k * k));
  }
  for (double t = 0.0; t < 3.0; t += 0.0917) {
    double direct = s.mean;
    for (int k = 1; k <= s.harmonics(); ++k) {
      const double th = kTwoPi * k * t / s.period_s;
      direct += s.cos_coeff[k - 1] * std::cos(th) + s.sin_coeff[k - 1] * std::sin(th);
    }
    CHECK(s.value(t) == Approx(direct).margin(1e-12));
  }
}

TEST_CASE("reference: the fitted series is periodic with its derivatives", "[reference]") {
  const auto table = rpbc::reference::load_gait_csv(winter_csv());
  const FourierSeries s = fit_fourier_series(table.phase(), table.column("knee_deg"), 8, 1.1);
  for (double t = 0.0; t < 1.1; t += 0.05) {
    double x0, xd0, xdd0, x1, xd1, xdd1;
    s.evaluate(t, x0, xd0, xdd0);
    s.evaluate(t + s.period_s, x1, xd1, xdd1);
    CHECK(x1 == Approx(x0).epsilon(1e-12).margin(1e-12));
    CHECK(xd1 == Approx(xd0).epsilon(1e-12).margin(1e-12));
    CHECK(xdd1 == Approx(xdd0).epsilon(1e-12).margin(1e-12));
  }
}

TEST_CASE("reference: 8-harmonic fit of the Winter stride", "[reference]") {
  const auto table = rpbc::reference::load_gait_csv(winter_csv());
  // Measured RMS residuals at the 69 samples (g++ 12, x86-64): hip_height_m 4.18e-4 m,
  // thigh_deg 0.0776 deg, knee_deg 0.0942 deg, ankle_deg 0.176 deg. The bounds sit ~10 % above.
  const std::vector<std::pair<std::string, double>> bounds = {
      {"hip_height_m", 4.6e-4}, {"thigh_deg", 0.085}, {"knee_deg", 0.104}, {"ankle_deg", 0.194}};
  for (const auto& [column, bound] : bounds) {
    INFO(column);
    const FourierSeries s = fit_fourier_series(table.phase(), table.column(column), 8, 1.1);
    CHECK(s.fit_rms_residual < bound);
    CHECK(s.fit_rms_residual > 0.5 * bound);  // a much smaller value would mean a changed fit
  }
}

TEST_CASE("reference: stretching a stride to twice the period", "[reference]") {
  const auto table = rpbc::reference::load_gait_csv(winter_csv());
  const auto& ankle = table.column("ankle_deg");
  const FourierSeries s1 = fit_fourier_series(table.phase(), ankle, 8, 1.1);
  const FourierSeries s2 = fit_fourier_series(table.phase(), ankle, 8, 2.2);
  for (double t = 0.0; t < 2.0; t += 0.0437) {
    double x1, xd1, xdd1, x2, xd2, xdd2;
    s1.evaluate(t, x1, xd1, xdd1);
    s2.evaluate(2 * t, x2, xd2, xdd2);
    CHECK(x2 == Approx(x1).epsilon(1e-12).margin(1e-12));
    CHECK(xd2 == Approx(xd1 / 2).epsilon(1e-12).margin(1e-12));
    CHECK(xdd2 == Approx(xdd1 / 4).epsilon(1e-12).margin(1e-12));
  }
}

TEST_CASE("reference: zero harmonics fit the mean", "[reference]") {
  const std::vector<double> phase = {0.0, 0.25, 0.5, 0.75};
  const FourierSeries s = fit_fourier_series(phase, {1.0, 2.0, 3.0, 6.0}, 0, 1.0);
  double x, xd, xdd;
  s.evaluate(0.3, x, xd, xdd);
  CHECK(x == Approx(3.0));
  CHECK(xd == 0.0);
  CHECK(xdd == 0.0);
}

TEST_CASE("reference: invalid Fourier fits are user errors", "[reference]") {
  const auto phase = uneven_phases(11);
  const std::vector<double> values(phase.size(), 1.0);
  auto pointer_of = [&](int harmonics, double period, const std::vector<double>& v) {
    try {
      fit_fourier_series(phase, v, harmonics, period);
    } catch (const rpbc::UserError& e) {
      return e.pointer();
    }
    return std::string("no error");
  };
  CHECK(pointer_of(-1, 1.0, values) == "harmonics");
  CHECK(pointer_of(6, 1.0, values) == "harmonics");  // 13 unknowns, 11 samples
  CHECK(pointer_of(5, 1.0, values) == "no error");   // 11 unknowns, 11 samples
  CHECK(pointer_of(2, 0.0, values) == "period_s");
  CHECK(pointer_of(2, -1.0, values) == "period_s");
  CHECK(pointer_of(2, 1.0, {1.0, 2.0}) == "values");
  // Four distinct phases repeated: rank 4 < 5 unknowns for 2 harmonics.
  const std::vector<double> repeated = {0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75};
  CHECK_THROWS_AS(fit_fourier_series(repeated, std::vector<double>(8, 1.0), 2, 1.0),
                  rpbc::UserError);
}
