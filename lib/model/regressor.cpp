#include "model/regressor.hpp"

#include <cmath>
#include <stdexcept>

#include "model/planar_dynamics.hpp"
#include "model/recursion.hpp"

namespace rpbc::model {

void standard_regressor(const Model& model, const ParameterLayout& layout, Workspace& ws,
                        const VectorN& qd, const VectorN& v, const VectorN& a, RegressorMatrix& Y) {
  const int n = model.dof();
  if (!ws.spatial_valid)
    throw std::logic_error("standard_regressor: the workspace holds planar kinematics only");
  detail::reference_pass(model, ws, qd, v, a, true);
  if (!model.planar.enabled) ws.mark_velocities(qd);  // (a planar chain's bias reads pV)
  Y.setZero(n, layout.size);
  for (int i = 0; i < n; ++i) {
    // Φ_i with f_i = Φ_i π_i: the body force of detail::slotine_li_body_force, linear in π_i.
    const Vec6 &V = ws.V[i], &Vr = ws.Vr[i];
    spatial::BodyRegressor& Phi = ws.Phi[i];
    Phi = spatial::inertia_regressor(ws.Ar[i] + 0.5 * spatial::cross_motion(V, Vr));
    Phi.noalias() += 0.5 * spatial::cross_force_matrix(V) * spatial::inertia_regressor(Vr);
    Phi.noalias() += 0.5 * spatial::cross_force_matrix(Vr) * spatial::inertia_regressor(V);
    // Propagate the body's force columns back to every supporting joint: τ_j = S_jᵀ X…ᵀ f_i.
    for (int j = i;; --j) {
      Y.block(j, kParamsPerBody * i, 1, kParamsPerBody).noalias() = ws.S[j].transpose() * Phi;
      if (j == 0) break;
      for (int c = 0; c < kParamsPerBody; ++c)
        Phi.col(c) = ws.X[j].apply_transpose_force(Phi.col(c));
    }
  }
  for (int i = 0; i < n; ++i) {
    if (layout.viscous_index[i] >= 0) Y(i, layout.viscous_index[i]) = qd[i];
    if (layout.coulomb_index[i] >= 0)
      Y(i, layout.coulomb_index[i]) = std::tanh(qd[i] / model.friction[i].coulomb_velocity);
  }
  if (layout.n_springs > 0) {
    for (int i = 0; i < n; ++i) {
      if (const int k = layout.spring_index[i]; k >= 0) {
        Y(i, k) = ws.q[i];  // τ_s = k_s·q − (k_s·q_rest)
        Y(i, k + 1) = -1.0;
      }
    }
  }
}

namespace {

// The body blocks of Yᵀr: body i's is Φ_iᵀ ν_i (w zeroed first).
void spatial_regressor_transpose_bodies(const Model& model, const ParameterLayout& layout,
                                        Workspace& ws, const VectorN& r, ParamVector& w) {
  w.setZero(layout.size);
  Vec6 nu = Vec6::Zero();
  for (int i = 0; i < model.dof(); ++i) {
    nu = ws.X[i].apply_motion(nu) + ws.S[i] * r[i];
    const Vec6 &V = ws.V[i], &Vr = ws.Vr[i];
    // ν·f_i = ν·I(Ar + ½V×Vr) + ½ν·(V×*(I Vr)) + ½ν·(Vr×*(I V)), and ν·(a×*f) = −(a×ν)·f.
    w.segment<kParamsPerBody>(kParamsPerBody * i) =
        spatial::inertia_bilinear_gradient(nu, ws.Ar[i] + 0.5 * spatial::cross_motion(V, Vr)) -
        0.5 * spatial::inertia_bilinear_gradient(spatial::cross_motion(V, nu), Vr) -
        0.5 * spatial::inertia_bilinear_gradient(spatial::cross_motion(Vr, nu), V);
  }
}

// The body blocks of Yᵀr after reference_pass, on the passes that filled the workspace: the
// planar ones on a planar chain (whatever the base columns), else the spatial ones.
void regressor_transpose_bodies(const Model& model, const ParameterLayout& layout, Workspace& ws,
                                const VectorN& r, ParamVector& w) {
  if (model.planar.enabled) {
    planar_pass::regressor_transpose_bodies(model, layout, ws, r, w);
  } else {
    spatial_regressor_transpose_bodies(model, layout, ws, r, w);
  }
}

}  // namespace

void regressor_transpose_times(const Model& model, const ParameterLayout& layout, Workspace& ws,
                               const VectorN& qd, const VectorN& r, ParamVector& w) {
  const int n = model.dof();
  regressor_transpose_bodies(model, layout, ws, r, w);
  for (int i = 0; i < n; ++i) {
    if (layout.viscous_index[i] >= 0) w[layout.viscous_index[i]] = qd[i] * r[i];
    if (layout.coulomb_index[i] >= 0)
      w[layout.coulomb_index[i]] = std::tanh(qd[i] / model.friction[i].coulomb_velocity) * r[i];
  }
  if (layout.n_springs > 0) {
    for (int i = 0; i < n; ++i) {
      if (const int k = layout.spring_index[i]; k >= 0) {
        w[k] = ws.q[i] * r[i];
        w[k + 1] = -r[i];
      }
    }
  }
}

void base_regressor_rows(const Model& model, const Parameterization& params, Workspace& ws,
                         const VectorN& qd, bool joint_terms, RegressorMatrix& Y_base) {
  const int n = model.dof(), p = params.base.size();
  const ParameterLayout& layout = params.layout;
  const auto& independent = params.base.independent;
  if (model.planar.enabled && params.planar_ready()) {
    planar_pass::base_regressor_body_rows(model, params, ws, Y_base);
  } else {
    Y_base.setZero(n, p);
    VectorN unit = VectorN::Zero(n);
    ParamVector row;
    for (int j = 0; j < n; ++j) {
      unit[j] = 1;
      // (On a planar chain here only when its base columns are stale: a base set edited
      // without make_planar_base_columns.)
      regressor_transpose_bodies(model, layout, ws, unit, row);
      unit[j] = 0;
      for (int k = 0; k < p; ++k)
        if (layout.is_body_parameter(independent[k])) Y_base(j, k) = row[independent[k]];
    }
  }
  if (!joint_terms) return;
  for (int k = 0; k < p; ++k) {  // as standard_regressor's joint columns
    const int standard = independent[k];
    for (int i = 0; i < n; ++i) {
      if (standard == layout.viscous_index[i]) Y_base(i, k) = qd[i];
      if (standard == layout.coulomb_index[i])
        Y_base(i, k) = std::tanh(qd[i] / model.friction[i].coulomb_velocity);
      if (const int s = layout.spring_index[i]; s >= 0 && standard == s) Y_base(i, k) = ws.q[i];
      if (const int s = layout.spring_index[i]; s >= 0 && standard == s + 1) Y_base(i, k) = -1.0;
    }
  }
}

void base_regressor_transpose_times(const Model& model, const Parameterization& params,
                                    Workspace& ws, const VectorN& qd, const VectorN& r,
                                    ParamVector& w_base) {
  const int p = params.base.size();
  w_base.resize(p);
  if (!(model.planar.enabled && params.planar_ready())) {
    regressor_transpose_times(model, params.layout, ws, qd, r, ws.standard_scratch);
    for (int k = 0; k < p; ++k) w_base[k] = ws.standard_scratch[params.base.independent[k]];
    return;
  }
  planar_pass::base_regressor_transpose_bodies(model, params, ws, r, w_base);
  using Slot = PlanarBaseColumn::Slot;
  for (int k = params.planar_body_begin[model.dof()]; k < p; ++k) {
    // regressor_transpose_times's joint entries.
    const PlanarBaseColumn& c = params.planar_columns[static_cast<std::size_t>(k)];
    const int i = c.index;
    switch (c.slot) {
      case Slot::Viscous:
        w_base[k] = qd[i] * r[i];
        break;
      case Slot::Coulomb:
        w_base[k] = std::tanh(qd[i] / model.friction[i].coulomb_velocity) * r[i];
        break;
      case Slot::Stiffness:
        w_base[k] = ws.q[i] * r[i];
        break;
      case Slot::Preload:
        w_base[k] = -r[i];
        break;
      default:
        throw std::logic_error("base_regressor_transpose_times: a body column among the joints'");
    }
  }
}

void base_regressor(const Model& model, const Parameterization& params, Workspace& ws,
                    const VectorN& qd, const VectorN& v, const VectorN& a, RegressorMatrix& Y_std,
                    RegressorMatrix& Y_base) {
  standard_regressor(model, params.layout, ws, qd, v, a, Y_std);
  const int nb = params.base.size();
  Y_base.resize(model.dof(), nb);
  for (int k = 0; k < nb; ++k) Y_base.col(k) = Y_std.col(params.base.independent[k]);
}

}  // namespace rpbc::model
