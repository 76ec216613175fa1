#include "sim/polynomial_reader.hpp"

#include <cvode/cvode.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace rpbc::sim {

namespace {

// The order, step and time of the last step's polynomial, as CVodeGetDky reads them (cv_q,
// cv_h, cv_tn): after a successful CVode call they are the last step's qu, hu and t_n
// (cvCompleteStep sets qu = q and hu = h; q and h change again only inside the next step).
bool last_step_polynomial(void* mem, int& q, double& h, double& tn) {
  return CVodeGetLastOrder(mem, &q) == CV_SUCCESS && CVodeGetLastStep(mem, &h) == CV_SUCCESS &&
         CVodeGetCurrentTime(mem, &tn) == CV_SUCCESS && q >= 1 &&
         q < kernels::LinearCombinationProbe::kMaxVectors;
}

// CVodeGetDky(t, 0 or 1) of CVODE 6.4 (cvode.c) over the known Nordsieck vectors: its range
// test with its slack, its coefficients built in its order (c_j = s^j for x, j·s^(j−1) for ẋ,
// s = (t − t_n)/h), the same fused-combination and scale kernels, and h⁻¹ as SUNRpowerI forms
// it. False when it cannot (a vector not yet known, t outside the step): the caller then asks
// CVODE.
bool sum_nordsieck(N_Vector const* zn, int known, N_Vector out, int q, double h, double tn,
                   double t, double* x, double* xdot, int n) {
  if (q + 1 > known) return false;
  constexpr double kFuzzFactor = 100.0;  // cvode.c's FUZZ_FACTOR
  double tfuzz = kFuzzFactor * DBL_EPSILON * (std::abs(tn) + std::abs(h));
  if (h < 0) tfuzz = -tfuzz;
  const double tp = tn - h - tfuzz, tn1 = tn + tfuzz;
  if ((t - tp) * (t - tn1) > 0) return false;
  const double s = (t - tn) / h;
  constexpr int kMax = kernels::LinearCombinationProbe::kMaxVectors;
  // s^j as CVODE forms it, 1·s·…·s left to right: the running product has the same bits.
  double power[kMax];
  power[0] = 1.0;
  for (int j = 1; j <= q; ++j) power[j] = power[j - 1] * s;
  double c[kMax];
  N_Vector X[kMax];
  int nvec = 0;
  for (int j = q; j >= 0; --j, ++nvec) {
    c[nvec] = power[j];
    X[nvec] = zn[j];
  }
  if (out->ops->nvlinearcombination(nvec, c, X, out) != 0) return false;
  std::copy(NV_DATA_S(out), NV_DATA_S(out) + n, x);
  if (!xdot) return true;
  nvec = 0;
  for (int j = q; j >= 1; --j, ++nvec) {
    double cj = 1.0;
    cj *= j;
    for (int i = 0; i < j - 1; ++i) cj *= s;
    c[nvec] = cj;
    X[nvec] = zn[j];
  }
  if (out->ops->nvlinearcombination(nvec, c, X, out) != 0) return false;
  double h_power = 1.0;
  h_power *= h;
  out->ops->nvscale(1.0 / h_power, out, out);
  std::copy(NV_DATA_S(out), NV_DATA_S(out) + n, xdot);
  return true;
}

// Arms a probe for the scope (disarmed also if CVODE's error handler throws).
struct ArmedProbe {
  explicit ArmedProbe(kernels::LinearCombinationProbe& p) {
    kernels::arm_linear_combination_probe(&p);
  }
  ~ArmedProbe() { kernels::arm_linear_combination_probe(nullptr); }
  ArmedProbe(const ArmedProbe&) = delete;
  ArmedProbe& operator=(const ArmedProbe&) = delete;
};

}  // namespace

PolynomialReader::PolynomialReader(N_Vector like)
    : out_(N_VClone(like)),  // with like's ops
      compare_x_(static_cast<std::size_t>(NV_LENGTH_S(like))),
      compare_xdot_(compare_x_.size()) {
  if (!out_) throw std::runtime_error("PolynomialReader: SUNDIALS allocation failed");
}

PolynomialReader::~PolynomialReader() {
  N_VDestroy(out_);
}

bool PolynomialReader::read(void* mem, N_Vector dky, double t, double* x, double* xdot) {
  const int n = static_cast<int>(compare_x_.size());
  int q = 0;
  double h = 0, tn = 0;
  // The own sum serves the polynomial of a successful solver call, at an order whose own sum
  // has been compared with CVodeGetDky's once.
  const bool current = own_sum_ && polynomial_current_ && last_step_polynomial(mem, q, h, tn);
  const bool order_checked = current && ((orders_compared_ >> q) & 1u) && !compare_every_;
  if (order_checked && sum_nordsieck(zn_, known_, out_, q, h, tn, t, x, xdot, n)) {
    ++counts_.own;
    return true;
  }
  ++counts_.cvode;
  kernels::LinearCombinationProbe probe;
  bool ok = false;
  {
    const ArmedProbe armed(probe);
    ok = CVodeGetDky(mem, t, 0, dky) == CV_SUCCESS;
  }
  if (ok && current && probe.nvec == q + 1) {
    for (int v = 0; v < probe.nvec; ++v) zn_[q - v] = probe.X[v];  // X = zn[q], …, zn[0]
    known_ = std::max(known_, probe.nvec);
  }
  if (ok) std::copy(NV_DATA_S(dky), NV_DATA_S(dky) + n, x);
  if (ok && xdot) {
    ok = CVodeGetDky(mem, t, 1, dky) == CV_SUCCESS;
    if (ok) std::copy(NV_DATA_S(dky), NV_DATA_S(dky) + n, xdot);
  }
  if (!ok) {
    std::fill(x, x + n, NAN);
    if (xdot) std::fill(xdot, xdot + n, NAN);
    return false;
  }
  if (current && !order_checked &&
      sum_nordsieck(zn_, known_, out_, q, h, tn, t, compare_x_.data(),
                    xdot ? compare_xdot_.data() : nullptr, n)) {
    ++counts_.compared;
    const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(n);
    const bool same = std::memcmp(x, compare_x_.data(), bytes) == 0 &&
                      (!xdot || std::memcmp(xdot, compare_xdot_.data(), bytes) == 0);
    if (!same) {
      ++counts_.mismatches;
      own_sum_ = false;
    } else if (xdot) {
      orders_compared_ |= 1u << q;
    }
  }
  return true;
}

}  // namespace rpbc::sim
