#pragma once
// The forward pass shared by the Slotine–Li torque and the regressor (body coordinates):
//   V_i  = X_i V_λ  + S_i q̇_i                       (true velocity)
//   Vr_i = X_i Vr_λ + S_i v_i                       (reference velocity, paper Eqs. 5, 8)
//   Ar_i = X_i Ar_λ + S_i a_i + (X_i Vr_λ) × S_i q̇_i  (J_i a + J̇_i v, paper Eqs. 6, 9)
// with the base accelerating at −g so that gravity enters through Ar.
#include "model/workspace.hpp"

namespace rpbc::model::detail {

inline void reference_pass(const Model& model, Workspace& ws, const VectorN& qd, const VectorN& v,
                           const VectorN& a, bool gravity) {
  Vec6 V_parent = Vec6::Zero(), Vr_parent = Vec6::Zero(), Ar_parent = Vec6::Zero();
  if (gravity) Ar_parent.tail<3>() = -model.gravity;
  for (int i = 0; i < model.dof(); ++i) {
    const spatial::Transform& X = ws.X[i];
    const Vec6& S = ws.S[i];
    const Vec6 Vr_carried = X.apply_motion(Vr_parent);
    ws.V[i] = X.apply_motion(V_parent) + S * qd[i];
    ws.Vr[i] = Vr_carried + S * v[i];
    ws.Ar[i] = X.apply_motion(Ar_parent) + S * a[i] + spatial::cross_motion(Vr_carried, S * qd[i]);
    V_parent = ws.V[i];
    Vr_parent = ws.Vr[i];
    Ar_parent = ws.Ar[i];
  }
}

// Body force f_i = I Ar + B(V) Vr with the Christoffel-consistent, skew-symmetric
// B(V) = ½[(V×*)I + I(V×) + (IV)×̄*] in body coordinates (Echeandia & Wensing's factorization
// moved to body frames), so that Σ Jᵀ(I J̇ + B J) is the Christoffel C.
inline Vec6 slotine_li_body_force(const spatial::BodyParams& p, const Vec6& V, const Vec6& Vr,
                                  const Vec6& Ar) {
  return spatial::inertia_times(p, Ar + 0.5 * spatial::cross_motion(V, Vr)) +
         0.5 * (spatial::cross_force(V, spatial::inertia_times(p, Vr)) +
                spatial::cross_force(Vr, spatial::inertia_times(p, V)));
}

}  // namespace rpbc::model::detail
