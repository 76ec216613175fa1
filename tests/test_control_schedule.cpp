// Impedance scheduled per gait phase: phase bookkeeping, the blend's identities (continuity,
// rate = derivative, a = v̇), bumpless torque at a switch, and a constant schedule that
// reproduces the constant controller exactly.
#include <catch2/catch.hpp>
#include <cmath>

#include "control/impedance_schedule.hpp"
#include "sim/closed_loop.hpp"
#include "sim/simulate.hpp"
#include "spec/experiment_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

namespace {

spec::LoadedSpec paper_low(std::vector<std::string> sets = {}) {
  sets.push_back("/output/timeseries=false");
  return spec::load_experiment(test::source_path("experiments/paper_low_impedance.json"), sets);
}

const char* kSchedule =
    "/controller/schedule={\"blend_s\": 0.03, \"impedance\": {"
    "\"knee\": {\"stance\": {\"k\": 3000, \"b\": 200, \"I\": 0.2}, \"swing\": {\"k\": 200, "
    "\"b\": 20}},"
    "\"ankle\": {\"stance\": {\"k\": 1500}, \"pre_swing\": {\"k\": 800, \"b\": 60}}}}";

control::ImpedanceSchedule two_phase_schedule(double blend_s) {
  control::ImpedanceSchedule s;
  s.phases.names = {"stance", "swing"};
  s.phases.boundaries = {0.0, 0.6};
  s.phases.period_s = 1.0;
  s.blend_s = blend_s;
  s.targets = {{{0.1, 100, 2000}}, {{0.3, 10, 100}}};
  return s;
}

// Targets per contact-event phase (loading response, stance, pre-swing, swing), one IC slot.
control::ImpedanceSchedule contact_event_schedule(
    double blend_s, std::vector<std::vector<control::TargetImpedance>> targets) {
  control::ImpedanceSchedule s;
  s.phases.source = control::PhaseSource::ContactEvents;
  s.phases.names = control::contact_event_phase_names();
  s.blend_s = blend_s;
  s.targets = std::move(targets);
  return s;
}

}  // namespace

TEST_CASE("gait-fraction phases follow the boundaries and wrap around the stride", "[control]") {
  control::PhaseModel ph;
  ph.names = {"a", "b", "c"};
  ph.boundaries = {0.2, 0.5, 0.9};
  ph.period_s = 2.0;
  int phase = -1;
  double start = 0;
  control::gait_fraction_phase(ph, 0.0, phase, start);  // before the first boundary: the last
  CHECK(phase == 2);
  CHECK(start == Approx(-0.2));
  control::gait_fraction_phase(ph, 0.4, phase, start);
  CHECK(phase == 0);
  CHECK(start == Approx(0.4));
  control::gait_fraction_phase(ph, 1.5, phase, start);
  CHECK(phase == 1);
  CHECK(start == Approx(1.0));
  control::gait_fraction_phase(ph, 2.0 * 3 + 1.9, phase, start);
  CHECK(phase == 2);
  CHECK(start == Approx(7.8));
}

TEST_CASE("the blended target is continuous and its rate is its time derivative", "[control]") {
  const auto s = two_phase_schedule(0.05);
  const control::ScheduleState state = control::initial_schedule_state(s, 0);
  control::TargetImpedance target[1], rate[1], before[1], after[1], dummy[1];
  // Across the switch at t = 0.6 and through the blend: no jump, rate = central difference.
  for (double t : {0.6, 0.61, 0.625, 0.649}) {
    const double h = 1e-7;
    control::scheduled_target(s, state, t, target, rate);
    control::scheduled_target(s, state, t - h, before, dummy);
    control::scheduled_target(s, state, t + h, after, dummy);
    INFO("t = " << t);
    // The rates peak at 1.5·Δ/blend: 57,000 N·m/rad/s for k and 6 kg·m²/s for I.
    CHECK(std::abs(after[0].stiffness - before[0].stiffness) < 0.1);
    CHECK((after[0].stiffness - before[0].stiffness) / (2 * h) ==
          Approx(rate[0].stiffness).margin(0.5));
    CHECK((after[0].inertia - before[0].inertia) / (2 * h) == Approx(rate[0].inertia).margin(1e-4));
  }
  control::scheduled_target(s, state, 0.5, target, rate);
  CHECK(target[0].stiffness == 2000);
  CHECK(rate[0].stiffness == 0);
  control::scheduled_target(s, state, 0.7, target, rate);
  CHECK(target[0].stiffness == 100);
  // Half way through the smoothstep: the mean of the two targets.
  control::scheduled_target(s, state, 0.625, target, rate);
  CHECK(target[0].stiffness == Approx(1050).epsilon(1e-12));
  // The run starts inside phase 0: no transition into it at t = 0.
  control::scheduled_target(s, state, 0.0, target, rate);
  CHECK(target[0].stiffness == 2000);
  // ... but the next stride's switch back into phase 0 blends.
  control::scheduled_target(s, state, 1.01, target, rate);
  CHECK(target[0].stiffness > 100);
  CHECK(target[0].stiffness < 2000);
}

