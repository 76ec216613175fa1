#pragma once
// Target impedance (paper Eq. 2) and the compensator gains that realise it (Eq. 3, Eq. 12).
//
// Imposing r_IC = 0 and ṙ_IC = 0 on Eq. 10 gives z = −F_r⁻¹(q̃̇ + Λ_I q̃) and, with Eq. 3,
//   F_r⁻¹ q̃̈ + (F_r⁻¹Λ_I − A F_r⁻¹ + K_d) q̃̇ + (K_p − A F_r⁻¹ Λ_I) q̃ = −K_f T_I.
// (The paper prints the stiffness coefficient as A Λ_I + K_p; the derivation gives
// K_p − A F_r⁻¹ Λ_I.) Matching I q̃̈ + b q̃̇ + k q̃ = −T_I term by term:
//   F_r = I⁻¹,  K_p = k + A I Λ_I,  K_d = b − I Λ_I + A I,  K_f = 1.
// A target with a rest offset q₀ and a bias force f, I q̃̈ + b q̃̇ + k (q̃ − q₀) = f − T_I, is
// the same with T_I − w in place of T_I, w = f + k q₀: the compensator runs
//   ż = A z + K_p q̃ + K_d q̃̇ + K_f (T_I − w)
// with the same gains.
// All matrices are diagonal, one entry per impedance-controlled joint.
#include <vector>

#include "model/types.hpp"

namespace rpbc::control {

struct TargetImpedance {
  double inertia = 1;      // I  [kg·m² or kg]
  double damping = 0;      // b  [N·m·s/rad or N·s/m]
  double stiffness = 0;    // k  [N·m/rad or N/m]
  double equilibrium = 0;  // q₀ [rad or m]: rest point (of q̃; of q for the finite-state law)
  double force = 0;        // f  [N·m or N]: bias force of the target
};

// w = f + k q₀, what the target's offsets take from the compensator's input T_I (above).
inline double target_offset(const TargetImpedance& t) {
  return t.force + t.stiffness * t.equilibrium;
}

struct CompensatorGains {
  VectorN A, F_r, K_p, K_d, K_f;  // diagonals, one entry per IC joint
  VectorN offset;                 // w = f + k q₀ per IC joint
};

// The gains of one IC joint for its target (the matching above).
inline void joint_compensator_gains(const TargetImpedance& t, double Lambda_I, double A,
                                    double& F_r, double& K_p, double& K_d) {
  F_r = 1.0 / t.inertia;
  K_p = t.stiffness + A * t.inertia * Lambda_I;
  K_d = t.damping - t.inertia * Lambda_I + A * t.inertia;
}

inline CompensatorGains compensator_gains(const std::vector<TargetImpedance>& target,
                                          const VectorN& Lambda_I, const VectorN& A) {
  const int m = static_cast<int>(target.size());
  CompensatorGains g{A, VectorN(m), VectorN(m), VectorN(m), VectorN::Ones(m), VectorN(m)};
  for (int c = 0; c < m; ++c) {
    joint_compensator_gains(target[c], Lambda_I[c], A[c], g.F_r[c], g.K_p[c], g.K_d[c]);
    g.offset[c] = target_offset(target[c]);
  }
  return g;
}

}  // namespace rpbc::control
