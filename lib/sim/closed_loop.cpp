#include "sim/closed_loop.hpp"

#include <cmath>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"

namespace rpbc::sim {

ClosedLoopWorkspace::ClosedLoopWorkspace(const Experiment& e)
    : model_ws(e.model),
      contacts(e.environment.points.size()),
      q(e.dof()),
      qd(e.dof()),
      z(e.n_impedance()),
      q_d(e.dof()),
      qd_d(e.dof()),
      qdd_d(e.dof()),
      T_e(e.dof()),
      qdd(e.dof()) {}

void evaluate_closed_loop(const Experiment& e, ClosedLoopWorkspace& ws, double t, const double* x,
                          double* xdot) {
  const int n = e.dof(), m = e.n_impedance();
  ws.q = Eigen::Map<const Eigen::VectorXd>(x, n);
  ws.qd = Eigen::Map<const Eigen::VectorXd>(x + n, n);
  ws.z = Eigen::Map<const Eigen::VectorXd>(x + 2 * n, m);
  model::update_kinematics(e.model, ws.model_ws, ws.q);
  contact::contact_forces(e.model, ws.model_ws, e.environment, ws.qd, ws.contacts.data(), ws.T_e);
  e.reference.evaluate(t, ws.q_d, ws.qd_d, ws.qdd_d);
  control::evaluate_control_law(e.model, e.params, e.controller, ws.model_ws, ws.q, ws.qd, ws.z,
                                ws.T_e, ws.q_d, ws.qd_d, ws.qdd_d, ws.signals,
                                ws.hold_robust_term ? &ws.held_delta_theta : nullptr,
                                /*diagnostics=*/xdot == nullptr);
  // Plant: M q̈ + C q̇ + g + R + T_e = u (Eq. 1) with the true parameters.
  model::forward_dynamics(e.model, e.params.layout, e.plant.pi, ws.model_ws, ws.qd,
                          ws.signals.u - ws.T_e, ws.qdd);
  // Cholesky fails exactly when the plant's M is not positive definite.
  ws.mass_matrix_ok = ws.model_ws.mass_llt.info() == Eigen::Success;
  if (!xdot) return;
  for (int i = 0; i < n; ++i) {
    xdot[i] = x[n + i];
    xdot[n + i] = ws.qdd[i];
  }
  for (int c = 0; c < m; ++c) xdot[2 * n + c] = ws.signals.compensator_rate[c];
}

void initial_state(const Experiment& e, double* x0) {
  const int n = e.dof(), m = e.n_impedance();
  VectorN q_d(n), qd_d(n), qdd_d(n);
  e.reference.evaluate(0.0, q_d, qd_d, qdd_d);
  for (int i = 0; i < n; ++i) {
    x0[i] = q_d[i];
    x0[n + i] = qd_d[i];
  }
  for (int c = 0; c < m; ++c) x0[2 * n + c] = 0.0;
}

int closed_loop_rhs(double t, const double* x, double* xdot, void* context) {
  auto* ctx = static_cast<ClosedLoopContext*>(context);
  evaluate_closed_loop(*ctx->experiment, *ctx->workspace, t, x, xdot);
  if (!ctx->workspace->mass_matrix_ok) return -1;  // the plant's M lost definiteness
  return 0;
}

int closed_loop_roots(double, const double* x, double* g, void* context) {
  // Touchdown and lift-off of each contact point: the gap above the belt crosses zero.
  auto* ctx = static_cast<ClosedLoopContext*>(context);
  const Experiment& e = *ctx->experiment;
  ClosedLoopWorkspace& ws = *ctx->workspace;
  ws.q = Eigen::Map<const Eigen::VectorXd>(x, e.dof());
  model::update_kinematics(e.model, ws.model_ws, ws.q);
  contact::contact_gaps(e.model, ws.model_ws, e.environment, g);
  return 0;
}

}  // namespace rpbc::sim
