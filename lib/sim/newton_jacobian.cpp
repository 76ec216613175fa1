#include "sim/newton_jacobian.hpp"

#include <algorithm>
#include <cmath>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/regressor.hpp"

namespace rpbc::sim {

namespace {

using Scratch = ClosedLoopWorkspace::JacobianScratch;

// d/dq̇ tanh(q̇ / v_c) = 1 / (v_c cosh²(q̇ / v_c)): the denominator, for joint i.
double coulomb_slope_denominator(const model::Model& model, int i, double qd_i) {
  const double v_c = model.friction[i].coulomb_velocity, c = std::cosh(qd_i / v_c);
  return v_c * c * c;
}

// d/dq̇ of R(q̇) = f_v q̇ + f_c tanh(q̇ / v_c), and the spring's d/dq of k_s q, for joint i.
double friction_slope(const model::Model& model, const model::ParameterLayout& layout,
                      const ParamVector& pi, int i, double qd_i) {
  double slope = 0;
  if (layout.viscous_index[i] >= 0) slope += pi[layout.viscous_index[i]];
  if (layout.coulomb_index[i] >= 0)
    slope += pi[layout.coulomb_index[i]] / coulomb_slope_denominator(model, i, qd_i);
  return slope;
}
double spring_slope(const model::ParameterLayout& layout, const ParamVector& pi, int i) {
  return layout.spring_index[i] >= 0 ? pi[layout.spring_index[i]] : 0.0;
}

// World axis of joint j, for ∂J/∂q (the point Jacobian's columns: a_j × (p − o_j) revolute, a_j
// prismatic). A planar chain's revolute axis is σ_j n with n = a × b of the plane.
Vec3 joint_axis(const model::Model& model, const model::Workspace& ws, int j) {
  if (model.planar.enabled) {
    const planar::Structure& ps = model.planar;
    const Vec3 normal = ps.basis_world.col(0).cross(ps.basis_world.col(1));
    return ps.S[static_cast<std::size_t>(j)].w * normal;
  }
  return model::joint_axis_world(model, ws, j);
}

// ∂T_e/∂(q, q̇) of the belt (Eqs. 14–15, T_e = −Σ Jᵀ F), exactly: per touching point,
//   ∂T_e/∂q̇ = −Jᵀ (∂F/∂ṗ) J,
//   ∂T_e/∂q_k = −(∂J/∂q_k)ᵀ F − Jᵀ (∂F/∂p_z J_z,k + ∂F/∂ṗ ∂ṗ/∂q_k),
// with, on a serial chain, ∂J_j/∂q_k = a_k × J_j for a revolute k ≤ j, a_j × J_k for a revolute
// j < k, else 0; so ∂ṗ/∂q_k = a_k × Σ_{j≥k} J_j q̇_j (revolute k) + (Σ_{j<k} q̇_j a_j) × J_k.
void belt_force_jacobian(const Experiment& e, ClosedLoopWorkspace& ws, int N) {
  Scratch& s = ws.jacobian;
  const model::Model& model = e.model;
  const contact::BeltParameters& belt = e.environment.belt;
  const int n = e.dof();
  s.dT_e.setZero(n, N);
  s.dF_dq.setZero(3, n);
  s.dF_dqd.setZero(3, n);
  for (std::size_t p = 0; p < e.environment.points.size(); ++p) {
    const contact::PointContact& c = ws.contacts[p];
    if (c.penetration_m <= 0) continue;
    const model::ContactPoint& cp = model.contact_points[e.environment.points[p]];
    const int last = std::min(cp.body, n - 1);
    model::point_jacobian(model, ws.model_ws, cp.body, cp.position, s.J_point);
    // ∂F/∂ṗ and ∂F/∂p_z of F = (F_x, F_y, F_z).
    const double dFz_dvz = c.velocity.z() < 0 ? -belt.damping_Ns_per_m : 0.0;
    const Eigen::Vector2d slip(c.velocity.x() + belt.belt_speed_m_per_s, c.velocity.y());
    const double speed = slip.norm(), v_s = belt.slip_velocity_m_per_s;
    const double mu_Fz = belt.friction_coefficient * c.normal_force_N;
    // F_t = −μ F_z φ s with φ = tanh(|s|/v_s)/|s|; per unit F_z, −μ φ s.
    Eigen::Matrix2d dFt_ds;
    Eigen::Vector2d Ft_per_Fz;
    if (speed > 0) {
      const double th = std::tanh(speed / v_s), phi = th / speed, sech2 = 1 - th * th;
      const Eigen::Vector2d u = slip / speed;
      dFt_ds = -mu_Fz * (phi * (Eigen::Matrix2d::Identity() - u * u.transpose()) +
                         (sech2 / v_s) * (u * u.transpose()));
      Ft_per_Fz = -belt.friction_coefficient * phi * slip;
    } else {
      dFt_ds = (-mu_Fz / v_s) * Eigen::Matrix2d::Identity();
      Ft_per_Fz.setZero();
    }
    Mat3 dF_dv = Mat3::Zero();
    dF_dv.topLeftCorner<2, 2>() = dFt_ds;
    dF_dv.block<2, 1>(0, 2) = Ft_per_Fz * dFz_dvz;
    dF_dv(2, 2) = dFz_dvz;
    const double K = belt.stiffness_N_per_m;
    const Vec3 dF_dpz(-K * Ft_per_Fz.x(), -K * Ft_per_Fz.y(), -K);
    const Vec3 F(c.tangential_force_N, c.lateral_force_N, c.normal_force_N);
    // ∂ṗ/∂q, column by column, from prefix sums of q̇_j a_j and suffix sums of J_j q̇_j.
    Vec3 omega_before = Vec3::Zero();  // Σ_{j<k, revolute} q̇_j a_j
    Vec3 velocity_after = c.velocity;  // Σ_{j≥k} J_j q̇_j
    for (int k = 0; k <= last; ++k) {
      const bool revolute_k = model.joints[k].type == model::JointType::Revolute;
      const Vec3 a_k = joint_axis(model, ws.model_ws, k);
      s.axes[k] = a_k;
      const Vec3 J_k = s.J_point.col(k);
      Vec3 dpdot = omega_before.cross(J_k);
      if (revolute_k) dpdot += a_k.cross(velocity_after);
      s.dF_dq.col(k) = dF_dpz * J_k.z() + dF_dv * dpdot;  // ∂F/∂q_k
      s.dF_dqd.col(k) = dF_dv * J_k;                      // ∂F/∂q̇_k
      velocity_after -= J_k * ws.qd[k];
      if (revolute_k) omega_before += ws.qd[k] * a_k;
    }
    for (int j = 0; j <= last; ++j) {
      const Vec3 J_j = s.J_point.col(j);
      const bool revolute_j = model.joints[j].type == model::JointType::Revolute;
      for (int k = 0; k <= last; ++k) {
        const bool revolute_k = model.joints[k].type == model::JointType::Revolute;
        double dJ_dot_F = 0;  // (∂J_j/∂q_k)·F
        if (revolute_k && k <= j)
          dJ_dot_F = s.axes[k].cross(J_j).dot(F);
        else if (revolute_j && j < k)
          dJ_dot_F = s.axes[j].cross(s.J_point.col(k)).dot(F);
        s.dT_e(j, k) -= dJ_dot_F + J_j.dot(s.dF_dq.col(k));
        s.dT_e(j, n + k) -= J_j.dot(s.dF_dqd.col(k));
      }
    }
  }
}

// The robust term's torque Y δΘ(w), w = Y(q, q̇, v, a)ᵀ r (Eq. 13), moves with r and with a:
//   ∂(Y δΘ) ≈ Y G (Yᵀ ∂r + (∂w/∂a) ∂a + (∂w/∂x)_friction),   G = ∂δΘ/∂w,
// with G = −(ρ/ε) I inside the deadzone and −(ρ/‖w‖)(I − ŵŵᵀ) outside. Into s.robust_gain
// H = Y G Yᵀ (per unit r) and s.robust_acceleration_gain Y G (∂w/∂a) (per unit a); the friction
// part goes straight into s.du's q̇ columns. Dropped: ∂Y times δΘ (part of the dropped ∂M, ∂C,
// ∂g), and w's like terms in q and v (under 1e-4 of the matrix on the paper's plants).
//   - Without H the Newton iteration fails on the paper's case: ρ/ε Y Yᵀ is a gain of the order
//     of K.
//   - ∂w/∂a carries the belt's stiffness on the IC joints (a holds F_r ż, ż holds K_f T_I,
//     Eq. 3): without it, the step count of perturbed plants grows up to 5×.
//   - Since rᵀM a = aᵀM r, ∂w/∂a = Y_M(q, r)ᵀ: regressor-transpose passes of e_j after one
//     pass with (v, a) = (0, r) and no gravity, friction and spring entries dropped.
//   - w's friction entries: q̇_i r_i (viscous), tanh(q̇_i/v_c) r_i (Coulomb, slope r_i/v_c at
//     rest), and the spring's q_i r_i.
bool robust_term_jacobian(const Experiment& e, ClosedLoopWorkspace& ws) {
  const control::ControllerConfig& cfg = e.controller.config;
  const control::ControlSignals& sig = ws.signals;
  const control::RobustLaw law =
      cfg.kind == control::ControllerKind::Passivity ? control::RobustLaw::None : cfg.law;
  if (law == control::RobustLaw::None || cfg.rho == 0 || ws.hold_robust_term) return false;
  const double norm = sig.Ytr_norm;
  const bool inside = law == control::RobustLaw::Deadzone && norm <= cfg.epsilon;
  if (!inside && !(norm > 0)) return false;
  Scratch& s = ws.jacobian;
  const model::ParameterLayout& layout = e.params.layout;
  const int n = e.dof(), p = e.params.base.size();
  const auto& independent = e.params.base.independent;
  model::Workspace& mws = ws.model_ws;
  const double gain = inside ? -cfg.rho / cfg.epsilon : -cfg.rho / norm;
  if (!std::isfinite(gain)) return false;  // a tiny ε or ‖w‖: leave the term out of J
  // Rows of Y: Yᵀe_j from the law's own forward pass (redone: the plant's pass may reuse its
  // buffers); rows of Y_M(q, r) from the pass with (0, r).
  model::reference_pass(e.model, mws, ws.qd, sig.v, sig.a);
  model::base_regressor_rows(e.model, e.params, mws, ws.qd, /*joint_terms=*/true, s.Y);
  s.solved.setZero(n);
  model::reference_pass(e.model, mws, ws.qd, s.solved, sig.r, /*gravity=*/false);
  model::base_regressor_rows(e.model, e.params, mws, ws.qd, /*joint_terms=*/false, s.W_a);
  // Y G X for X = Yᵀ and X = W_aᵀ: gain (Y X − (Yŵ)(ŵᵀX)); ŵ = 0 inside the deadzone.
  s.Yw.setZero(n);
  s.Wa_w.setZero(n);
  if (!inside)
    for (int i = 0; i < n; ++i)
      for (int b = 0; b < p; ++b) {
        s.Yw[i] += s.Y(i, b) * (sig.Ytr[b] / norm);
        s.Wa_w[i] += s.W_a(i, b) * (sig.Ytr[b] / norm);
      }
  s.robust_gain.resize(n, n);
  s.robust_acceleration_gain.resize(n, n);
  // (Y Yᵀ)_ij and (Y W_aᵀ)_ij summed over b in order, column j at a time (Y's columns are
  // contiguous in i).
  for (int j = 0; j < n; ++j) {
    double yy[kMaxDof], ya[kMaxDof];
    for (int i = 0; i < n; ++i) yy[i] = 0, ya[i] = 0;
    for (int b = 0; b < p; ++b) {
      const double* Y_b = s.Y.col(b).data();
      const double y_jb = Y_b[j], wa_jb = s.W_a(j, b);
      for (int i = 0; i < n; ++i) {
        yy[i] += Y_b[i] * y_jb;
        ya[i] += Y_b[i] * wa_jb;
      }
    }
    for (int i = 0; i < n; ++i) {
      s.robust_gain(i, j) = gain * (yy[i] - s.Yw[i] * s.Yw[j]);
      s.robust_acceleration_gain(i, j) = gain * (ya[i] - s.Yw[i] * s.Wa_w[j]);
    }
  }
  // The friction and spring entries of w, through Y G e_b.
  for (int b = 0; b < p; ++b) {
    const int standard = independent[b];
    if (layout.is_body_parameter(standard)) continue;
    for (int i = 0; i < n; ++i) {
      int column = -1;
      double dw = 0;  // ∂w_b/∂x_column
      if (standard == layout.viscous_index[i]) {
        column = n + i, dw = sig.r[i];
      } else if (standard == layout.coulomb_index[i]) {
        column = n + i, dw = sig.r[i] / coulomb_slope_denominator(e.model, i, ws.qd[i]);
      } else if (standard == layout.spring_index[i]) {
        column = i, dw = sig.r[i];
      }
      if (column < 0 || dw == 0) continue;
      const double w_hat_b = inside ? 0.0 : sig.Ytr[b] / norm;
      for (int j = 0; j < n; ++j) s.du(j, column) += gain * (s.Y(j, b) - s.Yw[j] * w_hat_b) * dw;
    }
  }
  return std::isfinite(s.robust_gain.sum()) && std::isfinite(s.robust_acceleration_gain.sum());
}

// ∂u/∂x of the selected law into s.du (and the compensator's ∂ż/∂x into s.dzdot).
void law_jacobian(const Experiment& e, ClosedLoopWorkspace& ws, int N) {
  Scratch& s = ws.jacobian;
  const control::Controller& controller = e.controller;
  const control::ControllerConfig& cfg = controller.config;
  const control::ControlSignals& sig = ws.signals;
  const model::ParameterLayout& layout = e.params.layout;
  const int n = e.dof(), m = e.n_impedance();
  s.du.setZero(n, N);
  s.dzdot.setZero(m, N);
  if (e.digital.enabled) return;  // u and z held between the controller's samples
  using control::ControllerKind;
  const ControllerKind kind = cfg.kind;
  // T_fb: the measured T_e on every joint (Full) or on the IC joints only.
  auto add_feedthrough = [&] {
    for (int j = 0; j < n; ++j)
      if (cfg.feedthrough == control::ForceFeedthrough::Full || controller.ic_slot[j] >= 0)
        for (int k = 0; k < 2 * n; ++k) s.du(j, k) += s.dT_e(j, k);
  };
  // The estimate's standard parameters: the comparison laws leave theirs in the signals; for the
  // passivity-based ones, Θ̂ = Θ₀ + δΘ's (the law itself works in base coordinates).
  const bool passivity_based =
      kind == ControllerKind::RobustPassivity || kind == ControllerKind::Passivity;
  if (passivity_based) s.pi_hat = model::standard_from_base(e.params.base, layout, sig.theta_hat);
  const ParamVector& pi_hat = passivity_based ? s.pi_hat : sig.pi_hat;
  // Ŷ's R̂(q̇) and τ̂_s(q) with the estimate's parameters.
  auto add_estimate_friction_and_springs = [&] {
    for (int i = 0; i < n; ++i) {
      s.du(i, n + i) += friction_slope(e.model, layout, pi_hat, i, ws.qd[i]);
      s.du(i, i) += spring_slope(layout, pi_hat, i);
    }
  };
  if (passivity_based) {
    const bool scheduled = controller.schedule.has_value();
    const control::CompensatorGains& g = scheduled ? sig.scheduled_gains : controller.gains;
    s.da.setZero(n, N);
    s.dr.setZero(n, N);
    for (int j = 0; j < n; ++j) {
      const int c = controller.ic_slot[j];
      // v = q̇_d − Λq̃ (− F_r z), a = q̈_d − Λq̃̇ (− F_r ż), r = q̇ − v (Eqs. 5–10).
      s.da(j, n + j) = -cfg.Lambda[j];
      s.dr(j, j) = cfg.Lambda[j];
      s.dr(j, n + j) = 1;
      if (c < 0) continue;
      // Eq. 3: ż = A z + K_p q̃ + K_d q̃̇ + K_f T_I
      for (int k = 0; k < 2 * n; ++k) s.dzdot(c, k) = g.K_f[c] * s.dT_e(j, k);
      s.dzdot(c, j) += g.K_p[c];
      s.dzdot(c, n + j) += g.K_d[c];
      s.dzdot(c, 2 * n + c) = g.A[c];
      for (int k = 0; k < N; ++k) s.da(j, k) -= g.F_r[c] * s.dzdot(c, k);
      if (scheduled) s.da(j, 2 * n + c) -= sig.F_r_rate[c];
      s.dr(j, 2 * n + c) = g.F_r[c];
    }
    // u = M̂ a + Ĉ v + ĝ + R̂ + Y δΘ − K r + T_fb (Eq. 4), with M̂ of Θ̂ = Θ₀ + δΘ:
    // ∂u = (M̂ + Y G ∂w/∂a) ∂a + (Y G Yᵀ − K) ∂r + ….
    model::base_mass_matrix(e.model, e.params, sig.theta_hat, ws.model_ws, s.M_hat);
    const bool robust = robust_term_jacobian(e, ws);  // adds its friction part to s.du
    if (robust) {
      s.M_hat += s.robust_acceleration_gain;
    } else {
      s.robust_gain.setZero(n, n);
    }
    for (int i = 0; i < n; ++i) s.robust_gain(i, i) -= cfg.K[i];
    // Column-major with leading dimension n throughout (bounded-size Eigen storage).
    const double* __restrict M_eff = s.M_hat.data();
    const double* __restrict D_eff = s.robust_gain.data();
    const double* __restrict da = s.da.data();
    const double* __restrict dr = s.dr.data();
    double* __restrict du = s.du.data();
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < n; ++j) {
        const double da_jk = da[j + k * n], dr_jk = dr[j + k * n];
        if (da_jk == 0 && dr_jk == 0) continue;  // most of ∂a, ∂r is zero
        for (int i = 0; i < n; ++i)
          du[i + k * n] += M_eff[i + j * n] * da_jk + D_eff[i + j * n] * dr_jk;
      }
    add_feedthrough();
    add_estimate_friction_and_springs();
  } else if (kind == ControllerKind::ComputedTorque) {
    // u = M̂(q)(q̈_d − K_d q̃̇ − K_p q̃) + Ĉ q̇ + ĝ + R̂ + T_fb with Θ₀.
    model::mass_matrix(e.model, pi_hat, ws.model_ws, s.M_hat);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        s.du(i, j) = -cfg.ct_K_p[j] * s.M_hat(i, j);
        s.du(i, n + j) = -cfg.ct_K_d[j] * s.M_hat(i, j);
      }
    add_feedthrough();
    add_estimate_friction_and_springs();
  } else {
    // PD with gravity compensation (also the finite-state law's MC joints): ĝ includes τ̂_s.
    for (int j = 0; j < n; ++j) {
      s.du(j, j) = -cfg.pd_K_p[j] + spring_slope(layout, pi_hat, j);
      s.du(j, n + j) = -cfg.pd_K_d[j];
    }
    if (kind == ControllerKind::FiniteStateImpedance) {
      for (int j = 0; j < n; ++j) {
        const int c = controller.ic_slot[j];
        if (c < 0) continue;
        const control::TargetImpedance& tg = control::target_in_force(controller, sig, c);
        s.du(j, j) = -tg.stiffness;
        s.du(j, n + j) = -tg.damping;
      }
    }
  }
  const VectorN& limit = cfg.torque_limit;
  if (limit.size() != 0)  // a saturated actuator's torque does not move with the state
    for (int j = 0; j < n; ++j)
      if (std::abs(sig.u_command[j]) > limit[j])
        for (int k = 0; k < N; ++k) s.du(j, k) = 0;
}

}  // namespace

