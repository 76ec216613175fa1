#include "sim/simulate.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "model/kinematics.hpp"
#include "sim/metrics.hpp"
#include "sim/newton_jacobian.hpp"

namespace rpbc::sim {

std::vector<std::string> timeseries_columns(const Experiment& e) {
  std::vector<std::string> c{"t"};
  for (const auto& j : e.model.joints) {
    for (const char* p : {"q_", "dq_", "qref_", "dqref_", "err_", "u_"}) c.push_back(p + j.name);
  }
  for (int j : e.controller.config.impedance_joints) c.push_back("z_" + e.model.joints[j].name);
  for (int p : e.environment.points) {
    c.push_back("Fn_" + e.model.contact_points[p].name);
    c.push_back("Ft_" + e.model.contact_points[p].name);
  }
  for (const char* extra : {"V", "power_W", "Ytr_norm"}) c.push_back(extra);
  if (e.controller.schedule) {
    c.push_back("phase");
    for (int j : e.controller.config.impedance_joints)
      for (const char* p : {"I_target_", "b_target_", "k_target_"})
        c.push_back(p + e.model.joints[j].name);
  }
  return c;
}

std::vector<std::string> state_names(const Experiment& e) {
  std::vector<std::string> names;
  for (const char* prefix : {"q_", "dq_"})
    for (const auto& j : e.model.joints) names.push_back(prefix + j.name);
  for (int j : e.controller.config.impedance_joints) names.push_back("z_" + e.model.joints[j].name);
  return names;
}

namespace {

// Restarts from the last accepted state after a restartable solver failure, per run; each must
// be later in time than the one before.
constexpr int kMaxSolverRestarts = 5;

void write_row(const Experiment& e, const ClosedLoopWorkspace& ws, double t, double V,
               std::vector<double>& row) {
  row.clear();
  row.push_back(t);
  const auto& s = ws.signals;
  double power = 0;
  for (int j = 0; j < e.dof(); ++j) {
    for (double value : {ws.q[j], ws.qd[j], ws.q_d[j], ws.qd_d[j], s.tracking_error[j], s.u[j]})
      row.push_back(value);
    power += s.u[j] * ws.qd[j];
  }
  for (int c = 0; c < e.n_impedance(); ++c) row.push_back(ws.z[c]);
  for (const auto& pc : ws.contacts) {
    row.push_back(pc.normal_force_N);
    row.push_back(pc.tangential_force_N);
  }
  row.push_back(V);
  row.push_back(power);
  row.push_back(s.Ytr_norm);
  if (e.controller.schedule) {
    row.push_back(control::active_phase(*e.controller.schedule, ws.schedule_state, t));
    for (int c = 0; c < e.n_impedance(); ++c) {
      row.push_back(s.target_now[c].inertia);
      row.push_back(s.target_now[c].damping);
      row.push_back(s.target_now[c].stiffness);
    }
  }
}

// True when every state is finite and within the bounds: the check run at every step and
// output sample, with no string built (state_health says what is wrong when it is not).
bool state_is_healthy(const Experiment& e, const double* x) {
  const int n = e.dof();
  bool ok = true;
  for (int i = 0; i < e.n_states(); ++i) ok &= std::isfinite(x[i]);
  for (int j = 0; j < n; ++j)
    ok &= std::abs(x[j]) <= e.bounds.max_abs_position &&
          std::abs(x[n + j]) <= e.bounds.max_abs_velocity;
  return ok;
}

// Checks the state against the experiment's guards; returns a reason or "".
std::string state_health(const Experiment& e, const double* x, double t) {
  const int n = e.dof();
  for (int i = 0; i < e.n_states(); ++i) {
    if (!std::isfinite(x[i])) {
      std::ostringstream os;
      os << "non-finite state: " << state_names(e)[i] << " = " << x[i] << " at t = " << t << " s";
      return os.str();
    }
  }
  for (int j = 0; j < n; ++j) {
    const bool bad_q = std::abs(x[j]) > e.bounds.max_abs_position;
    const bool bad_qd = std::abs(x[n + j]) > e.bounds.max_abs_velocity;
    if (!bad_q && !bad_qd) continue;  // the stream is built only on failure: it is costly
    const auto& name = e.model.joints[j].name;
    std::ostringstream os;
    if (bad_q) {
      os << "diverged: |q_" << name << "| = " << std::abs(x[j]) << " exceeds "
         << e.bounds.max_abs_position << " at t = " << t << " s";
    } else {
      os << "diverged: |dq_" << name << "| = " << std::abs(x[n + j]) << " exceeds "
         << e.bounds.max_abs_velocity << " at t = " << t << " s";
    }
    return os.str();
  }
  return "";
}

// The contact-event phase detector's contact set at the initial state (gap < 0: in contact).
void initial_contact_phase(const Experiment& e, ClosedLoopWorkspace& ws, const double* x,
                           std::vector<bool>& in_contact) {
  const int P = static_cast<int>(e.environment.points.size());
  in_contact.assign(P, false);
  const auto& schedule = e.controller.schedule;
  if (!schedule || schedule->phases.source != control::PhaseSource::ContactEvents) return;
  std::vector<double> gaps(P);
  ws.q = Eigen::Map<const Eigen::VectorXd>(x, e.dof());
  model::update_kinematics(e.model, ws.model_ws, ws.q);
  ws.kinematics_valid = false;
  ws.rhs_state_valid = false;
  contact::contact_gaps(e.model, ws.model_ws, e.environment, gaps.data());
  for (int p = 0; p < P; ++p) in_contact[p] = gaps[p] < 0;
  const auto& ph = schedule->phases;
  ws.schedule_state = control::initial_schedule_state(
      *schedule, control::contact_event_phase(in_contact[ph.heel_slot], in_contact[ph.toe_slot]));
}

}  // namespace

RunResult simulate(const Experiment& e, TimeseriesSink* sink, const std::atomic<bool>* cancel,
                   SolverTraceSink* trace) {
  const auto wall_start = std::chrono::steady_clock::now();
  ClosedLoopWorkspace ws(e);
  ClosedLoopContext ctx{&e, &ws};
  OdeSystem system;
  system.n_states = e.n_states();
  system.n_roots = static_cast<int>(e.environment.points.size());
  system.context = &ctx;
  system.rhs = closed_loop_rhs;
  system.roots = system.n_roots > 0 ? closed_loop_roots : nullptr;
  system.jacobian = closed_loop_jacobian;
  system.kinematic_rows = e.dof();  // ẋ = (q̇, q̈, ż): the q rows are q̇
  OdeIntegrator integrator(system, e.ode);
  std::vector<double> x(e.n_states()), row, x_hold(e.n_states());
  initial_state(e, x.data());
  std::vector<bool> in_contact;
  initial_contact_phase(e, ws, x.data(), in_contact);
  // A digital controller takes its first sample at t = 0, and one every period after.
  const bool digital = e.digital.enabled;
  long control_index = 1;
  if (digital) digital_control_step(e, ws, 0.0, x.data());
  integrator.reset(0.0, x.data());
  const auto& schedule = e.controller.schedule;
  const bool event_phases =
      schedule && schedule->phases.source == control::PhaseSource::ContactEvents;

  MetricsAccumulator metrics(e);
  RunResult result;
  if (sink) sink->header(timeseries_columns(e));
  if (trace) trace->header(state_names(e));
  std::vector<double> x_out(e.n_states()), xdot_out(e.n_states());
  std::string energy_failure;  // set by record() when the energy bound is crossed
  // xdot: ẋ at t from the step's interpolating polynomial, for a state read from it; its q̈
  // replaces the plant's own evaluation. Null (a restart's exact state, no step to read from):
  // keep f(t, x)'s q̈.
  auto record = [&](double t, const double* state, const double* xdot) {
    bool finite = xdot != nullptr;
    for (int j = 0; finite && j < e.dof(); ++j) finite = std::isfinite(xdot[e.dof() + j]);
    ws.plant_acceleration_given = finite;
    evaluate_closed_loop(e, ws, t, state, nullptr);
    ws.plant_acceleration_given = false;
    if (finite)
      for (int j = 0; j < e.dof(); ++j) ws.qdd[j] = xdot[e.dof() + j];
    const double V = control::lyapunov_function(e.controller, ws.model_ws.M, ws.signals);
    const double kinetic = 0.5 * quadratic_form(ws.model_ws.M, ws.qd);
    if (!(kinetic <= e.bounds.max_kinetic_energy_J) && energy_failure.empty()) {
      std::ostringstream os;
      os << "diverged: the plant's kinetic energy " << kinetic << " J exceeds "
         << e.bounds.max_kinetic_energy_J << " J at t = " << t << " s";
      energy_failure = os.str();
    }
    metrics.add_sample(e, ws, t, V, kinetic);
    if (sink) {
      write_row(e, ws, t, V, row);
      sink->row(row);
    }
  };
  // The sampled switching law: evaluate δΘ at the hold instants and keep it in between.
  const auto& cfg = e.controller.config;
  // (A digital controller samples it with everything else.)
  const bool sampled = !digital && cfg.kind == control::ControllerKind::RobustPassivity &&
                       cfg.law == control::RobustLaw::Switching && cfg.switching_hold_s > 0;
  auto latch_robust_term = [&](double t, const double* state) {
    ws.hold_robust_term = false;
    evaluate_closed_loop(e, ws, t, state, nullptr);
    ws.held_delta_theta = ws.signals.delta_theta;
    ws.hold_robust_term = true;
    ws.rhs_state_valid = false;
  };
  auto fail = [&](const std::string& reason, const std::string& failure) {
    result.ok = false;
    result.status = "failed";
    result.reason = reason;
    result.failure = failure;
  };
  // Ends the run as diverged once record() has seen the energy bound crossed.
  auto energy_bound_crossed = [&] {
    if (energy_failure.empty()) return false;
    fail(energy_failure, "diverged");
    return true;
  };
  // Ends the run when a state, returned or interpolated, is non-finite or out of bounds.
  auto unhealthy = [&](const double* state, double t) {
    if (state_is_healthy(e, state)) return false;
    const std::string health = state_health(e, state, t);
    if (health.empty()) return false;
    fail(health, health.rfind("diverged", 0) == 0 ? "diverged" : "non_finite_state");
    return true;
  };
  long hold_index = 1;
  if (sampled) latch_robust_term(0.0, x.data());
  record(0.0, x.data(), nullptr);

  const double dt = 1.0 / e.output_rate_hz;
  const long n_out = std::max(1L, std::lround(e.duration_s * e.output_rate_hz));
  auto sample_time = [&](long k) { return k == n_out ? e.duration_s : k * dt; };
  long k = 1;
  double t_reached = 0;
  // Records every output sample up to t from the last step's interpolating polynomial (one
  // step per solver call: an output costs no solver call). False when the run must end.
  auto record_outputs_until = [&](double t) {
    for (; k <= n_out && sample_time(k) <= t; ++k) {
      const double t_k = sample_time(k);
      integrator.interpolate(t_k, x_out.data(), xdot_out.data());
      if (unhealthy(x_out.data(), t_k)) return false;
      record(t_k, x_out.data(), xdot_out.data());
      if (energy_bound_crossed()) return false;
    }
    return true;
  };
  int restarts = 0;
  double last_restart_t = -INFINITY;
  while (k <= n_out) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      result.ok = false;
      result.status = "cancelled";
      result.reason = "cancelled";
      break;
    }
    const double t_sample = sample_time(k);
    const double t_hold = sampled ? hold_index * cfg.switching_hold_s : INFINITY;
    // The solver also stops where a schedule's targets have a kink (phase switch, blend end);
    // under zero-order hold they do not reach the plant between samples.
    const double t_break = schedule && !digital ? control::next_schedule_breakpoint(
                                                      *schedule, ws.schedule_state, t_reached)
                                                : INFINITY;
    // (No step at the end of the run: its u would act on nothing.)
    double t_control = digital ? control_index * e.digital.period_s() : INFINITY;
    if (t_control >= e.duration_s * (1 - 1e-12)) t_control = INFINITY;
    const double t_stop = std::min({t_hold, t_break, t_control});
    // A stop within rounding of a sample is that sample (both are k·Δ products).
    const bool coincide = std::abs(t_stop - t_sample) <= 1e-12 * std::max(1.0, t_sample);
    // Outputs are interpolated; only the stops (and the end) stop the solver.
    const AdvanceResult step =
        integrator.step(t_sample, coincide ? t_sample : std::min(t_stop, e.duration_s));
    const double* state = integrator.state();
    t_reached = step.t;
    if (trace && step.status != AdvanceStatus::Failed) {
      const OdeStatistics& so_far = integrator.statistics();
      trace->step({step.t, integrator.last_step_details(), so_far.error_test_failures,
                   so_far.nonlinear_convergence_failures, step.status == AdvanceStatus::Root,
                   step.status == AdvanceStatus::Stopped});
    }
    if (step.status == AdvanceStatus::Failed && step.restartable && restarts < kMaxSolverRestarts &&
        step.t > last_restart_t) {
      // The error test or the corrector failed repeatedly on the step after an accepted state,
      // h shrinking to ~1e-8 s on a smooth stretch: the multistep history, not the state, is at
      // fault (the same plant passes on another step sequence). Start afresh from that state.
      ++restarts;
      last_restart_t = step.t;
      x_hold.assign(state, state + e.n_states());
      integrator.restart(step.t, x_hold.data());
      continue;
    }
    if (step.status == AdvanceStatus::Failed) {
      std::string reason = step.reason;
      if (restarts > 0)
        reason.append("; after ")
            .append(std::to_string(restarts))
            .append(" restart(s) of the solver");
      fail("solver: " + reason, step.kind);
      if (!std::isnan(ws.mass_matrix_failure_t)) {
        // The right-hand side refused a state where the plant's M(q) is not positive definite.
        std::ostringstream os;
        os << "the plant's mass matrix M(q) is not positive definite at t = "
           << ws.mass_matrix_failure_t << " s (" << step.reason << ")";
        fail(os.str(), "mass_matrix_indefinite");
      }
      break;
    }
    // Every stop due by now is taken here, also one that the snap to a sample passed over, and
    // one that a root landed on.
    const double tie = 1e-12 * std::max(1.0, step.t);  // as `coincide` above
    const double due = step.t + tie;
    const bool root = step.status == AdvanceStatus::Root;
    const bool stop_due = (step.status == AdvanceStatus::Stopped || root) && t_stop <= due;
    // The samples this step passed come from its polynomial, each checked; one at a due stop is
    // taken there, with the exact state. Then the state at the step's end is checked.
    if (!record_outputs_until(stop_due ? step.t - tie : step.t)) break;
    if (unhealthy(state, step.t)) break;
    if (!root && !stop_due) continue;
    if (root) {
      // A touchdown or lift-off: the contact force's slope jumps, so restart the multistep
      // history there instead of letting BDF interpolate across the kink.
      const auto& dirs = integrator.root_directions();
      for (int p = 0; p < static_cast<int>(dirs.size()); ++p) {
        if (dirs[p] == 0) continue;
        metrics.add_contact_event(p, dirs[p]);
        in_contact[p] = dirs[p] < 0;
      }
      if (event_phases) {
        const auto& ph = schedule->phases;
        const int phase =
            control::contact_event_phase(in_contact[ph.heel_slot], in_contact[ph.toe_slot]);
        control::switch_phase(*schedule, ws.schedule_state, phase, step.t);
        ws.rhs_state_valid = false;
      }
    }
    x_hold.assign(state, state + e.n_states());
    if (stop_due) {
      const bool at_sample = k <= n_out && std::abs(sample_time(k) - step.t) <= tie;
      if (t_control <= due) {  // u_k is in force from t_k on: sample before recording
        digital_control_step(e, ws, step.t, x_hold.data());
        ++control_index;
      }
      if (at_sample) record(sample_time(k), x_hold.data(), nullptr), ++k;
      if (energy_bound_crossed()) break;
      if (t_hold <= due) {
        latch_robust_term(step.t, x_hold.data());
        ++hold_index;
      }
    }
    integrator.reinit(step.t, x_hold.data());
  }
  result.end_time_s = t_reached;
  result.solver = integrator.statistics();
  result.control_steps = ws.digital.samples;
  result.control_law_time_ns = ws.digital.law_time_ns;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  metrics.finish(e, result);
  return result;
}

}  // namespace rpbc::sim
