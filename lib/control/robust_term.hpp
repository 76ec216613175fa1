#pragma once
// The robust adjustment δΘ of Θ̂ = Θ₀ + δΘ (paper Eq. 13), making rᵀY(δΘ − Θ̃) ≤ 0 when
// ‖Θ̃‖ ≤ ρ, Θ̃ = Θ − Θ₀ (the paper writes Θ̃ + δΘ with the opposite sign of Θ̃; the bound is
// symmetric). Switching law: δΘ = −ρ Yᵀr/‖Yᵀr‖ (0 when Yᵀr = 0), asymptotic but chattering.
// Deadzone law: the same outside ‖Yᵀr‖ ≤ ε and −(ρ/ε)Yᵀr inside, uniformly ultimately bounded.
#include <cmath>

#include "model/types.hpp"

namespace rpbc::control {

enum class RobustLaw { None, Switching, Deadzone };

// Writes δΘ for w = Yᵀr; returns ‖w‖.
inline double robust_adjustment(RobustLaw law, double rho, double epsilon, const ParamVector& w,
                                ParamVector& delta_theta) {
  // ‖w‖ as sqrt(Σw²) underflows to 0 once every |w_i| < ~1e-154; Eigen's stableNorm (scaled,
  // slower) only then, so the common case keeps its bits.
  double norm = w.norm();
  if (norm < 1e-150) norm = w.stableNorm();
  if (law == RobustLaw::None || rho == 0) {
    delta_theta.setZero(w.size());
    return norm;
  }
  // δΘ = (−ρ/d)·w with d = ε inside the deadzone, ‖w‖ outside. For a tiny d, ρ/d overflows
  // (and ∞·0 is NaN at r = 0): then −ρ·(w/d), bounded since |w_i| ≤ ‖w‖ ≤ d. The common case
  // keeps the plain product, so its results do not change by a rounding.
  auto scaled = [&](double d) {
    const double gain = -rho / d;
    if (std::isfinite(gain)) {
      delta_theta = gain * w;
    } else {
      delta_theta = -rho * (w / d);
    }
  };
  if (law == RobustLaw::Deadzone && norm <= epsilon) {
    scaled(epsilon);
  } else if (norm > 0) {
    scaled(norm);
  } else {
    delta_theta.setZero(w.size());
  }
  return norm;
}

}  // namespace rpbc::control
