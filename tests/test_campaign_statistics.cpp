// Campaign statistics and sensitivity as identities: known quantiles, an exact linear model's
// standardised coefficients, and order-independent bookkeeping.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "campaign/sensitivity.hpp"
#include "campaign/statistics.hpp"

using namespace rpbc::campaign;

TEST_CASE("quantiles interpolate order statistics as NumPy's default", "[campaign]") {
  const std::vector<double> v{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  CHECK(quantile_sorted(v, 0.0) == 1);
  CHECK(quantile_sorted(v, 1.0) == 10);
  CHECK(quantile_sorted(v, 0.5) == Approx(5.5).epsilon(1e-15));
  CHECK(quantile_sorted(v, 0.05) == Approx(1.45).epsilon(1e-15));  // numpy: 1.45
  CHECK(quantile_sorted(v, 0.95) == Approx(9.55).epsilon(1e-15));  // numpy: 9.55
  CHECK(quantile_sorted({42.0}, 0.95) == 42);
}

TEST_CASE("describe gives moments, extremes with their samples, and the CVaR tail", "[campaign]") {
  std::vector<double> values;
  std::vector<long> indices;
  for (int i = 0; i < 40; ++i) {
    values.push_back(i % 7);  // 0…6 repeating: ties in min and max
    indices.push_back(100 + i);
  }
  const MetricStatistics s = describe(values, indices);
  CHECK(s.count == 40);
  double mean = 0;
  for (double v : values) mean += v / 40;
  CHECK(s.mean == Approx(mean).epsilon(1e-14));
  double ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  CHECK(s.std == Approx(std::sqrt(ss / 39)).epsilon(1e-14));
  CHECK(s.min == 0);
  CHECK(s.min_sample == 100);  // the first of the ties
  CHECK(s.max == 6);
  CHECK(s.max_sample == 106);
  // ⌈0.05·40⌉ = 2 largest values, both 6.
  CHECK(s.cvar95 == 6);
  CHECK(s.cvar95 >= s.p95);
  // Distinct tail values: the mean of the ⌈0.05·n⌉ largest, not the max.
  std::vector<double> ramp;
  std::vector<long> idx;
  for (int i = 1; i <= 41; ++i) ramp.push_back(i), idx.push_back(i);
  const MetricStatistics r = describe(ramp, idx);  // ⌈2.05⌉ = 3 largest: 39, 40, 41
  CHECK(r.cvar95 == Approx(40.0).epsilon(1e-15));
  CHECK(r.p95 == Approx(39.0).epsilon(1e-15));  // h = 0.95·40 = 38 → the 39th value
  CHECK(describe({}, {}).count == 0);
  // One value has a mean and extremes but no spread: the standard deviation is NaN (null in
  // summary.json), not 0.
  const MetricStatistics one = describe({2.5}, {7});
  CHECK(one.count == 1);
  CHECK(one.mean == 2.5);
  CHECK(one.p95 == 2.5);
  CHECK(std::isnan(one.std));
  CHECK(describe({2.5, 3.5}, {7, 8}).std == Approx(std::sqrt(0.5)).epsilon(1e-15));
}

TEST_CASE("a metric the same in every sample has that mean and CVaR and no spread", "[campaign]") {
  // 108.98448616208756 N summed 100 times and divided by 100 gives …766, above the max: the
  // statistics must stay within [min, max] and a constant must have a zero spread.
  for (const double x : {108.98448616208756, 0.1, 54.49223010951968, 1e-300, -3.3}) {
    for (const int n : {2, 7, 20, 100, 1001}) {
      const std::vector<double> values(n, x);
      std::vector<long> indices(n);
      for (int i = 0; i < n; ++i) indices[i] = i;
      const MetricStatistics s = describe(values, indices);
      INFO(x << " x " << n);
      CHECK(s.mean == x);
      CHECK(s.std == 0);
      CHECK(s.cvar95 == x);
      CHECK(s.p5 == x);
      CHECK(s.p95 == x);
    }
  }
  // Deviations from the min beyond the double range: still the mean (0 here), not the max.
  const MetricStatistics wide = describe({-1e308, 1e308}, {0, 1});
  CHECK(wide.mean == 0);
  // Near-constant values: every statistic within [min, max].
  std::mt19937_64 gen(3);
  std::uniform_int_distribution<int> ulps(0, 2);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> values;
    std::vector<long> indices;
    for (int i = 0; i < 97; ++i) {
      double v = 805.0617;
      for (int k = ulps(gen); k > 0; --k) v = std::nextafter(v, 1e9);
      values.push_back(v), indices.push_back(i);
    }
    const MetricStatistics s = describe(values, indices);
    CHECK(s.mean >= s.min);
    CHECK(s.mean <= s.max);
    CHECK(s.cvar95 >= s.p95);
    CHECK(s.cvar95 <= s.max);
  }
}

