#pragma once
// The robust adjustment δΘ of Θ̂ = Θ₀ + δΘ (paper Eq. 13), making rᵀY(Θ̃ + δΘ) ≤ 0 when
// ‖Θ̃‖ ≤ ρ. Switching law: δΘ = −ρ Yᵀr/‖Yᵀr‖ (0 when Yᵀr = 0), asymptotic but chattering.
// Deadzone law: the same outside ‖Yᵀr‖ ≤ ε and −(ρ/ε)Yᵀr inside, uniformly ultimately bounded.
#include <cmath>

#include "model/types.hpp"

namespace rpbc::control {

enum class RobustLaw { None, Switching, Deadzone };

// Writes δΘ for w = Yᵀr; returns ‖w‖.
inline double robust_adjustment(RobustLaw law, double rho, double epsilon, const ParamVector& w,
                                ParamVector& delta_theta) {
  const double norm = w.norm();
  delta_theta.setZero(w.size());
  if (law == RobustLaw::None || rho == 0) return norm;
  if (law == RobustLaw::Deadzone && norm <= epsilon) {
    delta_theta = (-rho / epsilon) * w;
  } else if (norm > 0) {
    delta_theta = (-rho / norm) * w;
  }
  return norm;
}

}  // namespace rpbc::control
