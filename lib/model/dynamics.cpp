#include "model/dynamics.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "model/planar_dynamics.hpp"
#include "model/recursion.hpp"

namespace rpbc::model {

namespace {
spatial::BodyParams body_params(const ParamVector& pi, int i) {
  return pi.segment<kParamsPerBody>(kParamsPerBody * i);
}

// tau += τ_s = k_s·q − k_s·q_rest at the joints with a spring (ws.q from update_kinematics).
void add_spring_torque(const ParameterLayout& layout, const ParamVector& pi, const Workspace& ws,
                       VectorN& tau) {
  if (layout.n_springs == 0) return;
  for (int i = 0; i < ws.dof; ++i)
    if (const int k = layout.spring_index[i]; k >= 0) tau[i] += pi[k] * ws.q[i] - pi[k + 1];
}
// tau += the joint terms: τ_s with the potential forces, R(q̇) with friction (the bias takes
// both, torque_from_pass as its TorqueTerms say).
void add_joint_terms(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                     const Workspace& ws, const VectorN& qd, VectorN& tau, TorqueTerms terms = {}) {
  if (terms.gravity) add_spring_torque(layout, pi, ws, tau);
  if (!terms.friction) return;
  for (int i = 0; i < model.dof(); ++i) {
    if (layout.viscous_index[i] >= 0) tau[i] += pi[layout.viscous_index[i]] * qd[i];
    if (layout.coulomb_index[i] >= 0)
      tau[i] += pi[layout.coulomb_index[i]] * std::tanh(qd[i] / model.friction[i].coulomb_velocity);
  }
}
// standard_from_base(θ) into a workspace buffer (no allocation); returns it.
const ParamVector& standard_into(const Parameterization& params, const ParamVector& theta,
                                 ParamVector& pi) {
  pi.setZero(params.layout.size);
  for (int k = 0; k < params.base.size(); ++k) pi[params.base.independent[k]] = theta[k];
  return pi;
}
}  // namespace

void spring_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                   const Workspace& ws, VectorN& tau_s) {
  tau_s.setZero(model.dof());
  add_spring_torque(layout, pi, ws, tau_s);
}

void friction_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                     const VectorN& qd, VectorN& R) {
  R.setZero(model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    if (layout.viscous_index[i] >= 0) R[i] += pi[layout.viscous_index[i]] * qd[i];
    if (layout.coulomb_index[i] >= 0)
      R[i] += pi[layout.coulomb_index[i]] * std::tanh(qd[i] / model.friction[i].coulomb_velocity);
  }
}

void reference_pass(const Model& model, Workspace& ws, const VectorN& qd, const VectorN& v,
                    const VectorN& a, bool gravity) {
  if (model.planar.enabled) {
    planar_pass::reference_pass(model, ws, qd, v, a, gravity);
  } else {
    detail::reference_pass(model, ws, qd, v, a, gravity);
  }
  ws.mark_velocities(qd);
}

void slotine_li_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                       Workspace& ws, const VectorN& qd, const VectorN& v, const VectorN& a,
                       VectorN& tau, TorqueTerms terms) {
  reference_pass(model, ws, qd, v, a, terms.gravity);
  torque_from_pass(model, layout, pi, ws, qd, tau, terms);
}

void torque_from_pass(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                      Workspace& ws, const VectorN& qd, VectorN& tau, TorqueTerms terms) {
  const int n = model.dof();
  if (model.planar.enabled) {
    planar_pass::body_torque(model, pi, ws, tau);
  } else {
    for (int i = 0; i < n; ++i)
      ws.f[i] = detail::slotine_li_body_force(body_params(pi, i), ws.V[i], ws.Vr[i], ws.Ar[i]);
    tau.resize(n);
    for (int i = n - 1; i >= 0; --i) {
      tau[i] = ws.S[i].dot(ws.f[i]);
      if (i > 0) ws.f[i - 1] += ws.X[i].apply_transpose_force(ws.f[i]);
    }
  }
  add_joint_terms(model, layout, pi, ws, qd, tau, terms);
}