TEST_CASE("an exact linear metric has R² = 1 and SRC β_k = a_k σ_k / σ_y", "[campaign]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const int p = 4, n = 500;
  const double a[p] = {3.0, -1.0, 0.0, 0.5};
  SensitivityAccumulator acc(p + 1, 2);  // factor 4 never varies
  std::vector<std::vector<double>> xs;
  std::vector<double> ys;
  for (int i = 0; i < n; ++i) {
    double x[p + 1], y[2];
    for (int k = 0; k < p; ++k) x[k] = u(rng) * (k + 1);
    x[p] = 0.25;
    y[0] = 2.0;
    for (int k = 0; k < p; ++k) y[0] += a[k] * x[k];
    y[1] = 7.0;  // a constant metric
    acc.add(x, y);
    xs.emplace_back(x, x + p + 1);
    ys.push_back(y[0]);
  }
  auto sd = [&](auto get) {
    double m = 0, s = 0;
    for (int i = 0; i < n; ++i) m += get(i) / n;
    for (int i = 0; i < n; ++i) s += (get(i) - m) * (get(i) - m);
    return std::sqrt(s / (n - 1));
  };
  const double sy = sd([&](int i) { return ys[i]; });
  const auto results = acc.results();
  REQUIRE(results.size() == 2);
  const MetricSensitivity& r = results[0];
  REQUIRE(r.note.empty());
  CHECK(r.r_squared == Approx(1.0).epsilon(1e-10));
  REQUIRE(r.factors.size() == p);   // the constant factor is left out
  CHECK(r.factors[0].factor == 0);  // ranked by |β|
  for (const auto& f : r.factors) {
    const double sk = sd([&](int i) { return xs[i][f.factor]; });
    CHECK(f.src == Approx(a[f.factor] * sk / sy).margin(1e-10));
  }
  CHECK_FALSE(results[1].note.empty());
}

TEST_CASE("sensitivity needs more samples than factors", "[campaign]") {
  SensitivityAccumulator acc(5, 1);
  for (int i = 0; i < 4; ++i) {
    const double x[5] = {1.0 * i, 2.0 * i * i, 0.5 - i, 3.0 * (i % 2), 1.0 * i * i * i};
    const double y[1] = {1.0 * i};
    acc.add(x, y);
  }
  const auto r = acc.results();
  CHECK(r[0].factors.empty());
  CHECK(r[0].note.find("needs at least") != std::string::npos);
  // Plenty of samples, but the second factor is twice the first: collinear, said as such.
  SensitivityAccumulator collinear(2, 1);
  for (int i = 0; i < 50; ++i) {
    const double x[2] = {std::sin(1.0 * i), 2 * std::sin(1.0 * i)};
    const double y[1] = {std::cos(0.3 * i) + x[0]};
    collinear.add(x, y);
  }
  const auto c = collinear.results();
  CHECK(c[0].factors.empty());
  CHECK_THAT(c[0].note, Catch::Contains("collinear"));
}

TEST_CASE("sensitivity of a campaign with no or one succeeded sample says so", "[campaign]") {
  SensitivityAccumulator none(3, 2);
  for (const auto& r : none.results()) {
    CHECK(r.factors.empty());
    CHECK(r.note == "no sample succeeded");  // not "the metric is the same in every sample"
  }
  SensitivityAccumulator one(3, 1);
  const double x[3] = {1, 2, 3}, y[1] = {4};
  one.add(x, y);
  CHECK(one.results().at(0).note == "only one sample succeeded");
}