TEST_CASE("breakpoints are the switches and the blend ends where the targets differ", "[control]") {
  auto s = two_phase_schedule(0.05);
  const control::ScheduleState state = control::initial_schedule_state(s, 0);
  CHECK(control::next_schedule_breakpoint(s, state, 0.0) == Approx(0.6));
  CHECK(control::next_schedule_breakpoint(s, state, 0.6) == Approx(0.65));
  CHECK(control::next_schedule_breakpoint(s, state, 0.65) == Approx(1.0));
  CHECK(control::next_schedule_breakpoint(s, state, 1.0) == Approx(1.05));
  s.targets[1] = s.targets[0];  // identical phases: nothing to stop for
  CHECK(std::isinf(control::next_schedule_breakpoint(s, state, 0.0)));
}

TEST_CASE("a contact-event switch starts from the target in force, even mid-transition",
          "[control]") {
  const auto s = contact_event_schedule(
      0.1, {{{0.1, 10, 100}}, {{0.1, 20, 400}}, {{0.1, 30, 900}}, {{0.1, 5, 50}}});
  CHECK(control::contact_event_phase(true, false) == 0);
  CHECK(control::contact_event_phase(true, true) == 1);
  CHECK(control::contact_event_phase(false, true) == 2);
  CHECK(control::contact_event_phase(false, false) == 3);
  auto state = control::initial_schedule_state(s, 3);
  control::TargetImpedance before[1], after[1], rate[1];
  control::scheduled_target(s, state, 1.0, before, rate);
  control::switch_phase(s, state, 0, 1.0);
  control::scheduled_target(s, state, 1.0, after, rate);
  CHECK(after[0].stiffness == before[0].stiffness);
  // Interrupted half way: the next transition starts where this one stood.
  control::scheduled_target(s, state, 1.05, before, rate);
  control::switch_phase(s, state, 1, 1.05);
  control::scheduled_target(s, state, 1.05, after, rate);
  CHECK(after[0].stiffness == before[0].stiffness);
  CHECK(after[0].stiffness == Approx(75));
  control::scheduled_target(s, state, 2.0, after, rate);
  CHECK(after[0].stiffness == 400);
}

