// Pareto utilities as identities: the front against its O(n²) definition, the hypervolume
// against inclusion–exclusion, knees with known positions, the weight lattice's combinatorics.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "optimize/pareto.hpp"

using namespace rpbc::optimize;
using Points = std::vector<std::vector<double>>;

namespace {

bool finite(const std::vector<double>& p) {
  return std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); });
}

bool dominates(const std::vector<double>& a, const std::vector<double>& b) {
  bool strictly = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    strictly = strictly || a[i] < b[i];
  }
  return strictly;
}

// The definition, literally: finite, dominated by no finite point, no equal finite point earlier.
std::vector<int> brute_front(const Points& pts) {
  std::vector<int> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!finite(pts[i])) continue;
    bool keep = true;
    for (std::size_t j = 0; j < pts.size() && keep; ++j) {
      if (j == i || !finite(pts[j])) continue;
      if (dominates(pts[j], pts[i]) || (j < i && pts[j] == pts[i])) keep = false;
    }
    if (keep) out.push_back(static_cast<int>(i));
  }
  return out;
}

// Σ over non-empty subsets S of (−1)^{|S|+1} · vol(∩ boxes) — exact, exponential in n.
double brute_hypervolume(const Points& pts, const std::vector<double>& ref) {
  Points in;
  for (const auto& p : pts) {
    bool below = true;
    for (std::size_t i = 0; i < ref.size(); ++i) below = below && p[i] < ref[i];
    if (below) in.push_back(p);
  }
  double total = 0;
  for (unsigned mask = 1; mask < (1u << in.size()); ++mask) {
    std::vector<double> corner(ref.size(), -std::numeric_limits<double>::infinity());
    int members = 0;
    for (std::size_t k = 0; k < in.size(); ++k) {
      if (!(mask & (1u << k))) continue;
      ++members;
      for (std::size_t i = 0; i < ref.size(); ++i) corner[i] = std::max(corner[i], in[k][i]);
    }
    double vol = 1;
    for (std::size_t i = 0; i < ref.size(); ++i) vol *= ref[i] - corner[i];
    total += (members % 2 ? 1 : -1) * vol;
  }
  return total;
}

// Small integer grids make ties and exact duplicates common.
Points random_grid_points(std::mt19937_64& rng, int n, int m, int levels, bool with_nonfinite) {
  std::uniform_int_distribution<int> level(0, levels - 1);
  std::uniform_int_distribution<int> percent(0, 99);
  Points pts;
  for (int k = 0; k < n; ++k) {
    std::vector<double> p;
    for (int i = 0; i < m; ++i) p.push_back(level(rng));
    if (with_nonfinite && percent(rng) < 8) {
      const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity()};
      p[percent(rng) % m] = bad[percent(rng) % 3];
    }
    if (!pts.empty() && percent(rng) < 10) p = pts[percent(rng) % pts.size()];  // duplicate
    pts.push_back(p);
  }
  return pts;
}

Points random_real_points(std::mt19937_64& rng, int n, int m) {
  std::uniform_real_distribution<double> u(0, 1);
  Points pts(n, std::vector<double>(m));
  for (auto& p : pts)
    for (auto& v : p) v = u(rng);
  return pts;
}

}  // namespace

TEST_CASE("non_dominated equals the brute-force definition on random sets with ties",
          "[optimize]") {
  std::mt19937_64 rng(20240611);
  std::uniform_int_distribution<int> size(0, 40);
  for (int m : {1, 2, 3}) {
    for (int trial = 0; trial < 300; ++trial) {
      const Points pts = random_grid_points(rng, size(rng), m, 2 + trial % 6, true);
      INFO("m = " << m << ", trial " << trial);
      CHECK(non_dominated(pts) == brute_front(pts));
    }
  }
}

TEST_CASE("kept points are undominated and dropped points are dominated by or equal to one",
          "[optimize]") {
  std::mt19937_64 rng(99);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Points pts =
          trial % 2 ? random_real_points(rng, 200, m) : random_grid_points(rng, 200, m, 8, false);
      const std::vector<int> front = non_dominated(pts);
      REQUIRE(std::is_sorted(front.begin(), front.end()));
      const std::set<int> kept(front.begin(), front.end());
      REQUIRE(kept.size() == front.size());
      for (int k : front)
        for (const auto& q : pts) CHECK_FALSE(dominates(q, pts[k]));
      for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
        if (kept.count(i)) continue;
        const bool covered = std::any_of(front.begin(), front.end(), [&](int k) {
          return dominates(pts[k], pts[i]) || (k < i && pts[k] == pts[i]);
        });
        CHECK(covered);
      }
    }
  }
}

