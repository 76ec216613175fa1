#include "control/controller.hpp"

#include <cmath>
#include <stdexcept>

#include "model/dynamics.hpp"
#include "model/regressor.hpp"

namespace rpbc::control {

Controller make_controller(const ControllerConfig& config, int dof, const ParamVector& theta0) {
  Controller c;
  c.config = config;
  c.theta0 = theta0;
  const int m = static_cast<int>(config.impedance_joints.size());
  if (config.K.size() != dof || config.Lambda.size() != dof || config.A.size() != m ||
      static_cast<int>(config.target.size()) != m)
    throw std::logic_error("make_controller: gain sizes do not match the joint split");
  ControllerConfig& cfg = c.config;
  // Gains left empty, or NaN for a joint, take their defaults.
  auto with_default = [&](VectorN& gain, const VectorN& fallback) {
    if (gain.size() == 0) gain = VectorN::Constant(dof, NAN);
    if (gain.size() != dof) return;
    for (int j = 0; j < dof; ++j)
      if (std::isnan(gain[j])) gain[j] = fallback[j];
  };
  with_default(cfg.ct_K_p, cfg.Lambda.cwiseProduct(cfg.Lambda));
  with_default(cfg.ct_K_d, 2.0 * cfg.Lambda);
  with_default(cfg.pd_K_p, cfg.K.cwiseProduct(cfg.Lambda));
  with_default(cfg.pd_K_d, cfg.K);
  if (cfg.ct_K_p.size() != dof || cfg.ct_K_d.size() != dof || cfg.pd_K_p.size() != dof ||
      cfg.pd_K_d.size() != dof || (cfg.torque_limit.size() != 0 && cfg.torque_limit.size() != dof))
    throw std::logic_error("make_controller: comparison gains or limits are not per joint");
  c.ic_slot.assign(dof, -1);
  VectorN Lambda_I(m);
  for (int s = 0; s < m; ++s) {
    c.ic_slot[config.impedance_joints[s]] = s;
    Lambda_I[s] = config.Lambda[config.impedance_joints[s]];
  }
  c.gains = compensator_gains(config.target, Lambda_I, config.A);
  return c;
}

void update_scheduled_gains(const Controller& controller, const ScheduleState& state, double t,
                            ControlSignals& s) {
  if (!controller.schedule) return;
  const int m = static_cast<int>(controller.config.impedance_joints.size());
  scheduled_target(*controller.schedule, state, t, s.target_now.data(), s.target_rate.data());
  CompensatorGains& g = s.scheduled_gains;
  g.A = controller.gains.A;
  g.F_r.resize(m), g.K_p.resize(m), g.K_d.resize(m), g.K_f.setOnes(m), g.offset.resize(m);
  s.F_r_rate.resize(m);
  for (int c = 0; c < m; ++c) {
    // The gains of Eq. 12 matched to the target in force.
    const TargetImpedance& tg = s.target_now[c];
    const double Lambda_I = controller.config.Lambda[controller.config.impedance_joints[c]];
    joint_compensator_gains(tg, Lambda_I, g.A[c], g.F_r[c], g.K_p[c], g.K_d[c]);
    // On r = 0, z = −I(q̃̇ + Λq̃); with a moving I its derivative adds İ q̃̇ + İΛ q̃ to the
    // left of Eq. 12, which these terms take back: I q̃̈ + b q̃̇ + k q̃ = w − T_I also mid-blend.
    const double inertia_rate = s.target_rate[c].inertia;
    g.K_p[c] -= inertia_rate * Lambda_I;
    g.K_d[c] -= inertia_rate;
    g.offset[c] = target_offset(tg);
    s.F_r_rate[c] = -s.target_rate[c].inertia / (tg.inertia * tg.inertia);
  }
}

namespace {

// q̃, q̃̇ and the signals of Eqs. 3, 5–10 (every law reports them; only the passivity-based
// ones act on them).
void reference_signals(const Controller& controller, const CompensatorGains& g, bool scheduled,
                       const VectorN& q, const VectorN& qd, const VectorN& z, const VectorN& T_e,
                       const VectorN& q_d, const VectorN& qd_d, const VectorN& qdd_d,
                       ControlSignals& s) {
  const ControllerConfig& cfg = controller.config;
  const int n = static_cast<int>(q.size());
  s.tracking_error.resize(n), s.tracking_error_rate.resize(n);
  s.compensator_rate.resize(z.size());
  s.v.resize(n), s.a.resize(n), s.r.resize(n);
  // One pass over the joints (this runs at every right-hand side).
  for (int j = 0; j < n; ++j) {
    const int c = controller.ic_slot[j];
    const double e = q[j] - q_d[j], e_dot = qd[j] - qd_d[j];
    s.tracking_error[j] = e;
    s.tracking_error_rate[j] = e_dot;
    s.v[j] = qd_d[j] - cfg.Lambda[j] * e;       // Eqs. 5, 8
    s.a[j] = qdd_d[j] - cfg.Lambda[j] * e_dot;  // Eqs. 6, 9
    if (c >= 0) {
      // Eq. 3 with the target's offsets: ż = A z + K_p q̃ + K_d q̃̇ + K_f (T_I − w)
      s.compensator_rate[c] =
          g.A[c] * z[c] + g.K_p[c] * e + g.K_d[c] * e_dot + g.K_f[c] * (T_e[j] - g.offset[c]);
      s.v[j] -= g.F_r[c] * z[c];
      s.a[j] -= g.F_r[c] * s.compensator_rate[c];
      if (scheduled) s.a[j] -= s.F_r_rate[c] * z[c];  // a = v̇ with F_r(t)
    }
    s.r[j] = qd[j] - s.v[j];  // Eqs. 7, 10
  }
}

// The standard parameter vector equivalent to base parameters Θ₀ + δ (δ may be null).
void standard_estimate(const model::Parameterization& params, const ParamVector& theta0,
                       const ParamVector* delta, ParamVector& pi) {
  const auto& base = params.base;
  pi.setZero(params.layout.size);
  for (int k = 0; k < base.size(); ++k)
    pi[base.independent[k]] = theta0[k] + (delta ? (*delta)[k] : 0.0);
}

// u += T_fb: the measured T_e on every joint (Full) or on the IC joints only.
void add_feedthrough(const Controller& controller, const VectorN& T_e, VectorN& u) {
  const bool full = controller.config.feedthrough == ForceFeedthrough::Full;
  for (int j = 0; j < static_cast<int>(u.size()); ++j)
    if (full || controller.ic_slot[j] >= 0) u[j] += T_e[j];
}

// Paper Eq. 4: u = Y(q, q̇, v, a)(Θ₀ + δΘ) − K r + T_fb.
void passivity_based_law(const model::Model& model, const model::Parameterization& params,
                         const Controller& controller, model::Workspace& ws, const VectorN& qd,
                         const VectorN& T_e, ControlSignals& s, const ParamVector* held_delta_theta,
                         bool diagnostics) {
  const ControllerConfig& cfg = controller.config;
  // One forward pass serves Yᵀr and Y·Θ̂; the regressor itself is never formed.
  model::reference_pass(model, ws, qd, s.v, s.a);
  model::base_regressor_transpose_times(model, params, ws, qd, s.r, s.Ytr);
  const RobustLaw law = cfg.kind == ControllerKind::Passivity ? RobustLaw::None : cfg.law;
  s.Ytr_norm = robust_adjustment(law, cfg.rho, cfg.epsilon, s.Ytr, s.delta_theta);
  if (held_delta_theta && law != RobustLaw::None) s.delta_theta = *held_delta_theta;
  s.in_deadzone = law == RobustLaw::Deadzone && s.Ytr_norm <= cfg.epsilon;
  // Y·Θ̂ with Θ̂ = Θ₀ + δΘ, and for the diagnostics the robust term's Y·δΘ.
  const int p = params.base.size();
  s.theta_hat.resize(p);
  for (int k = 0; k < p; ++k) s.theta_hat[k] = controller.theta0[k] + s.delta_theta[k];
  model::base_torque_from_pass(model, params, s.theta_hat, ws, qd, s.u);
  if (diagnostics)
    model::base_torque_from_pass(model, params, s.delta_theta, ws, qd, s.robust_torque);
  for (int j = 0; j < static_cast<int>(s.u.size()); ++j) s.u[j] -= cfg.K[j] * s.r[j];
  add_feedthrough(controller, T_e, s.u);
}

// Computed torque: u = M̂(q) q̈_c + Ĉ(q, q̇) q̇ + ĝ(q) + R̂(q̇) + T_fb with
// q̈_c = q̈_d − K_d q̃̇ − K_p q̃, i.e. Y(q, q̇, q̇, q̈_c) Θ₀ (the same recursion as Eq. 4). With
// exact parameters the error obeys q̃̈ + K_d q̃̇ + K_p q̃ = 0.
void computed_torque_law(const model::Model& model, const model::Parameterization& params,
                         const Controller& controller, model::Workspace& ws, const VectorN& qd,
                         const VectorN& T_e, const VectorN& qdd_d, ControlSignals& s) {
  const ControllerConfig& cfg = controller.config;
  s.commanded_acceleration = qdd_d - cfg.ct_K_d.cwiseProduct(s.tracking_error_rate) -
                             cfg.ct_K_p.cwiseProduct(s.tracking_error);
  model::reference_pass(model, ws, qd, qd, s.commanded_acceleration);
  standard_estimate(params, controller.theta0, nullptr, s.pi_hat);
  model::torque_from_pass(model, params.layout, s.pi_hat, ws, qd, s.u);
  add_feedthrough(controller, T_e, s.u);
}

// PD with gravity compensation: u = ĝ(q) − K_p q̃ − K_d q̃̇ (no force feed-through).
void pd_gravity_law(const model::Model& model, const model::Parameterization& params,
                    const Controller& controller, model::Workspace& ws, ControlSignals& s) {
  const ControllerConfig& cfg = controller.config;
  standard_estimate(params, controller.theta0, nullptr, s.pi_hat);
  model::gravity_torque(model, params.layout, s.pi_hat, ws, s.gravity);
  s.u = s.gravity - cfg.pd_K_p.cwiseProduct(s.tracking_error) -
        cfg.pd_K_d.cwiseProduct(s.tracking_error_rate);
}

// The finite-state impedance controller of powered prostheses: on each impedance joint a
// spring-damper about an absolute rest angle, τ = −k (q − q₀) − b q̇ + f, with (k, b, q₀)
// per gait phase; no inertia term and no time-varying reference. The motion-controlled joints
// (the test robot's hip and thigh) keep PD with gravity compensation.
void finite_state_impedance_law(const model::Model& model, const model::Parameterization& params,
                                const Controller& controller, model::Workspace& ws,
                                const VectorN& q, const VectorN& qd, ControlSignals& s) {
  pd_gravity_law(model, params, controller, ws, s);
  for (int j = 0; j < static_cast<int>(q.size()); ++j) {
    const int c = controller.ic_slot[j];
    if (c < 0) continue;
    const TargetImpedance& t = target_in_force(controller, s, c);
    s.u[j] = -t.stiffness * (q[j] - t.equilibrium) - t.damping * qd[j] + t.force;
  }
}

}  // namespace

void evaluate_control_law(const model::Model& model, const model::Parameterization& params,
                          const Controller& controller, model::Workspace& ws, const VectorN& q,
                          const VectorN& qd, const VectorN& z, const VectorN& T_e,
                          const VectorN& q_d, const VectorN& qd_d, const VectorN& qdd_d,
                          ControlSignals& s, const ParamVector* held_delta_theta,
                          bool diagnostics) {
  const bool scheduled = controller.schedule.has_value();
  const CompensatorGains& g = scheduled ? s.scheduled_gains : controller.gains;
  reference_signals(controller, g, scheduled, q, qd, z, T_e, q_d, qd_d, qdd_d, s);
  const ControllerKind kind = controller.config.kind;
  if (kind == ControllerKind::RobustPassivity || kind == ControllerKind::Passivity) {
    passivity_based_law(model, params, controller, ws, qd, T_e, s, held_delta_theta, diagnostics);
  } else {
    // The comparison laws have no compensator and no robust term: z stays 0, δΘ = 0.
    s.compensator_rate.setZero();
    s.Ytr.setZero(params.base.size());
    s.delta_theta.setZero(params.base.size());
    s.Ytr_norm = 0;
    s.in_deadzone = false;
    if (diagnostics) s.robust_torque.setZero(model.dof());
    switch (kind) {
      case ControllerKind::ComputedTorque:
        computed_torque_law(model, params, controller, ws, qd, T_e, qdd_d, s);
        break;
      case ControllerKind::PdGravity:
        pd_gravity_law(model, params, controller, ws, s);
        break;
      default:
        finite_state_impedance_law(model, params, controller, ws, q, qd, s);
        break;
    }
  }
  if (s.want_regressor) model::base_regressor(model, params, ws, qd, s.v, s.a, s.Y_std, s.Y);
  const VectorN& limit = controller.config.torque_limit;
  if (limit.size() != 0) {  // the actuator saturates
    s.u_command = s.u;
    s.u = s.u.cwiseMax(-limit).cwiseMin(limit);
  }
}

double lyapunov_function(const Controller& controller, const MatrixN& M, const ControlSignals& s) {
  double V = 0.5 * quadratic_form(M, s.r);
  const ControllerConfig& cfg = controller.config;
  for (int j = 0; j < static_cast<int>(controller.ic_slot.size()); ++j)
    if (controller.ic_slot[j] < 0)
      V += cfg.Lambda[j] * cfg.K[j] * s.tracking_error[j] * s.tracking_error[j];
  return V;
}

}  // namespace rpbc::control
