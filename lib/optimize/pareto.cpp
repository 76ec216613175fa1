#include "optimize/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>

namespace rpbc::optimize {
namespace {

using Points = std::vector<std::vector<double>>;

void check_dimension(std::size_t m, const char* what) {
  if (m < 1 || m > 3)
    throw std::invalid_argument(std::string(what) + ": points need 1 to 3 objectives, not " +
                                std::to_string(m));
}

// The common size of the points (or `fallback` when there are none).
std::size_t dimension_of(const Points& points, std::size_t fallback, const char* what) {
  const std::size_t m = points.empty() ? fallback : points.front().size();
  check_dimension(m, what);
  for (const auto& p : points)
    if (p.size() != m)
      throw std::invalid_argument(std::string(what) + ": points of different sizes");
  return m;
}

bool all_finite(const std::vector<double>& p) {
  return std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); });
}

bool weakly_dominates(const std::vector<double>& a, const std::vector<double>& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] > b[i]) return false;
  return true;
}

// The 2-D staircase of non-dominated points (first objective ascending, second strictly
// descending) and the area it dominates up to (ref1, ref2).
class Staircase {
 public:
  Staircase(double ref1, double ref2) : ref1_(ref1), ref2_(ref2) {}

  // Adds (x, y) unless a point already there weakly dominates it; returns whether it was added.
  bool insert(double x, double y) {
    auto lb = steps_.lower_bound(x);
    // Of the points with first objective ≤ x, the last has the smallest second objective.
    auto last_le = (lb != steps_.end() && lb->first == x) ? lb
                   : lb != steps_.begin()                 ? std::prev(lb)
                                                          : steps_.end();
    if (last_le != steps_.end() && last_le->second <= y) return false;
    // Walk right from x over the strips the new box covers, removing the points it dominates.
    double height = lb != steps_.begin() ? std::prev(lb)->second : ref2_;
    double t = x;
    auto it = lb;
    while (it != steps_.end() && it->second > y) {
      area_ += (it->first - t) * (height - y);
      t = it->first;
      height = it->second;
      it = steps_.erase(it);
    }
    const double t_end = it == steps_.end() ? ref1_ : it->first;
    area_ += (t_end - t) * (height - y);
    steps_.emplace_hint(it, x, y);
    return true;
  }

  double area() const { return area_; }

 private:
  double ref1_, ref2_;
  double area_ = 0;
  std::map<double, double> steps_;
};

// Solves the m×m system E·a = 1 by Gaussian elimination; false when E is (nearly) singular.
bool solve_plane(std::vector<std::vector<double>> e, std::vector<double>& a) {
  const std::size_t m = e.size();
  std::vector<double> rhs(m, 1.0);
  for (std::size_t col = 0; col < m; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < m; ++r)
      if (std::abs(e[r][col]) > std::abs(e[pivot][col])) pivot = r;
    // Entries are normalised to [0, 1], so an absolute threshold is meaningful.
    if (std::abs(e[pivot][col]) < 1e-12) return false;
    std::swap(e[pivot], e[col]);
    std::swap(rhs[pivot], rhs[col]);
    for (std::size_t r = col + 1; r < m; ++r) {
      const double factor = e[r][col] / e[col][col];
      for (std::size_t c = col; c < m; ++c) e[r][c] -= factor * e[col][c];
      rhs[r] -= factor * rhs[col];
    }
  }
  a.assign(m, 0.0);
  for (std::size_t r = m; r-- > 0;) {
    double s = rhs[r];
    for (std::size_t c = r + 1; c < m; ++c) s -= e[r][c] * a[c];
    a[r] = s / e[r][r];
  }
  return true;
}

void compositions(int parts, int total, std::vector<int>& prefix,
                  std::vector<std::vector<double>>& out, int divisions) {
  if (parts == 1) {
    prefix.push_back(total);
    std::vector<double> w;
    w.reserve(prefix.size());
    // k/divisions for every component, so equal lattice coordinates are bitwise equal.
    for (int k : prefix) w.push_back(static_cast<double>(k) / divisions);
    out.push_back(std::move(w));
    prefix.pop_back();
    return;
  }
  for (int k = 0; k <= total; ++k) {
    prefix.push_back(k);
    compositions(parts - 1, total - k, prefix, out, divisions);
    prefix.pop_back();
  }
}

}  // namespace

