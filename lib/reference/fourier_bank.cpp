#include "reference/fourier_bank.hpp"

#include <cmath>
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

// One group's sums given the fundamental's (c1, s1), lanes [0, lanes) with lanes =
// kBlocks·kLaneBlock when kBlocks > 0 (the sums then live in registers), else g.lanes.
template <int kBlocks>
void evaluate_group(const FourierBank::Group& g, double c1, double s1, double* q, double* qd,
                    double* qdd) {
  constexpr int kFixed = kBlocks * FourierBank::kLaneBlock;
  constexpr int kCapacity = kFixed > 0 ? kFixed : FourierBank::kMaxLanes;
  const int L = kFixed > 0 ? kFixed : g.lanes;
  double sum[kCapacity], sum_dot[kCapacity], sum_ddot[kCapacity];
  for (int l = 0; l < L; ++l) sum[l] = g.mean[l], sum_dot[l] = 0.0, sum_ddot[l] = 0.0;
  // The harmonics by the angle-addition recurrence, as FourierSeries::evaluate.
  double ck = c1, sk = s1;
  const double* a = g.cos_coeff.data();
  const double* b = g.sin_coeff.data();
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