TEST_CASE("non-finite points are never in the front and dominate nothing", "[optimize]") {
  const double inf = std::numeric_limits<double>::infinity();
  const Points pts{{std::nan(""), 0}, {-inf, -inf}, {1, 1}, {2, inf}, {1, 1}, {0.5, 3}};
  CHECK(non_dominated(pts) == std::vector<int>{2, 5});
  CHECK(non_dominated({}).empty());
  CHECK(non_dominated({{std::nan("")}}).empty());
}

TEST_CASE("a single point's hypervolume is the product of its distances to the reference",
          "[optimize]") {
  CHECK(hypervolume({{1.5}}, {4}) == 2.5);
  CHECK(hypervolume({{1, 2}}, {4, 7}) == 3.0 * 5.0);
  CHECK(hypervolume({{1, 2, 3}}, {2, 4, 7}) == 1.0 * 2.0 * 4.0);
  CHECK(hypervolume({}, {1, 1, 1}) == 0);
}

TEST_CASE("two overlapping boxes give their volumes minus the intersection", "[optimize]") {
  // 2-D: [1,4)×[3,5) and [2,4)×[1,5); intersection [2,4)×[3,5).
  CHECK(hypervolume({{1, 3}, {2, 1}}, {4, 5}) == 3 * 2 + 2 * 4 - 2 * 2);
  // 3-D: boxes to (4,4,4) from (1,2,0) and (2,1,3); intersection from (2,2,3).
  const double a = 3 * 2 * 4, b = 2 * 3 * 1, both = 2 * 2 * 1;
  CHECK(hypervolume({{1, 2, 0}, {2, 1, 3}}, {4, 4, 4}) == a + b - both);
  CHECK(hypervolume({{2, 1, 3}, {1, 2, 0}}, {4, 4, 4}) == a + b - both);
}

TEST_CASE("hypervolume equals inclusion-exclusion on random small sets", "[optimize]") {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> size(1, 11);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 200; ++trial) {
      const int n = size(rng);
      // Grid points are exact in binary, so both sides agree to the last bit but for rounding
      // in the alternating sum; real points test general positions.
      const Points pts =
          trial % 2 ? random_real_points(rng, n, m) : random_grid_points(rng, n, m, 5, false);
      const std::vector<double> ref(m, trial % 2 ? 1.0 : 4.0);  // grid points at 4 sit on it
      INFO("m = " << m << ", trial " << trial);
      CHECK(hypervolume(pts, ref) ==
            Approx(brute_hypervolume(pts, ref)).epsilon(1e-12).margin(1e-14));
    }
  }
}

TEST_CASE("3-D points in one plane f3 = c give the 2-D area times the depth", "[optimize]") {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    Points flat = random_real_points(rng, 60, 2), lifted;
    for (auto p : flat) lifted.push_back({p[0], p[1], 0.25});
    CHECK(hypervolume(lifted, {1, 1, 2}) ==
          Approx(hypervolume(flat, {1, 1}) * 1.75).epsilon(1e-14));
  }
}

TEST_CASE("points not strictly below the reference contribute nothing", "[optimize]") {
  const double inf = std::numeric_limits<double>::infinity();
  const Points base{{1, 2, 0}, {2, 1, 3}};
  const double v = hypervolume(base, {4, 4, 4});
  for (const std::vector<double>& extra :
       Points{{4, 0, 0}, {0, 0, 4}, {0, 5, 0}, {std::nan(""), 0, 0}, {-inf, 0, 0}}) {
    Points pts = base;
    pts.push_back(extra);
    CHECK(hypervolume(pts, {4, 4, 4}) == v);
  }
  CHECK(hypervolume({{4, 1}, {1, 4}}, {4, 4}) == 0);
}

TEST_CASE("adding dominated points leaves the hypervolume unchanged to the last bit",
          "[optimize]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 100; ++trial) {
      Points pts = random_real_points(rng, 30, m);
      const std::vector<double> ref(m, 1.1);
      const double before = hypervolume(pts, ref);
      const std::size_t n = pts.size();
      for (std::size_t k = 0; k < n; ++k) {
        std::vector<double> worse = pts[k];
        for (auto& v : worse) v += 0.1 * u(rng);  // dominated by (or equal to) pts[k]
        pts.push_back(worse);
        pts.push_back(pts[k]);  // an exact duplicate
      }
      CHECK(hypervolume(pts, ref) == before);
    }
  }
}