TEST_CASE("an interrupted transition keeps the target's rate continuous and within the targets",
          "[control]") {
  // I falls from 1.0 to 0.01 and is interrupted late (x = 0.82), where a Hermite start at the
  // rate in force would dip 7 % of the span below 0.01, i.e. below zero.
  const auto s = contact_event_schedule(
      0.1, {{{1.0, 10, 100}}, {{0.01, 20, 400}}, {{0.01, 30, 900}}, {{0.5, 5, 50}}});
  auto state = control::initial_schedule_state(s, 0);
  control::switch_phase(s, state, 1, 1.0);
  control::TargetImpedance before[1], after[1], rate_before[1], rate_after[1], dummy[1];
  const double t_switch = 1.082;
  control::scheduled_target(s, state, t_switch, before, rate_before);
  REQUIRE(rate_before[0].inertia < -1.0);  // [kg·m²/s]
  control::switch_phase(s, state, 2, t_switch);
  REQUIRE(state.interrupted.size() == 1);
  control::scheduled_target(s, state, t_switch, after, rate_after);
  CHECK(after[0].inertia == before[0].inertia);
  CHECK(after[0].stiffness == before[0].stiffness);
  CHECK(rate_after[0].inertia == Approx(rate_before[0].inertia).epsilon(1e-12));
  CHECK(rate_after[0].stiffness == Approx(rate_before[0].stiffness).epsilon(1e-12));
  // A second interruption before the first transition has ended: three stages at once.
  const double t_second = 1.09;
  control::scheduled_target(s, state, t_second, before, rate_before);
  control::switch_phase(s, state, 3, t_second);
  REQUIRE(state.interrupted.size() == 2);
  control::scheduled_target(s, state, t_second, after, rate_after);
  CHECK(after[0].inertia == before[0].inertia);
  CHECK(rate_after[0].inertia == Approx(rate_before[0].inertia).epsilon(1e-12));
  // Through the chain: the rate is the target's derivative, I stays within [0.01, 1], and the
  // breakpoints are the stages' ends.
  for (double t = t_second; t < t_second + 0.1; t += 0.0005) {
    const double h = 1e-7;
    control::TargetImpedance target[1], rate[1], plus[1], minus[1];
    control::scheduled_target(s, state, t, target, rate);
    control::scheduled_target(s, state, t + h, plus, dummy);
    control::scheduled_target(s, state, std::max(t_second, t - h), minus, dummy);
    INFO("t = " << t);
    CHECK(target[0].inertia >= 0.01);
    CHECK(target[0].inertia <= 1.0);
    const double span = t + h - std::max(t_second, t - h);
    CHECK((plus[0].inertia - minus[0].inertia) / span == Approx(rate[0].inertia).margin(1e-3 * 10));
  }
  CHECK(control::next_schedule_breakpoint(s, state, t_second) == Approx(1.1));
  CHECK(control::next_schedule_breakpoint(s, state, 1.1) == Approx(t_switch + 0.1));
  CHECK(control::next_schedule_breakpoint(s, state, t_switch + 0.1) == Approx(t_second + 0.1));
  control::scheduled_target(s, state, t_second + 0.1, after, rate_after);
  CHECK(after[0].inertia == 0.5);
  CHECK(rate_after[0].inertia == 0);
  // The next switch after the chain has ended starts afresh from phase 3's target.
  control::switch_phase(s, state, 0, 3.0);
  CHECK(state.interrupted.empty());
  CHECK(state.from[0].inertia == 0.5);
}

TEST_CASE("a chained transition whose first stage has ended is pruned without a jump",
          "[control]") {
  const auto s = contact_event_schedule(
      0.1, {{{1.0, 10, 100}}, {{0.2, 20, 400}}, {{0.6, 30, 900}}, {{0.05, 5, 50}}});
  auto state = control::initial_schedule_state(s, 0);
  control::switch_phase(s, state, 1, 0.0);   // 1.0 → 0.2, ends at 0.1
  control::switch_phase(s, state, 2, 0.05);  // interrupts it: → 0.6, ends at 0.15
  REQUIRE(state.interrupted.size() == 1);
  control::TargetImpedance before[1], after[1], rate_before[1], rate_after[1];
  control::scheduled_target(s, state, 0.12, before, rate_before);
  control::switch_phase(s, state, 3, 0.12);  // the first stage is over by now: dropped
  REQUIRE(state.interrupted.size() == 1);
  CHECK(state.interrupted[0].phase == 2);
  CHECK(state.from[0].inertia == 0.2);
  control::scheduled_target(s, state, 0.12, after, rate_after);
  CHECK(after[0].inertia == before[0].inertia);
  CHECK(after[0].stiffness == before[0].stiffness);
  CHECK(rate_after[0].inertia == Approx(rate_before[0].inertia).epsilon(1e-12));
  CHECK(rate_before[0].inertia != 0);
  CHECK(control::next_schedule_breakpoint(s, state, 0.12) == Approx(0.15));
  CHECK(control::next_schedule_breakpoint(s, state, 0.15) == Approx(0.22));
}