void base_torque_from_pass(const Model& model, const Parameterization& params,
                           const ParamVector& theta, Workspace& ws, const VectorN& qd, VectorN& tau,
                           TorqueTerms terms) {
  const ParameterLayout& layout = params.layout;
  if (!(model.planar.enabled && params.planar_ready())) {
    torque_from_pass(model, layout, standard_into(params, theta, ws.standard_scratch), ws, qd, tau,
                     terms);
    return;
  }
  const int n = model.dof(), p = params.base.size();
  planar_pass::base_body_params(model, params, theta.data(), ws.pParams.data());
  planar_pass::body_torque(model, ws.pParams.data(), ws, tau);
  // add_joint_terms on standard_from_base(θ), in its order: τ_s, then per joint viscous
  // before Coulomb (the layout's order); a joint parameter outside the base set is 0 there and
  // adds nothing here.
  using Slot = PlanarBaseColumn::Slot;
  const int first_joint_column = params.planar_body_begin[n];
  if (terms.gravity && layout.n_springs > 0) {
    std::array<double, kMaxDof> k_s{}, preload{};
    for (int k = first_joint_column; k < p; ++k) {
      const PlanarBaseColumn& c = params.planar_columns[static_cast<std::size_t>(k)];
      if (c.slot == Slot::Stiffness) k_s[c.index] = theta[k];
      if (c.slot == Slot::Preload) preload[c.index] = theta[k];
    }
    for (int i = 0; i < n; ++i)
      if (layout.spring_index[i] >= 0) tau[i] += k_s[i] * ws.q[i] - preload[i];
  }
  if (!terms.friction) return;
  for (int k = first_joint_column; k < p; ++k) {
    const PlanarBaseColumn& c = params.planar_columns[static_cast<std::size_t>(k)];
    const int i = c.index;
    if (c.slot == Slot::Viscous) tau[i] += theta[k] * qd[i];
    if (c.slot == Slot::Coulomb)
      tau[i] += theta[k] * std::tanh(qd[i] / model.friction[i].coulomb_velocity);
  }
}

void base_mass_matrix(const Model& model, const Parameterization& params, const ParamVector& theta,
                      Workspace& ws, MatrixN& M) {
  if (!(model.planar.enabled && params.planar_ready())) {
    mass_matrix(model, standard_into(params, theta, ws.standard_scratch), ws, M);
    return;
  }
  planar_pass::base_body_params(model, params, theta.data(), ws.pParams.data());
  planar_pass::mass_matrix(model, ws.pParams.data(), ws, M);
}

void mass_matrix(const Model& model, const ParamVector& pi, Workspace& ws, MatrixN& M) {
  if (model.planar.enabled) return planar_pass::mass_matrix(model, pi, ws, M);
  const int n = model.dof();
  // Composite inertias as 10-parameter vectors: Xᵀ I X of a child is its parameters expressed
  // in the parent frame (spatial::to_parent), far cheaper than 6×6 products.
  for (int i = 0; i < n; ++i) ws.Ic_params[i] = body_params(pi, i);
  for (int i = n - 1; i > 0; --i)
    ws.Ic_params[i - 1] += spatial::to_parent(ws.X[i], ws.Ic_params[i]);
  M.resize(n, n);
  for (int i = 0; i < n; ++i) {
    Vec6 F = spatial::inertia_times(ws.Ic_params[i], ws.S[i]);
    M(i, i) = ws.S[i].dot(F);
    for (int j = i; j > 0; --j) {
      F = ws.X[j].apply_transpose_force(F);
      M(i, j - 1) = M(j - 1, i) = ws.S[j - 1].dot(F);
    }
  }
}

void coriolis_matrix(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                     Workspace& ws, const VectorN& qd, MatrixN& C) {
  const int n = model.dof();
  C.resize(n, n);
  ws.zero.setZero(n);
  for (int j = 0; j < n; ++j) {
    ws.unit.setZero(n);
    ws.unit[j] = 1.0;
    slotine_li_torque(model, layout, pi, ws, qd, ws.unit, ws.zero, ws.tau, {false, false});
    C.col(j) = ws.tau;
  }
}

void gravity_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                    Workspace& ws, VectorN& g) {
  ws.zero.setZero(model.dof());
  slotine_li_torque(model, layout, pi, ws, ws.zero, ws.zero, ws.zero, g, {true, false});
}

namespace {

// Newton–Euler with v = q̇, a = 0 (gravity as a base acceleration); with velocities_ready the
// body velocities ws.V are taken as given, else computed on the way.
template <bool velocities_ready>
void newton_euler_bias(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                       Workspace& ws, const VectorN& qd, VectorN& tau,
                       const ReducedParameters* reduced = nullptr) {
  // With v = q̇ the Slotine–Li force reduces to the plain Newton–Euler I A + V ×* (I V).
  const int n = model.dof();
  if constexpr (!velocities_ready) ws.mark_velocities(qd);  // (computed below)
  if (model.planar.enabled) {
    if (reduced && reduced->planar) {
      planar_pass::body_bias(model, reduced->bodies.data(), ws, qd, velocities_ready, tau);
    } else {
      planar_pass::body_bias(model, pi, ws, qd, velocities_ready, tau);
    }
    add_joint_terms(model, layout, pi, ws, qd, tau);
    return;
  }
  Vec6 V_parent = Vec6::Zero(), A_parent = Vec6::Zero();
  A_parent.tail<3>() = -model.gravity;
  for (int i = 0; i < n; ++i) {
    const Vec6 vJ = ws.S[i] * qd[i];
    Vec6 V_carried;
    if constexpr (velocities_ready) {
      V_carried = ws.V[i] - vJ;
    } else {
      V_carried = ws.X[i].apply_motion(V_parent);
      ws.V[i] = V_carried + vJ;
      V_parent = ws.V[i];
    }
    const Vec6 A = ws.X[i].apply_motion(A_parent) + spatial::cross_motion(V_carried, vJ);
    const spatial::BodyParams p = body_params(pi, i);
    ws.f[i] = spatial::inertia_times(p, A) +
              spatial::cross_force(ws.V[i], spatial::inertia_times(p, ws.V[i]));
    A_parent = A;
  }
  tau.resize(n);
  for (int i = n - 1; i >= 0; --i) {
    tau[i] = ws.S[i].dot(ws.f[i]);
    if (i > 0) ws.f[i - 1] += ws.X[i].apply_transpose_force(ws.f[i]);
  }
  add_joint_terms(model, layout, pi, ws, qd, tau);
}

}  // namespace

