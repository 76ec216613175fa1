#include "sim/metrics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "model/mass_factor.hpp"

namespace rpbc::sim {

namespace {
int n_phases(const Experiment& e) {
  return e.controller.schedule ? e.controller.schedule->phases.size() : 1;
}
}  // namespace

MetricsAccumulator::MetricsAccumulator(const Experiment& e)
    : sum_square_error_(e.dof(), 0.0),
      previous_joint_power_(VectorN::Zero(e.dof())),
      saturated_samples_(e.dof(), 0),
      fit_AtA_(n_phases(e) * e.n_impedance(), Eigen::Matrix3d::Zero()),
      fit_Aty_(n_phases(e) * e.n_impedance(), Eigen::Vector3d::Zero()),
      fit_yty_(n_phases(e) * e.n_impedance(), 0.0),
      fit_samples_(n_phases(e) * e.n_impedance(), 0) {
  for (int j = 0; j < e.dof(); ++j) {
    JointMetrics jm;
    jm.name = e.model.joints[j].name;
    jm.impedance_controlled = e.controller.ic_slot[j] >= 0;
    partial_.joints.push_back(jm);
  }
  for (int p : e.environment.points) {
    ContactMetrics cm;
    cm.name = e.model.contact_points[p].name;
    partial_.contacts.push_back(cm);
  }
  partial_.min_mass_matrix_eigenvalue = INFINITY;
}

void MetricsAccumulator::add_sample(const Experiment& e, const ClosedLoopWorkspace& ws, double t,
                                    double V, double kinetic_energy_J) {
  const control::ControlSignals& s = ws.signals;
  const int n = e.dof();
  double power = 0, power_pos = 0, power_neg = 0;
  for (int j = 0; j < n; ++j) {
    JointMetrics& jm = partial_.joints[j];
    const double err = s.tracking_error[j];
    jm.peak_square_error = std::max(jm.peak_square_error, err * err);
    jm.max_abs_error = std::max(jm.max_abs_error, std::abs(err));
    jm.max_abs_torque = std::max(jm.max_abs_torque, std::abs(s.u[j]));
    sum_square_error_[j] += err * err;
    if (!first_) jm.torque_total_variation += std::abs(s.u[j] - previous_u_[j]);
    if (t >= e.impedance_fit_start_s) {  // past the start transient: the ultimate bounds
      if (j == 0) ++ultimate_samples_;
      jm.ultimate_abs_error = std::max(jm.ultimate_abs_error, std::abs(err));
      jm.ultimate_abs_r = std::max(jm.ultimate_abs_r, std::abs(s.r[j]));
    }
    const VectorN& limit = e.controller.config.torque_limit;
    if (limit.size() != 0 && std::abs(s.u_command[j]) > limit[j]) ++saturated_samples_[j];
    const double p = s.u[j] * ws.qd[j];
    if (!first_) {
      const double dt = t - previous_t_, p_prev = previous_joint_power_[j];
      jm.energy_consumed_J += 0.5 * dt * (std::max(0.0, p) + std::max(0.0, p_prev));
      jm.energy_regenerated_J += 0.5 * dt * (std::max(0.0, -p) + std::max(0.0, -p_prev));
    }
    previous_joint_power_[j] = p;
    power += p;
    power_pos += std::max(0.0, p);
    power_neg += std::max(0.0, -p);
  }
  for (std::size_t k = 0; k < ws.contacts.size(); ++k) {
    ContactMetrics& cm = partial_.contacts[k];
    cm.peak_normal_force_N = std::max(cm.peak_normal_force_N, ws.contacts[k].normal_force_N);
    cm.peak_tangential_force_N =
        std::max(cm.peak_tangential_force_N, std::abs(ws.contacts[k].tangential_force_N));
  }
  partial_.peak_power_W = first_ ? power : std::max(partial_.peak_power_W, power);
  if (!first_) {
    // Trapezoidal rule between output samples.
    const double dt = t - previous_t_;
    partial_.energy_consumed_J += 0.5 * dt * (power_pos + previous_power_pos_);
    partial_.energy_regenerated_J += 0.5 * dt * (power_neg + previous_power_neg_);
    partial_.lyapunov_max_increase = std::max(partial_.lyapunov_max_increase, V - previous_V_);
  } else {
    partial_.lyapunov_initial = V;
  }
  partial_.lyapunov_final = V;
  partial_.lyapunov_max = std::max(partial_.lyapunov_max, V);
  partial_.max_Ytr_norm = std::max(partial_.max_Ytr_norm, s.Ytr_norm);
  partial_.max_robust_torque =
      std::max(partial_.max_robust_torque, s.robust_torque.cwiseAbs().maxCoeff());
  if (s.in_deadzone) ++deadzone_samples_;
  // λ_min(M) matters only when it lowers the running minimum m. M − m·1 positive definite
  // (Cholesky succeeds) proves λ_min(M) > m, so the eigensolver runs only when it might not be.
  const MatrixN& M = ws.model_ws.M;
  partial_.max_kinetic_energy_J = std::max(partial_.max_kinetic_energy_J, kinetic_energy_J);
  if (!(std::isfinite(partial_.min_mass_matrix_eigenvalue) &&
        model::positive_definite_above(M, partial_.min_mass_matrix_eigenvalue))) {
    const Eigen::SelfAdjointEigenSolver<MatrixN> eig(M, Eigen::EigenvaluesOnly);
    partial_.min_mass_matrix_eigenvalue =
        std::min(partial_.min_mass_matrix_eigenvalue, eig.eigenvalues().minCoeff());
  }
  int phase = 0;
  bool in_transition = false;
  if (e.controller.schedule) {
    phase = control::active_phase(*e.controller.schedule, ws.schedule_state, t, &in_transition);
    if (previous_phase_ >= 0 && phase != previous_phase_) ++partial_.phase_changes;
    previous_phase_ = phase;
  }
  if (t >= e.impedance_fit_start_s && !in_transition) {
    const int m = e.n_impedance();
    for (int slot = 0; slot < m; ++slot) {
      const int c = phase * m + slot;
      const int j = e.controller.config.impedance_joints[slot];
      const Eigen::Vector3d phi(ws.qdd[j] - ws.qdd_d[j], s.tracking_error_rate[j],
                                s.tracking_error[j]);
      const double y =
          control::target_offset(control::target_in_force(e.controller, s, slot)) - ws.T_e[j];
      fit_AtA_[c] += phi * phi.transpose();
      fit_Aty_[c] += phi * y;
      fit_yty_[c] += y * y;
      ++fit_samples_[c];
    }
  }
  previous_u_ = s.u;
  previous_t_ = t;
  previous_power_pos_ = power_pos;
  previous_power_neg_ = power_neg;
  previous_V_ = V;
  first_ = false;
  ++partial_.samples;
}

void MetricsAccumulator::add_contact_event(int point, int direction) {
  if (direction < 0) ++partial_.contacts[point].touchdowns;
  if (direction > 0) ++partial_.contacts[point].liftoffs;
}

RunResult MetricsAccumulator::never_run(const Experiment& e, const std::string& failure,
                                        const std::string& reason) {
  RunResult r;
  r.ok = false, r.status = "failed", r.failure = failure, r.reason = reason;
  MetricsAccumulator(e).finish(e, r);  // names, modes and targets; no fit
  r.end_time_s = NAN;
  for (auto& j : r.joints)
    for (double* v : {&j.peak_square_error, &j.rms_error, &j.max_abs_error, &j.max_abs_torque,
                      &j.torque_total_variation, &j.ultimate_abs_error, &j.ultimate_abs_r,
                      &j.saturation_fraction, &j.energy_consumed_J, &j.energy_regenerated_J})
      *v = NAN;
  for (auto& c : r.contacts) c.peak_normal_force_N = c.peak_tangential_force_N = NAN;
  for (double* v : {&r.energy_consumed_J, &r.energy_regenerated_J, &r.peak_power_W,
                    &r.lyapunov_initial, &r.lyapunov_final, &r.lyapunov_max,
                    &r.lyapunov_max_increase, &r.deadzone_fraction, &r.max_Ytr_norm,
                    &r.max_robust_torque, &r.min_mass_matrix_eigenvalue, &r.max_kinetic_energy_J})
    *v = NAN;
  return r;
}

void MetricsAccumulator::finish(const Experiment& e, RunResult& result) const {
  const bool ok = result.ok;
  const std::string status = result.status, reason = result.reason, failure = result.failure;
  const double end_time = result.end_time_s;
  const OdeStatistics solver = result.solver;
  const double wall = result.wall_time_s;
  const long control_steps = result.control_steps;
  const double law_ns = result.control_law_time_ns;
  const auto warnings = result.warnings;
  result = partial_;
  result.ok = ok, result.status = status, result.reason = reason, result.end_time_s = end_time;
  result.failure = failure;
  result.solver = solver, result.wall_time_s = wall, result.warnings = warnings;
  result.control_steps = control_steps, result.control_law_time_ns = law_ns;
  for (int j = 0; j < e.dof(); ++j) {
    result.joints[j].rms_error =
        partial_.samples > 0 ? std::sqrt(sum_square_error_[j] / partial_.samples) : 0.0;
    if (ultimate_samples_ == 0)  // nothing after the start transient: no bound to report
      result.joints[j].ultimate_abs_error = result.joints[j].ultimate_abs_r = NAN;
    result.joints[j].saturation_fraction =
        partial_.samples > 0 ? static_cast<double>(saturated_samples_[j]) / partial_.samples : 0.0;
  }
  result.deadzone_fraction =
      partial_.samples > 0 ? static_cast<double>(deadzone_samples_) / partial_.samples : 0.0;
  const int m = e.n_impedance();
  for (int c = 0; c < n_phases(e) * m; ++c) {
    ImpedanceFit fit;
    const int phase = c / m, slot = c % m;
    const int j = e.controller.config.impedance_joints[slot];
    fit.joint = e.model.joints[j].name;
    const auto& schedule = e.controller.schedule;
    if (schedule) fit.phase = schedule->phases.names[phase];
    const control::TargetImpedance& tg =
        schedule ? schedule->targets[phase][slot] : e.controller.config.target[slot];
    fit.target[0] = tg.inertia, fit.target[1] = tg.damping, fit.target[2] = tg.stiffness;
    fit.samples = fit_samples_[c];
    // Solve on a column-scaled system: q̃̈, q̃̇ and q̃ differ by orders of magnitude.
    const Eigen::Vector3d scale = fit_AtA_[c].diagonal().cwiseSqrt().cwiseMax(1e-300);
    const Eigen::Matrix3d As =
        scale.asDiagonal().inverse() * fit_AtA_[c] * scale.asDiagonal().inverse();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(As);
    // The fit is of the passivity-based target in q̃; the other laws have none.
    const auto kind = e.controller.config.kind;
    const bool has_target = kind == control::ControllerKind::RobustPassivity ||
                            kind == control::ControllerKind::Passivity;
    fit.identifiable = has_target && fit.samples >= 10 && fit_yty_[c] > 0 &&
                       eig.eigenvalues().minCoeff() > 1e-10 * eig.eigenvalues().maxCoeff();
    if (!fit.identifiable) {
      // Nothing was fitted: no number (null in summary.json), so a check on it fails and a
      // campaign's statistics leave the sample out, rather than count a 0 as a perfect fit.
      fit.fit_residual_rms = NAN;
      for (int k = 0; k < 3; ++k) fit.attained[k] = fit.relative_error[k] = NAN;
    } else {
      const Eigen::Vector3d xs = As.ldlt().solve(scale.asDiagonal().inverse() * fit_Aty_[c]);
      const Eigen::Vector3d x = scale.asDiagonal().inverse() * xs;
      const double sse =
          std::max(0.0, fit_yty_[c] - 2 * x.dot(fit_Aty_[c]) + x.dot(fit_AtA_[c] * x));
      fit.fit_residual_rms = std::sqrt(sse / fit.samples);
      for (int k = 0; k < 3; ++k) {
        fit.attained[k] = x[k];
        fit.relative_error[k] = fit.target[k] != 0
                                    ? std::abs(x[k] - fit.target[k]) / std::abs(fit.target[k])
                                    : std::abs(x[k]);
      }
    }
    result.impedance.push_back(fit);
  }
}

}  // namespace rpbc::sim