TEST_CASE("a contact event that interrupts a blend of I leaves the torque continuous",
          "[control]") {
  // At one state x: u just before and at an interrupting switch. Starting the new blend at
  // rate 0 would jump u by about M̂ ΔḞ_r z.
  const auto spec = paper_low(
      {"/controller/schedule={\"phases\": {\"source\": \"contact_events\"}, \"blend_s\": 0.02, "
       "\"impedance\": {\"ankle\": {\"loading_response\": {\"I\": 0.5}, \"stance\": {\"I\": "
       "0.05}, \"pre_swing\": {\"I\": 0.3}, \"swing\": {\"I\": 0.1}}}}"});
  const sim::Experiment& e = spec.experiment;
  const control::ImpedanceSchedule& schedule = *e.controller.schedule;
  sim::ClosedLoopWorkspace ws(e);
  std::vector<double> x(e.n_states());
  sim::initial_state(e, x.data());
  const int n = e.dof();
  for (int i = 0; i < n; ++i) x[i] += 0.02;
  for (int c = 0; c < e.n_impedance(); ++c) x[2 * n + c] = 0.5;
  ws.schedule_state = control::initial_schedule_state(schedule, 3);
  control::switch_phase(schedule, ws.schedule_state, 0, 1.0);  // heel strike: I 0.1 → 0.5
  const double t = 1.01;                                       // half way: İ at its peak
  sim::evaluate_closed_loop(e, ws, t, x.data(), nullptr);
  const VectorN before = ws.signals.u;
  REQUIRE(std::abs(ws.signals.F_r_rate[1]) > 100);
  control::switch_phase(schedule, ws.schedule_state, 1, t);  // foot flat: → 0.05
  sim::evaluate_closed_loop(e, ws, t, x.data(), nullptr);
  const double jump = (ws.signals.u - before).cwiseAbs().maxCoeff();
  INFO("u jump " << jump << " N·m");
  CHECK(jump < 1e-9 * before.cwiseAbs().maxCoeff());
}

TEST_CASE("a schedule whose phases are all equal reproduces the constant controller exactly",
          "[control][sim]") {
  const auto constant = paper_low({"/duration_s=1.5"});
  for (const char* source : {"gait_fraction", "contact_events"}) {
    const auto scheduled = paper_low(
        {"/duration_s=1.5", "/controller/schedule={\"impedance\": {\"knee\": {}, \"ankle\": {}}}",
         std::string("/controller/schedule/phases/source=\"") + source + "\""});
    REQUIRE(scheduled.experiment.controller.schedule);
    const sim::RunResult a = sim::simulate(constant.experiment);
    const sim::RunResult b = sim::simulate(scheduled.experiment);
    INFO(source);
    REQUIRE(a.ok);
    REQUIRE(b.ok);
    CHECK(a.solver.steps == b.solver.steps);
    CHECK(a.solver.rhs_evals == b.solver.rhs_evals);
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
      CHECK(a.joints[j].peak_square_error == b.joints[j].peak_square_error);
      CHECK(a.joints[j].max_abs_torque == b.joints[j].max_abs_torque);
      CHECK(a.joints[j].torque_total_variation == b.joints[j].torque_total_variation);
    }
    for (std::size_t p = 0; p < a.contacts.size(); ++p)
      CHECK(a.contacts[p].peak_normal_force_N == b.contacts[p].peak_normal_force_N);
    CHECK(a.energy_consumed_J == b.energy_consumed_J);
    CHECK(b.phase_changes > 0);
  }
}