void bias_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                 Workspace& ws, const VectorN& qd, VectorN& tau) {
  if (ws.velocities_are(qd)) {  // a reference pass of this q and q̇ left them
    newton_euler_bias<true>(model, layout, pi, ws, qd, tau);
  } else {
    newton_euler_bias<false>(model, layout, pi, ws, qd, tau);
  }
}

ReducedParameters reduce_parameters(const Model& model, const ParamVector& pi) {
  ReducedParameters reduced;
  reduced.planar = model.planar.enabled;
  if (reduced.planar) planar_pass::reduce_bodies(model, pi, reduced.bodies.data());
  return reduced;
}

void mass_matrix(const Model& model, const ParamVector& pi, const ReducedParameters& reduced,
                 Workspace& ws, MatrixN& M) {
  if (model.planar.enabled && reduced.planar)
    return planar_pass::mass_matrix(model, reduced.bodies.data(), ws, M);
  mass_matrix(model, pi, ws, M);
}

void bias_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                 const ReducedParameters& reduced, Workspace& ws, const VectorN& qd, VectorN& tau) {
  if (ws.velocities_are(qd)) {
    newton_euler_bias<true>(model, layout, pi, ws, qd, tau, &reduced);
  } else {
    newton_euler_bias<false>(model, layout, pi, ws, qd, tau, &reduced);
  }
}

void bias_torque_after_pass(const Model& model, const ParameterLayout& layout,
                            const ParamVector& pi, Workspace& ws, const VectorN& qd, VectorN& tau) {
  if (!ws.velocities_are(qd))
    throw std::logic_error("bias_torque_after_pass: the body velocities are not of this q̇");
  newton_euler_bias<true>(model, layout, pi, ws, qd, tau);
}

void forward_dynamics(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                      Workspace& ws, const VectorN& qd, const VectorN& u_minus_Te, VectorN& qdd) {
  bias_torque(model, layout, pi, ws, qd, ws.tau);  // C q̇ + g + τ_s + R
  mass_matrix(model, pi, ws, ws.M);
  ws.mass_factor.compute(ws.M);
  ws.tau = u_minus_Te - ws.tau;
  ws.mass_factor.solve(ws.tau, qdd);
}

double kinetic_energy(const Model& model, const ParamVector& pi, Workspace& ws, const VectorN& qd) {
  mass_matrix(model, pi, ws, ws.M);
  return 0.5 * qd.dot(ws.M * qd);
}

double potential_energy(const Model& model, const ParamVector& pi, const Workspace& ws) {
  return potential_energy(model, make_parameter_layout(model), pi, ws);
}

double potential_energy(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                        const Workspace& ws) {
  if (!ws.spatial_valid)
    throw std::logic_error("potential_energy: the workspace holds planar kinematics only");
  double U = 0;
  for (int i = 0; i < model.dof(); ++i) {
    const spatial::BodyParams p = body_params(pi, i);
    const Vec3 first_moment_world = p[0] * ws.p_world[i] + ws.R_world[i] * p.segment<3>(1);
    U -= model.gravity.dot(first_moment_world);
  }
  // ½k_s(q − q_rest)² = ½k_s q² − (k_s q_rest) q + ½(k_s q_rest)²/k_s; with k_s = 0 the
  // preload alone is a constant torque, of potential −(k_s q_rest) q.
  for (int i = 0; i < static_cast<int>(layout.spring_index.size()); ++i) {
    const int k = layout.spring_index[i];
    if (k < 0) continue;
    const double ks = pi[k], preload = pi[k + 1], q = ws.q[i];
    U += 0.5 * ks * q * q - preload * q + (ks != 0.0 ? 0.5 * preload * preload / ks : 0.0);
  }
  return U;
}

}  // namespace rpbc::model
