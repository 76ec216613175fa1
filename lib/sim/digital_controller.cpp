#include "sim/digital_controller.hpp"

#include <chrono>
#include <cmath>

#include "sim/closed_loop.hpp"

namespace rpbc::sim {

void digital_control_step(const Experiment& e, ClosedLoopWorkspace& ws, double t, double* x) {
  const DigitalControllerConfig& cfg = e.digital;
  DigitalControllerState& d = ws.digital;
  const int n = e.dof(), m = e.n_impedance();
  const double T = cfg.period_s();
  // The compensator ż = A z + w with w held over the period: exact discretisation.
  const VectorN& A = e.controller.gains.A;
  if (d.samples > 0) {
    for (int c = 0; c < m; ++c) {
      const double phi_minus_1 = std::expm1(A[c] * T);
      x[2 * n + c] += phi_minus_1 * x[2 * n + c] + phi_minus_1 / A[c] * d.compensator_input[c];
    }
  }
  ws.rhs_state_valid = false;
  ws.q = Eigen::Map<const Eigen::VectorXd>(x, n);
  ws.qd = Eigen::Map<const Eigen::VectorXd>(x + n, n);
  ws.z = Eigen::Map<const Eigen::VectorXd>(x + 2 * n, m);
  model::Workspace& mws = ws.model_ws;
  // The true interaction at the true state is what the force sensing sees.
  update_loop_kinematics(e, ws, ws.q);
  ws.kinematics_valid = false;  // the law below moves the kinematics to the measured q
  contact::contact_forces(e.model, mws, e.environment, ws.qd, ws.contacts.data(), ws.T_e);
  // Measurements (a draw only for a noisy channel, so noise-free runs use no numbers).
  auto noisy = [&](const VectorN& truth, double std_dev, VectorN& out) {
    out = truth;
    if (std_dev > 0)
      for (int j = 0; j < out.size(); ++j) out[j] += std_dev * d.noise.normal();
  };
  noisy(ws.q, cfg.position_noise_std, d.q_meas);
  if (cfg.velocity == VelocitySource::Measured) {
    noisy(ws.qd, cfg.velocity_noise_std, d.qd_meas);
  } else if (d.samples == 0) {
    d.qd_estimate = ws.qd;  // the first sample has no predecessor: start from the true q̇
    d.qd_meas = d.qd_estimate;
  } else {
    const double alpha =
        cfg.velocity_filter_hz > 0 ? std::exp(-2.0 * M_PI * cfg.velocity_filter_hz * T) : 0.0;
    d.qd_estimate = alpha * d.qd_estimate + (1.0 - alpha) / T * (d.q_meas - d.q_measured);
    d.qd_meas = d.qd_estimate;
  }
  d.q_measured = d.q_meas;
  noisy(ws.T_e, cfg.force_noise_std, d.T_meas);
  if (t != ws.reference_t) {
    e.reference.evaluate(t, ws.q_d, ws.qd_d, ws.qdd_d);
    ws.reference_t = t;
  }
  // The law itself, timed: what an embedded processor spends per control step.
  const auto start = std::chrono::steady_clock::now();
  update_loop_kinematics(e, ws, d.q_meas);
  control::update_scheduled_gains(e.controller, ws.schedule_state, t, ws.signals);
  control::evaluate_control_law(e.model, e.params, e.controller, mws, d.q_meas, d.qd_meas, ws.z,
                                d.T_meas, ws.q_d, ws.qd_d, ws.qdd_d, ws.signals);
  d.law_time_ns +=
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  d.held_u = ws.signals.u;
  d.held_u_command = ws.signals.u_command;
  d.held_delta_theta = ws.signals.delta_theta;
  d.held_Ytr_norm = ws.signals.Ytr_norm;
  d.held_in_deadzone = ws.signals.in_deadzone;
  d.compensator_input.resize(m);
  for (int c = 0; c < m; ++c)
    d.compensator_input[c] = ws.signals.compensator_rate[c] - A[c] * ws.z[c];
  ++d.samples;
}

}  // namespace rpbc::sim