std::vector<int> non_dominated(const std::vector<std::vector<double>>& points) {
  if (points.empty()) return {};
  dimension_of(points, 0, "non_dominated");
  std::vector<int> order;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (all_finite(points[i])) order.push_back(static_cast<int>(i));
  // A dominator precedes what it dominates in lexicographic order, and the first of equal
  // points precedes its duplicates, so each point need only be tested against the kept ones:
  // whatever dominates a dropped point is itself weakly dominated by a kept point.
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (points[a] != points[b]) return points[a] < points[b];
    return a < b;
  });
  std::vector<int> kept;
  for (int i : order) {
    const bool dropped = std::any_of(kept.begin(), kept.end(),
                                     [&](int k) { return weakly_dominates(points[k], points[i]); });
    if (!dropped) kept.push_back(i);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

double hypervolume(const std::vector<std::vector<double>>& points,
                   const std::vector<double>& reference) {
  const std::size_t m = dimension_of(points, reference.size(), "hypervolume");
  if (reference.size() != m)
    throw std::invalid_argument("hypervolume: the reference and the points differ in size");
  if (!all_finite(reference))
    throw std::invalid_argument("hypervolume: the reference must be finite");
  Points inside;
  for (const auto& p : points) {
    bool below = true;
    // `!(p < ref)` also rejects NaN; -inf would make the volume infinite, so it is skipped too.
    for (std::size_t i = 0; i < m; ++i) below = below && std::isfinite(p[i]) && p[i] < reference[i];
    if (below) inside.push_back(p);
  }
  if (inside.empty()) return 0.0;
  if (m == 1) {
    double best = inside.front()[0];
    for (const auto& p : inside) best = std::min(best, p[0]);
    return reference[0] - best;
  }
  if (m == 2) {
    std::sort(inside.begin(), inside.end());
    double area = 0, floor = reference[1];
    for (const auto& p : inside) {
      if (p[1] >= floor) continue;  // weakly dominated by an earlier point
      area += (reference[0] - p[0]) * (floor - p[1]);
      floor = p[1];
    }
    return area;
  }
  // Sorting by (f3, f1, f2) puts every dominator before what it dominates, so dominated points
  // are rejected by the staircase and never add a slice boundary (bitwise invariance).
  std::sort(inside.begin(), inside.end(), [](const auto& a, const auto& b) {
    return std::tie(a[2], a[0], a[1]) < std::tie(b[2], b[0], b[1]);
  });
  Staircase stairs(reference[0], reference[1]);
  double volume = 0, last_z = inside.front()[2];
  for (const auto& p : inside) {
    const double area_below = stairs.area();
    if (!stairs.insert(p[0], p[1])) continue;
    volume += area_below * (p[2] - last_z);
    last_z = p[2];
  }
  return volume + stairs.area() * (reference[2] - last_z);
}

int knee_point(const std::vector<std::vector<double>>& front) {
  if (front.empty()) throw std::invalid_argument("knee_point: empty front");
  const std::size_t m = dimension_of(front, 0, "knee_point");
  for (const auto& p : front)
    if (!all_finite(p)) throw std::invalid_argument("knee_point: non-finite objective value");
  const std::size_t n = front.size();
  if (m == 1) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < n; ++k)
      if (front[k][0] < front[best][0]) best = k;
    return static_cast<int>(best);
  }
  Points normalised(n, std::vector<double>(m, 0.0));
  for (std::size_t i = 0; i < m; ++i) {
    double lo = front[0][i], hi = front[0][i];
    for (const auto& p : front) lo = std::min(lo, p[i]), hi = std::max(hi, p[i]);
    if (hi > lo)
      for (std::size_t k = 0; k < n; ++k) normalised[k][i] = (front[k][i] - lo) / (hi - lo);
  }
  std::vector<double> sums(n);
  for (std::size_t k = 0; k < n; ++k)
    sums[k] = std::accumulate(normalised[k].begin(), normalised[k].end(), 0.0);
  Points extremes;
  for (std::size_t i = 0; i < m; ++i) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < n; ++k)
      if (front[k][i] < front[best][i] || (front[k][i] == front[best][i] && sums[k] < sums[best]))
        best = k;
    extremes.push_back(normalised[best]);
  }
  std::vector<double> a;
  const bool spans = solve_plane(extremes, a) && std::all_of(a.begin(), a.end(), [](double c) {
                       return std::isfinite(c) && c > 0;
                     });
  if (!spans) a.assign(m, 1.0);
  double norm = 0;
  for (double c : a) norm += c * c;
  norm = std::sqrt(norm);
  std::size_t best = 0;
  double best_distance = -INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    double dot = 0;
    for (std::size_t i = 0; i < m; ++i) dot += a[i] * normalised[k][i];
    const double distance = (1.0 - dot) / norm;
    if (distance > best_distance) best = k, best_distance = distance;
  }
  return static_cast<int>(best);
}

std::vector<std::vector<double>> simplex_lattice_weights(int m, int divisions) {
  check_dimension(m < 0 ? 0 : static_cast<std::size_t>(m), "simplex_lattice_weights");
  if (divisions < 1)
    throw std::invalid_argument("simplex_lattice_weights: divisions must be at least 1");
  // C(d + m − 1, m − 1) for m ≤ 3, in 64 bits: a cap keeps a typo from exhausting memory.
  const long long d = divisions;
  const long long count = m == 1 ? 1 : m == 2 ? d + 1 : (d + 1) * (d + 2) / 2;
  if (count > 1'000'000)
    throw std::invalid_argument("simplex_lattice_weights: more than 10^6 weight vectors");
  std::vector<std::vector<double>> out;
  out.reserve(static_cast<std::size_t>(count));
  std::vector<int> prefix;
  compositions(m, divisions, prefix, out, divisions);
  return out;
}

double chebyshev(const std::vector<double>& f, const std::vector<double>& weights,
                 const std::vector<double>& ideal, const std::vector<double>& nadir,
                 double augmentation) {
  const std::size_t m = f.size();
  check_dimension(m, "chebyshev");
  if (weights.size() != m || ideal.size() != m || nadir.size() != m)
    throw std::invalid_argument("chebyshev: f, weights, ideal and nadir differ in size");
  if (!(augmentation >= 0) || !std::isfinite(augmentation))
    throw std::invalid_argument("chebyshev: the augmentation must be finite and non-negative");
  double worst = -INFINITY, sum = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i]))
      throw std::invalid_argument("chebyshev: weights must be finite and non-negative");
    if (!std::isfinite(ideal[i]) || !std::isfinite(nadir[i]) || nadir[i] < ideal[i])
      throw std::invalid_argument("chebyshev: ideal and nadir must be finite, nadir >= ideal");
    const double range = nadir[i] > ideal[i] ? nadir[i] - ideal[i] : 1.0;
    const double scaled = (f[i] - ideal[i]) / range;
    // std::max would drop a NaN in its second argument; a failed f must not look optimal.
    const double term = weights[i] * scaled;
    worst = std::isnan(term) || term > worst ? term : worst;
    if (std::isnan(worst)) return worst;
    sum += scaled;
  }
  return worst + augmentation * sum;
}

}  // namespace rpbc::optimize
