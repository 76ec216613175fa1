#include "control/controller.hpp"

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
  g.F_r.resize(m), g.K_p.resize(m), g.K_d.resize(m), g.K_f.setOnes(m);
  s.F_r_rate.resize(m);
  for (int c = 0; c < m; ++c) {
    // The gains of Eq. 12 matched to the target in force.
    const TargetImpedance& tg = s.target_now[c];
    const double Lambda_I = controller.config.Lambda[controller.config.impedance_joints[c]];
    joint_compensator_gains(tg, Lambda_I, g.A[c], g.F_r[c], g.K_p[c], g.K_d[c]);
    s.F_r_rate[c] = -s.target_rate[c].inertia / (tg.inertia * tg.inertia);
  }
}

void evaluate_control_law(const model::Model& model, const model::Parameterization& params,
                          const Controller& controller, model::Workspace& ws, const VectorN& q,
                          const VectorN& qd, const VectorN& z, const VectorN& T_e,
                          const VectorN& q_d, const VectorN& qd_d, const VectorN& qdd_d,
                          ControlSignals& s, const ParamVector* held_delta_theta,
                          bool diagnostics) {
  const ControllerConfig& cfg = controller.config;
  const bool scheduled = controller.schedule.has_value();
  const CompensatorGains& g = scheduled ? s.scheduled_gains : controller.gains;
  const int n = model.dof();
  s.tracking_error = q - q_d;
  s.tracking_error_rate = qd - qd_d;
  s.compensator_rate.resize(z.size());
  s.v.resize(n), s.a.resize(n);
  for (int j = 0; j < n; ++j) {
    const int c = controller.ic_slot[j];
    const double e = s.tracking_error[j], e_dot = s.tracking_error_rate[j];
    s.v[j] = qd_d[j] - cfg.Lambda[j] * e;       // Eqs. 5, 8
    s.a[j] = qdd_d[j] - cfg.Lambda[j] * e_dot;  // Eqs. 6, 9
    if (c >= 0) {
      // Eq. 3: ż = A z + K_p q̃ + K_d q̃̇ + K_f T_I
      s.compensator_rate[c] = g.A[c] * z[c] + g.K_p[c] * e + g.K_d[c] * e_dot + g.K_f[c] * T_e[j];
      s.v[j] -= g.F_r[c] * z[c];
      s.a[j] -= g.F_r[c] * s.compensator_rate[c];
      if (scheduled) s.a[j] -= s.F_r_rate[c] * z[c];  // a = v̇ with F_r(t)
    }
  }
  s.r = qd - s.v;  // Eqs. 7, 10
  // One forward pass serves Yᵀr and Y·Θ̂; the regressor itself is never formed.
  model::reference_pass(model, ws, qd, s.v, s.a);
  model::regressor_transpose_times(model, params.layout, ws, qd, s.r, s.Ytr_std);
  const auto& base = params.base;
  s.Ytr.resize(base.size());
  for (int k = 0; k < base.size(); ++k) s.Ytr[k] = s.Ytr_std[base.independent[k]];
  s.Ytr_norm = robust_adjustment(cfg.law, cfg.rho, cfg.epsilon, s.Ytr, s.delta_theta);
  if (held_delta_theta) s.delta_theta = *held_delta_theta;
  s.in_deadzone = cfg.law == RobustLaw::Deadzone && s.Ytr_norm <= cfg.epsilon;
  // Eq. 4: u = Y(q, q̇, v, a)(Θ₀ + δΘ) − K r + T_fb, with Y·Θ̂ as a backward pass on the
  // standard vector equivalent to Θ̂.
  s.pi_hat.setZero(params.layout.size);
  for (int k = 0; k < base.size(); ++k)
    s.pi_hat[base.independent[k]] = controller.theta0[k] + s.delta_theta[k];
  model::torque_from_pass(model, params.layout, s.pi_hat, ws, qd, s.u);
  if (diagnostics) {
    s.pi_hat.setZero(params.layout.size);
    for (int k = 0; k < base.size(); ++k) s.pi_hat[base.independent[k]] = s.delta_theta[k];
    model::torque_from_pass(model, params.layout, s.pi_hat, ws, qd, s.robust_torque);
  }
  if (s.want_regressor) model::base_regressor(model, params, ws, qd, s.v, s.a, s.Y_std, s.Y);
  s.u -= cfg.K.cwiseProduct(s.r);
  if (cfg.feedthrough == ForceFeedthrough::Full) {
    s.u += T_e;
  } else {
    for (int j = 0; j < n; ++j)
      if (controller.ic_slot[j] >= 0) s.u[j] += T_e[j];
  }
}

double lyapunov_function(const Controller& controller, const MatrixN& M, const ControlSignals& s) {
  double V = 0.5 * s.r.dot(M * s.r);
  const ControllerConfig& cfg = controller.config;
  for (int j = 0; j < static_cast<int>(controller.ic_slot.size()); ++j)
    if (controller.ic_slot[j] < 0)
      V += cfg.Lambda[j] * cfg.K[j] * s.tracking_error[j] * s.tracking_error[j];
  return V;
}

}  // namespace rpbc::control