TEST_CASE("hypervolume does not depend on the order of the points", "[optimize]") {
  std::mt19937_64 rng(17);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 50; ++trial) {
      Points pts = random_real_points(rng, 80, m);
      const std::vector<double> ref(m, 1.0);
      const double v = hypervolume(pts, ref);
      for (int shuffle = 0; shuffle < 5; ++shuffle) {
        std::shuffle(pts.begin(), pts.end(), rng);
        CHECK(hypervolume(pts, ref) == v);
      }
    }
  }
}

TEST_CASE("the knee of f2 = 1/f1 over [a, b] is at f1 = sqrt(a b)", "[optimize]") {
  // Normalised, f̂1 + f̂2 is (f1 − a)/(b − a) + (1/f1 − 1/b)/(1/a − 1/b), smallest at f1² = ab.
  std::mt19937_64 rng(1);
  for (const auto& [lo_exp, hi_exp] : {std::pair{-20, 20}, std::pair{-10, 30}}) {
    Points front;
    for (int k = lo_exp; k <= hi_exp; ++k) {
      const double f1 = std::exp2(k / 10.0);
      front.push_back({f1, 1 / f1});
    }
    std::shuffle(front.begin(), front.end(), rng);
    const double expected = std::exp2((lo_exp + hi_exp) / 20.0);
    CHECK(front[knee_point(front)][0] == Approx(expected).epsilon(1e-12));
  }
}

TEST_CASE("the knee of a straight-line front is deterministic", "[optimize]") {
  Points line;
  for (int k = 0; k <= 10; ++k) line.push_back({k / 10.0, 2 - 2 * (k / 10.0)});
  const int knee = knee_point(line);
  CHECK(knee >= 0);
  CHECK(knee < static_cast<int>(line.size()));
  for (int repeat = 0; repeat < 5; ++repeat) CHECK(knee_point(line) == knee);
}

TEST_CASE("a bulge towards the ideal point is the knee of a 3-D front", "[optimize]") {
  // The plane f1 + f2 + f3 = 1 with the point (0.25, 0.25, 0.25) below it; each objective is
  // then scaled and shifted differently, which normalisation must undo.
  Points raw = simplex_lattice_weights(3, 10);
  raw.push_back({0.25, 0.25, 0.25});
  Points front;
  for (int k : non_dominated(raw)) front.push_back(raw[k]);
  std::mt19937_64 rng(8);
  std::shuffle(front.begin(), front.end(), rng);
  for (auto& p : front) p = {3 + 100 * p[0], -1 + 0.01 * p[1], p[2]};
  const std::vector<double> expected{3 + 25.0, -1 + 0.0025, 0.25};
  const auto& knee = front[knee_point(front)];
  CHECK(knee[0] == Approx(expected[0]));
  CHECK(knee[1] == Approx(expected[1]));
  CHECK(knee[2] == Approx(expected[2]));
}

TEST_CASE("the knee is invariant under increasing affine maps of the objectives", "[optimize]") {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> scale(0.1, 10), shift(-5, 5);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 30; ++trial) {
      Points pts = random_real_points(rng, 100, m), front;
      // Square the values so the front is curved and the knee well separated.
      for (auto& p : pts)
        for (auto& v : p) v = v * v;
      for (int k : non_dominated(pts)) front.push_back(pts[k]);
      Points mapped = front;
      for (int i = 0; i < m; ++i) {
        const double s = scale(rng), t = shift(rng);
        for (auto& p : mapped) p[i] = s * p[i] + t;
      }
      INFO("m = " << m << ", trial " << trial);
      CHECK(knee_point(front) == knee_point(mapped));
    }
  }
}

TEST_CASE("the knee is measured from the plane through the extreme points", "[optimize]") {
  // Already normalised. The extremes span a ≈ (0.794, 0.686, 0.524)·f̂ = 1, so the fourth point
  // has the smaller sum (0.9 against 1.0) but the fifth lies deeper below the plane.
  const Points front{{0, 1, 0.6}, {0.6, 0, 1}, {1, 0.3, 0}, {0.4, 0.4, 0.1}, {0.1, 0.2, 0.7}};
  CHECK(knee_point(front) == 4);
}

TEST_CASE("knees of tiny fronts: one point, two points, one objective", "[optimize]") {
  CHECK(knee_point({{1, 2, 3}}) == 0);
  CHECK(knee_point({{1, 2}, {2, 1}}) == 0);  // equal normalised sums: the lower index
  CHECK(knee_point({{2, 1}, {1, 2}}) == 0);
  CHECK(knee_point({{3}, {1}, {2}, {1}}) == 1);
  // A constant objective normalises to 0 and leaves the knee to the others.
  CHECK(knee_point({{0, 5, 1}, {1, 5, 0}, {0.2, 5, 0.2}}) == 2);
}