TEST_CASE("with a time-varying F_r the reference acceleration is still a = dv/dt", "[control]") {
  // Along the closed loop's flow x' = f(t, x), v(t, x(t)) changes at the rate a (Eq. 8 with
  // the −Ḟ_r z term); checked by a central difference inside a transition.
  const auto spec = paper_low({kSchedule, "/controller/schedule/blend_s=0.05"});
  const sim::Experiment& e = spec.experiment;
  sim::ClosedLoopWorkspace ws(e);
  std::vector<double> x(e.n_states()), xdot(e.n_states()), xp(e.n_states()), xm(e.n_states());
  sim::initial_state(e, x.data());
  const int n = e.dof();
  // A state off the reference with a sizeable compensator state.
  for (int i = 0; i < n; ++i) x[i] += 0.01 * (i + 1), x[n + i] -= 0.05 * (i + 1);
  for (int c = 0; c < e.n_impedance(); ++c) x[2 * n + c] = 0.3 * (c + 1);
  const double t = 0.1 * 1.1 + 0.02;  // loading response → stance, inside the blend
  sim::evaluate_closed_loop(e, ws, t, x.data(), xdot.data());
  REQUIRE(ws.signals.F_r_rate.cwiseAbs().maxCoeff() > 0);
  const VectorN a = ws.signals.a;
  const double h = 1e-6;
  for (int i = 0; i < e.n_states(); ++i) xp[i] = x[i] + h * xdot[i], xm[i] = x[i] - h * xdot[i];
  sim::evaluate_closed_loop(e, ws, t + h, xp.data(), xdot.data());
  const VectorN vp = ws.signals.v;
  sim::evaluate_closed_loop(e, ws, t - h, xm.data(), xdot.data());
  const VectorN vm = ws.signals.v;
  for (int j = 0; j < n; ++j) {
    INFO("joint " << j);
    CHECK((vp[j] - vm[j]) / (2 * h) == Approx(a[j]).epsilon(1e-5).margin(1e-4));
  }
}

TEST_CASE("while the inertia blends the closed loop on r = 0 is the target of that instant",
          "[control]") {
  // On r_IC = 0, z = −I(q̃̇ + Λq̃); with the law's ż (Eq. 3) and ṙ = 0,
  // q̃̈ = −Λq̃̇ − Ḟ_r z − F_r ż, and I q̃̈ + b q̃̇ + k q̃ must equal w − T_I at every instant, also
  // while I moves (the gains carry the İ terms that differentiating z adds).
  const auto spec = paper_low({kSchedule, "/controller/schedule/blend_s=0.05"});
  const sim::Experiment& e = spec.experiment;
  const control::Controller& ctrl = e.controller;
  sim::ClosedLoopWorkspace ws(e);
  std::vector<double> x(e.n_states()), xdot(e.n_states());
  sim::initial_state(e, x.data());
  const int n = e.dof();
  for (int i = 0; i < n; ++i) x[i] += 0.01 * (i + 1), x[n + i] -= 0.05 * (i + 1);
  const double t = 0.1 * 1.1 + 0.02;  // loading response → stance: the knee's I blends
  sim::evaluate_closed_loop(e, ws, t, x.data(), xdot.data());
  REQUIRE(std::abs(ws.signals.target_rate[0].inertia) > 1.0);  // [kg·m²/s]
  VectorN q_d(n), qd_d(n), qdd_d(n);
  e.reference.evaluate(t, q_d, qd_d, qdd_d);
  for (int c = 0; c < e.n_impedance(); ++c) {
    const int j = ctrl.config.impedance_joints[c];
    const double e_q = x[j] - q_d[j], e_qd = x[n + j] - qd_d[j];
    x[2 * n + c] = -(e_qd + ctrl.config.Lambda[j] * e_q) / ws.signals.scheduled_gains.F_r[c];
  }
  sim::evaluate_closed_loop(e, ws, t, x.data(), xdot.data());
  for (int c = 0; c < e.n_impedance(); ++c) {
    const int j = ctrl.config.impedance_joints[c];
    INFO("joint " << j);
    REQUIRE(std::abs(ws.signals.r[j]) < 1e-9);
    const control::TargetImpedance& tg = ws.signals.target_now[c];
    const double e_q = ws.signals.tracking_error[j], e_qd = ws.signals.tracking_error_rate[j];
    const double z = x[2 * n + c], z_dot = ws.signals.compensator_rate[c];
    const double e_qdd = -ctrl.config.Lambda[j] * e_qd - ws.signals.F_r_rate[c] * z -
                         ws.signals.scheduled_gains.F_r[c] * z_dot;
    const double lhs = tg.inertia * e_qdd + tg.damping * e_qd + tg.stiffness * e_q;
    const double rhs = ws.signals.scheduled_gains.offset[c] - ws.T_e[j];
    CHECK(lhs == Approx(rhs).epsilon(1e-9).margin(1e-9 * (std::abs(rhs) + tg.stiffness)));
  }
}

