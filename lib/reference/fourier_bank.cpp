#include "reference/fourier_bank.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace rpbc::reference {

namespace {

// A group's harmonic rates, as FourierSeries::evaluate forms them: k·w with k an exact double.
void fill_rates(FourierBank::Group& g) {
  const double w = FourierSeries::angular_frequency(g.period_s);
  g.rate.resize(g.harmonics);
  g.rate_sq.resize(g.harmonics);
  double k = 1.0;
  for (int i = 0; i < g.harmonics; ++i, k += 1.0) {
    g.rate[i] = k * w;
    g.rate_sq[i] = g.rate[i] * g.rate[i];
  }
}

// Widens a group to `lanes` lanes, the new ones zero (coefficients laid out afresh).
void widen(FourierBank::Group& g, int lanes) {
  std::vector<double> a(static_cast<std::size_t>(g.harmonics) * lanes, 0.0), b = a;
  for (int i = 0; i < g.harmonics; ++i)
    for (int l = 0; l < g.lanes; ++l) {
      a[i * lanes + l] = g.cos_coeff[i * g.lanes + l];
      b[i * lanes + l] = g.sin_coeff[i * g.lanes + l];
    }
  g.cos_coeff = std::move(a);
  g.sin_coeff = std::move(b);
  g.mean.resize(lanes, 0.0);
  g.scale.resize(lanes, 0.0);
  g.offset.resize(lanes, 0.0);
  g.lanes = lanes;
}

// Two lanes in one SSE2 register: the element-wise products and sums are IEEE operations on
// each lane, the same as the scalar ones (GCC's vector extension; the loop over four scalar
// lanes does not vectorise by itself).
using Pair = double __attribute__((vector_size(2 * sizeof(double))));

Pair load_pair(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// One group's sums given the fundamental's (c1, s1), lanes [0, lanes) with lanes =
// kBlocks·kLaneBlock when kBlocks > 0 (the sums then live in registers, two lanes to each),
// else g.lanes.
template <int kBlocks>
void evaluate_group(const FourierBank::Group& g, double c1, double s1, double* q, double* qd,
                    double* qdd) {
  constexpr int kFixed = kBlocks * FourierBank::kLaneBlock;
  static_assert(kFixed % 2 == 0, "lanes go in pairs");
  constexpr int kCapacity = kFixed > 0 ? kFixed : FourierBank::kMaxLanes;
  const int L = kFixed > 0 ? kFixed : g.lanes;
  double sum[kCapacity], sum_dot[kCapacity], sum_ddot[kCapacity];
  // The harmonics by the angle-addition recurrence, as FourierSeries::evaluate.
  double ck = c1, sk = s1;
  const double* a = g.cos_coeff.data();
  const double* b = g.sin_coeff.data();
  if constexpr (kFixed > 0) {
    constexpr int kPairs = kFixed / 2;
    Pair p_sum[kPairs], p_dot[kPairs], p_ddot[kPairs];
    for (int v = 0; v < kPairs; ++v)
      p_sum[v] = load_pair(&g.mean[2 * v]), p_dot[v] = Pair{0.0, 0.0}, p_ddot[v] = p_dot[v];
    for (int i = 0; i < g.harmonics; ++i, a += L, b += L) {
      const Pair kw = {g.rate[i], g.rate[i]}, kw2 = {g.rate_sq[i], g.rate_sq[i]};
      const Pair c = {ck, ck}, s = {sk, sk};
      for (int v = 0; v < kPairs; ++v) {
        const Pair av = load_pair(a + 2 * v), bv = load_pair(b + 2 * v);
        const Pair harmonic = av * c + bv * s;
        p_sum[v] += harmonic;
        p_dot[v] += kw * (bv * c - av * s);
        p_ddot[v] -= kw2 * harmonic;
      }
      const double c_next = ck * c1 - sk * s1;
      sk = sk * c1 + ck * s1;
      ck = c_next;
    }
    std::memcpy(sum, p_sum, sizeof p_sum);
    std::memcpy(sum_dot, p_dot, sizeof p_dot);
    std::memcpy(sum_ddot, p_ddot, sizeof p_ddot);
  } else {
    for (int l = 0; l < L; ++l) sum[l] = g.mean[l], sum_dot[l] = 0.0, sum_ddot[l] = 0.0;
    for (int i = 0; i < g.harmonics; ++i, a += L, b += L) {
      const double kw = g.rate[i], kw2 = g.rate_sq[i];
      for (int l = 0; l < L; ++l) {
        const double harmonic = a[l] * ck + b[l] * sk;
        sum[l] += harmonic;
        sum_dot[l] += kw * (b[l] * ck - a[l] * sk);
        sum_ddot[l] -= kw2 * harmonic;
      }
      const double c_next = ck * c1 - sk * s1;
      sk = sk * c1 + ck * s1;
      ck = c_next;
    }
  }
  for (std::size_t l = 0; l < g.joint.size(); ++l) {
    const int j = g.joint[l];
    q[j] = g.scale[l] * (sum[l] - g.mean[l]) + g.offset[l];  // as Channel::evaluate
    qd[j] = g.scale[l] * sum_dot[l];
    qdd[j] = g.scale[l] * sum_ddot[l];
  }
}

}  // namespace

void FourierBank::add(int joint, const FourierSeries& series, double scale, double offset) {
  const int h = series.harmonics();
  auto it = groups_.begin();
  for (; it != groups_.end(); ++it)
    if (it->period_s == series.period_s && it->harmonics == h) break;
  if (it == groups_.end()) {
    // A new group goes after the last of its period, so that evaluate() shares sin/cos.
    auto after = groups_.end();
    for (auto g = groups_.begin(); g != groups_.end(); ++g)
      if (g->period_s == series.period_s) after = g + 1;
    it = groups_.insert(after, Group{});
    it->period_s = series.period_s;
    it->harmonics = h;
    fill_rates(*it);
  }
  Group& g = *it;
  const int lane = static_cast<int>(g.joint.size());
  if (lane == kMaxDof)
    throw std::logic_error("FourierBank: more than " + std::to_string(kMaxDof) +
                           " channels of one period and number of harmonics");
  if (lane == g.lanes) widen(g, g.lanes + kLaneBlock);
  g.joint.push_back(joint);
  for (int i = 0; i < h; ++i) {
    g.cos_coeff[i * g.lanes + lane] = series.cos_coeff[i];
    g.sin_coeff[i * g.lanes + lane] = series.sin_coeff[i];
  }
  g.mean[lane] = series.mean;
  g.scale[lane] = scale;
  g.offset[lane] = offset;
}

void FourierBank::set_offset(int joint, double offset) {
  for (Group& g : groups_)
    for (std::size_t l = 0; l < g.joint.size(); ++l)
      if (g.joint[l] == joint) g.offset[l] = offset;
}

void FourierBank::evaluate(double t, double* q, double* qd, double* qdd) const {
  double period = NAN, c1 = 0, s1 = 0;  // the previous group's fundamental
  for (const Group& g : groups_) {
    if (g.period_s != period) {
      period = g.period_s;
      FourierSeries::fundamental(period, t, c1, s1);
    }
    switch (g.lanes / kLaneBlock) {
      case 1:
        evaluate_group<1>(g, c1, s1, q, qd, qdd);
        break;
      case 2:
        evaluate_group<2>(g, c1, s1, q, qd, qdd);
        break;
      default:
        evaluate_group<0>(g, c1, s1, q, qd, qdd);
        break;
    }
  }
}

}  // namespace rpbc::reference