TEST_CASE("the simplex lattice has C(d+m-1, m-1) distinct rows summing to 1", "[optimize]") {
  for (int m : {1, 2, 3}) {
    for (int d : {1, 2, 3, 4, 7, 12}) {
      const auto w = simplex_lattice_weights(m, d);
      long expected = 1;  // C(d + m − 1, m − 1)
      for (int k = 1; k < m; ++k) expected = expected * (d + k) / k;
      CHECK(static_cast<long>(w.size()) == expected);
      CHECK(std::set<std::vector<double>>(w.begin(), w.end()).size() == w.size());
      CHECK(std::is_sorted(w.begin(), w.end()));  // the documented lexicographic order
      for (const auto& row : w) {
        REQUIRE(static_cast<int>(row.size()) == m);
        CHECK(std::accumulate(row.begin(), row.end(), 0.0) == Approx(1.0).epsilon(1e-15));
        for (double v : row) {
          CHECK(v >= 0);
          CHECK(v * d == Approx(std::round(v * d)).margin(1e-12));
        }
      }
    }
  }
  CHECK(simplex_lattice_weights(2, 4) ==
        Points{{0, 1}, {0.25, 0.75}, {0.5, 0.5}, {0.75, 0.25}, {1, 0}});
}

TEST_CASE("chebyshev is 0 at the ideal point and strictly increasing in every objective",
          "[optimize]") {
  const std::vector<double> ideal{1, -2, 0}, nadir{3, 2, 0};  // the third range is 0 → 1
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<double> w{u(rng), u(rng), u(rng)};
    CHECK(chebyshev(ideal, w, ideal, nadir) == 0);
    std::vector<double> f{1 + 2 * u(rng), -2 + 4 * u(rng), u(rng)};
    const double base = chebyshev(f, w, ideal, nadir);
    for (int i = 0; i < 3; ++i) {
      std::vector<double> worse = f;
      worse[i] += 0.01 + u(rng);
      CHECK(chebyshev(worse, w, ideal, nadir) > base);
    }
  }
}

TEST_CASE("chebyshev matches its formula by hand", "[optimize]") {
  // f̂ = (0.5, 0.25); weighted (0.1, 0.225): max 0.225, plus 0.01 · 0.75.
  CHECK(chebyshev({2, 1}, {0.2, 0.9}, {1, 0}, {3, 4}, 0.01) == Approx(0.225 + 0.0075));
  CHECK(chebyshev({2, 1}, {0.2, 0.9}, {1, 0}, {3, 4}, 0.0) == Approx(0.225));
  // A weakly dominated point is strictly worse although its max term is the same.
  CHECK(chebyshev({2, 1}, {0, 1}, {0, 0}, {4, 4}) < chebyshev({3, 1}, {0, 1}, {0, 0}, {4, 4}));
  CHECK(std::isnan(chebyshev({std::nan(""), 0}, {1, 1}, {0, 0}, {1, 1})));
}

TEST_CASE("invalid sizes and arguments throw invalid_argument", "[optimize]") {
  CHECK_THROWS_AS(non_dominated({{1, 2, 3, 4}}), std::invalid_argument);
  CHECK_THROWS_AS(non_dominated(Points{std::vector<double>{}}), std::invalid_argument);
  CHECK_THROWS_AS(non_dominated({{1, 2}, {1, 2, 3}}), std::invalid_argument);
  CHECK_THROWS_AS(hypervolume({{1, 2}}, {3, 3, 3}), std::invalid_argument);
  CHECK_THROWS_AS(hypervolume({}, {1, 1, 1, 1}), std::invalid_argument);
  CHECK_THROWS_AS(hypervolume({{1, 2}}, {3, std::nan("")}), std::invalid_argument);
  CHECK_THROWS_AS(knee_point({}), std::invalid_argument);
  CHECK_THROWS_AS(knee_point({{1, std::nan("")}}), std::invalid_argument);
  CHECK_THROWS_AS(simplex_lattice_weights(4, 3), std::invalid_argument);
  CHECK_THROWS_AS(simplex_lattice_weights(0, 3), std::invalid_argument);
  CHECK_THROWS_AS(simplex_lattice_weights(2, 0), std::invalid_argument);
  CHECK_THROWS_AS(simplex_lattice_weights(3, 100000), std::invalid_argument);
  CHECK_THROWS_AS(chebyshev({1, 2}, {1}, {0, 0}, {1, 1}), std::invalid_argument);
  CHECK_THROWS_AS(chebyshev({1, 2}, {1, -1}, {0, 0}, {1, 1}), std::invalid_argument);
  CHECK_THROWS_AS(chebyshev({1, 2}, {1, 1}, {0, 2}, {1, 1}), std::invalid_argument);
}