TEST_CASE("with blending the torque has no jump at a phase switch, without it it jumps",
          "[control]") {
  // u(t_s + δ, x) − u(t_s − δ, x) at one state x: → 0 with δ when blended, finite when hard.
  auto jump = [](double blend, double delta) {
    const auto spec =
        paper_low({kSchedule, "/controller/schedule/blend_s=" + std::to_string(blend)});
    const sim::Experiment& e = spec.experiment;
    sim::ClosedLoopWorkspace ws(e);
    std::vector<double> x(e.n_states());
    sim::initial_state(e, x.data());
    for (int i = 0; i < e.dof(); ++i) x[i] += 0.02;
    const double t_switch = 0.5 * 1.1;  // stance → pre_swing
    sim::evaluate_closed_loop(e, ws, t_switch - delta, x.data(), nullptr);
    const VectorN before = ws.signals.u;
    sim::evaluate_closed_loop(e, ws, t_switch + delta, x.data(), nullptr);
    return (ws.signals.u - before).cwiseAbs().maxCoeff();
  };
  // Continuous: the change shrinks in proportion to δ (u also moves with the reference).
  const double blended = jump(0.03, 1e-9), blended_wide = jump(0.03, 1e-6);
  const double hard = jump(0.0, 1e-9);
  INFO("blended " << blended << " / " << blended_wide << " N·m, hard " << hard << " N·m");
  CHECK(blended < 2e-3 * blended_wide);
  CHECK(hard > 1.0);
  CHECK(hard > 1e4 * blended);
}

TEST_CASE("a scheduled run attains each phase's target impedance", "[control][sim]") {
  const auto spec = paper_low({kSchedule, "/controller/robust/epsilon=1"});
  const sim::RunResult r = sim::simulate(spec.experiment);
  REQUIRE(r.ok);
  int checked = 0;
  for (const auto& f : r.impedance) {
    if (!f.identifiable || f.phase == "swing") continue;
    INFO(f.joint << "@" << f.phase);
    CHECK(f.attained[2] == Approx(f.target[2]).epsilon(0.05));
    ++checked;
  }
  CHECK(checked >= 4);
}

TEST_CASE("schedule mistakes are user errors with the JSON path", "[control][spec]") {
  auto error = [](std::vector<std::string> sets) {
    return test::user_error_of([&] { paper_low(sets); });
  };
  auto e1 = error({"/controller/schedule={\"impedance\": {\"knee\": {\"stanse\": {\"k\": 1}}}}"});
  CHECK(e1.pointer() == "/controller/schedule/impedance/knee/stanse");
  CHECK(e1.hint().find("stance") != std::string::npos);
  auto e2 = error({"/controller/schedule={\"impedance\": {\"thigh\": {}}}"});
  CHECK(e2.pointer() == "/controller/schedule/impedance/thigh");
  auto e3 =
      error({"/controller/schedule={\"impedance\": {}, \"phases\": {\"boundaries\": [0, "
             "0.5]}}"});
  CHECK(e3.pointer() == "/controller/schedule/phases/boundaries");
  auto e4 = error({"/controller/schedule={\"impedance\": {}, \"blend_s\": 0.2}"});
  CHECK(e4.pointer() == "/controller/schedule/blend_s");
  auto e5 =
      error({"/controller/schedule={\"impedance\": {}, \"phases\": {\"source\": "
             "\"contact_events\", \"heel\": \"hel\"}}"});
  CHECK(e5.pointer() == "/controller/schedule/phases/heel");
  CHECK(e5.hint().find("heel") != std::string::npos);
  auto e6 =
      error({"/controller/schedule={\"impedance\": {}, \"phases\": {\"names\": [\"a\", "
             "\"b\"], \"boundaries\": [0.5, 0.2]}}"});
  CHECK(e6.pointer() == "/controller/schedule/phases/boundaries/1");
}
