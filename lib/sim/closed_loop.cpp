#include "sim/closed_loop.hpp"

#include <algorithm>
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
      qdd(e.dof()),
      plant_reduced(model::reduce_parameters(e.model, e.plant.pi)),
      digital(e.digital.noise_seed) {
  if (e.controller.schedule)
    schedule_state = control::initial_schedule_state(*e.controller.schedule, 0);
}

void update_loop_kinematics(const Experiment& e, ClosedLoopWorkspace& ws, const VectorN& q) {
  model::update_kinematics_as_needed(e.model, ws.model_ws, q, ws.signals.want_regressor);
}

void evaluate_closed_loop(const Experiment& e, ClosedLoopWorkspace& ws, double t, const double* x,
                          double* xdot) {
  const int n = e.dof(), m = e.n_impedance();
  ws.rhs_state_valid = false;  // closed_loop_rhs sets it again after a successful call
  ws.q = Eigen::Map<const Eigen::VectorXd>(x, n);
  ws.qd = Eigen::Map<const Eigen::VectorXd>(x + n, n);
  ws.z = Eigen::Map<const Eigen::VectorXd>(x + 2 * n, m);
  model::Workspace& mws = ws.model_ws;
  // An output sample whose q̈ comes from the solver's polynomial needs M but not its factor.
  const bool factor_needed = xdot || !ws.plant_acceleration_given;
  if (!(ws.kinematics_valid && std::equal(ws.q.begin(), ws.q.end(), ws.kinematics_q.begin()) &&
        (mws.spatial_valid || !ws.signals.want_regressor))) {
    update_loop_kinematics(e, ws, ws.q);
    model::mass_matrix(e.model, e.plant.pi, ws.plant_reduced, mws, mws.M);
    if (factor_needed) mws.mass_factor.compute(mws.M);
    ws.kinematics_q = ws.q;
    ws.kinematics_valid = factor_needed;  // the cache holds M's factor for kinematics_q
  }
  contact::contact_forces(e.model, mws, e.environment, ws.qd, ws.contacts.data(), ws.T_e);
  if (t != ws.reference_t) {
    e.reference.evaluate(t, ws.q_d, ws.qd_d, ws.qdd_d);
    ws.reference_t = t;
  }
  const bool sampled_law = e.digital.enabled;
  if (!sampled_law || !xdot) {
    // The continuous law; for a sampled one, its signals at the true state (for outputs).
    control::update_scheduled_gains(e.controller, ws.schedule_state, t, ws.signals);
    const ParamVector* held = sampled_law           ? &ws.digital.held_delta_theta
                              : ws.hold_robust_term ? &ws.held_delta_theta
                                                    : nullptr;
    control::evaluate_control_law(e.model, e.params, e.controller, mws, ws.q, ws.qd, ws.z, ws.T_e,
                                  ws.q_d, ws.qd_d, ws.qdd_d, ws.signals, held,
                                  /*diagnostics=*/xdot == nullptr);
  }
  if (sampled_law) {  // zero-order hold: the plant (and the outputs) see the step's u_k, δΘ_k
    ws.signals.u = ws.digital.held_u;
    ws.signals.u_command = ws.digital.held_u_command;
    ws.signals.Ytr_norm = ws.digital.held_Ytr_norm;
    ws.signals.in_deadzone = ws.digital.held_in_deadzone;
  }
  // Plant: M q̈ = u − T_e − (C q̇ + g + R) (Eq. 1) with the true parameters, as
  // model::forward_dynamics with the factor of M kept.
  if (!factor_needed) return;
  // The passivity-based and computed-torque laws leave the body velocities of this q and q̇ in
  // the model workspace (one reference_pass); the plant's Newton–Euler pass reuses them.
  model::bias_torque(e.model, e.params.layout, e.plant.pi, ws.plant_reduced, mws, ws.qd, mws.tau);
  mws.tau = ws.signals.u - ws.T_e - mws.tau;
  mws.mass_factor.solve(mws.tau, ws.qdd);
  // Cholesky fails exactly when the plant's M is not positive definite.
  ws.mass_matrix_ok = mws.mass_factor.ok();
  if (!xdot) return;
  for (int i = 0; i < n; ++i) {
    xdot[i] = x[n + i];
    xdot[n + i] = ws.qdd[i];
  }
  for (int c = 0; c < m; ++c) xdot[2 * n + c] = sampled_law ? 0.0 : ws.signals.compensator_rate[c];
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
  ClosedLoopWorkspace& ws = *ctx->workspace;
  evaluate_closed_loop(*ctx->experiment, ws, t, x, xdot);
  if (!ws.mass_matrix_ok) {  // the plant's M lost definiteness
    if (std::isnan(ws.mass_matrix_failure_t)) ws.mass_matrix_failure_t = t;
    return -1;
  }
  ws.rhs_state = Eigen::Map<const Eigen::VectorXd>(x, ctx->experiment->n_states());
  ws.rhs_state_t = t;
  ws.rhs_state_valid = true;
  return 0;
}

int closed_loop_roots(double, const double* x, double* g, void* context) {
  // Touchdown and lift-off of each contact point: the gap above the belt crosses zero.
  auto* ctx = static_cast<ClosedLoopContext*>(context);
  const Experiment& e = *ctx->experiment;
  ClosedLoopWorkspace& ws = *ctx->workspace;
  ws.q = Eigen::Map<const Eigen::VectorXd>(x, e.dof());
  update_loop_kinematics(e, ws, ws.q);
  ws.kinematics_valid = false;  // M's factor is no longer that of these kinematics
  ws.rhs_state_valid = false;
  contact::contact_gaps(e.model, ws.model_ws, e.environment, g);
  return 0;
}

}  // namespace rpbc::sim