int newton_jacobian(const Experiment& e, ClosedLoopWorkspace& ws, double t, const double* x,
                    double* J) {
  const int n = e.dof(), m = e.n_impedance(), N = e.n_states();
  Scratch& s = ws.jacobian;
  // CVODE asks for J right after f at the same state: then the workspace holds it already.
  const bool evaluated =
      ws.rhs_state_valid && ws.rhs_state_t == t && std::equal(x, x + N, ws.rhs_state.data());
  if (!evaluated) {
    ClosedLoopContext ctx{&e, &ws};
    s.xdot.resize(N);
    if (const int rc = closed_loop_rhs(t, x, s.xdot.data(), &ctx); rc != 0) return rc;
  }
  belt_force_jacobian(e, ws, N);
  law_jacobian(e, ws, N);
  // q̈ = M⁻¹(u − T_e − C q̇ − g − τ_s − R) with the plant's Θ (Eq. 1), M⁻¹ at q: the
  // numerator's derivative into s.du, then one substitution over all columns.
  const model::ParameterLayout& layout = e.params.layout;
  s.du -= s.dT_e;
  for (int i = 0; i < n; ++i) {
    s.du(i, i) -= spring_slope(layout, e.plant.pi, i);
    s.du(i, n + i) -= friction_slope(e.model, layout, e.plant.pi, i, ws.qd[i]);
  }
  ws.model_ws.mass_factor.solve_columns(s.du.data(), N);
  std::fill(J, J + static_cast<std::ptrdiff_t>(N) * N, 0.0);
  for (int k = 0; k < N; ++k) {
    double* col = J + static_cast<std::ptrdiff_t>(k) * N;
    for (int i = 0; i < n; ++i) col[n + i] = s.du(i, k);
    if (k >= n && k < 2 * n) col[k - n] = 1;  // d q/dt = q̇
    for (int c = 0; c < m; ++c) col[2 * n + c] = s.dzdot(c, k);
  }
  double probe = 0;  // v − v is NaN exactly when v is NaN or infinite
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(N) * N; ++i) probe += J[i] - J[i];
  return probe == 0 ? 0 : 1;
}

void contact_force_jacobian(const Experiment& e, ClosedLoopWorkspace& ws) {
  belt_force_jacobian(e, ws, e.n_states());
}

int closed_loop_jacobian(double t, const double* x, double* J, void* context) {
  auto* ctx = static_cast<ClosedLoopContext*>(context);
  return newton_jacobian(*ctx->experiment, *ctx->workspace, t, x, J);
}

}  // namespace rpbc::sim
