// The closed loop of the paper on the shipped prosthesis robot: properties the theory
// promises (Section II) and the study's trends (Section IV), checked on short runs.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "io/json_output.hpp"
#include "io/run_report.hpp"
#include "model/kinematics.hpp"
#include "model/regressor.hpp"
#include "sim/ode_integrator.hpp"
#include "sim/simulate.hpp"
#include "sim_support.hpp"
#include "spec/experiment_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

namespace {
using test::paper;

// Keeps every row of a run's time series.
struct RowCollector : sim::TimeseriesSink {
  std::vector<std::vector<double>> rows;
  void header(const std::vector<std::string>&) override {}
  void row(std::span<const double> values) override {
    rows.emplace_back(values.begin(), values.end());
  }
};
}  // namespace

TEST_CASE("with exact parameters and no contact every tracking error decays", "[sim]") {
  const auto spec = paper("low", {"/plant/kind=\"nominal\"", "/environment/kind=\"none\"",
                                  "/duration_s=2", "/reference/joints/hip/offset={\"offset\": 0}",
                                  "/integrator/rtol=1e-9", "/integrator/atol=1e-11"});
  const sim::RunResult r = sim::simulate(spec.experiment);
  REQUIRE(r.ok);
  for (const auto& j : r.joints) {
    INFO(j.name << ": peak square error " << j.peak_square_error);
    // Started on the reference with exact Θ₀ and no force, the loop stays on it up to the
    // integration tolerance.
    CHECK(j.peak_square_error < 1e-14);
  }
}

TEST_CASE("with exact parameters and no contact a start off the reference decays", "[sim]") {
  // The same loop started 1e-2 rad and 0.1 rad/s off the reference: the MC errors decay at the
  // rates K/M and Λ, the IC errors as the target impedance I q̃̈ + b q̃̇ + k q̃ = 0 dictates (the
  // knee's slow pole, k/b ≈ 6.7 /s, leaves e^(−13) of the start after 2 s).
  const auto spec = paper("low", {"/plant/kind=\"nominal\"", "/environment/kind=\"none\"",
                                  "/reference/joints/hip/offset={\"offset\": 0}",
                                  "/integrator/rtol=1e-9", "/integrator/atol=1e-11"});
  const sim::Experiment& e = spec.experiment;
  const int n = e.dof();
  test::BareClosedLoop loop(e);
  sim::OdeIntegrator& integrator = loop.integrator;
  std::vector<double> x(e.n_states());
  sim::initial_state(e, x.data());
  for (int j = 0; j < n; ++j) x[j] += 1e-2 * (j % 2 ? -1 : 1), x[n + j] += 0.1;
  loop.start(x);
  const double t_end = 2.0;
  const sim::AdvanceResult end = integrator.advance(t_end);
  REQUIRE(end.status == sim::AdvanceStatus::Reached);
  const double* xe = integrator.state();
  VectorN q_d(n), qd_d(n), qdd_d(n);
  e.reference.evaluate(t_end, q_d, qd_d, qdd_d);
  for (int j = 0; j < n; ++j) {
    const double err = xe[j] - q_d[j], err_rate = xe[n + j] - qd_d[j];
    INFO(e.model.joints[j].name << ": q error " << err << " rad, rate error " << err_rate
                                << " rad/s at t = 2 s");
    CHECK(std::abs(err) < 1e-4 * 1e-2);
    CHECK(std::abs(err_rate) < 1e-4 * 0.1);
  }
}

TEST_CASE("the closed-loop right-hand side satisfies Eq. 11 with full feed-through", "[sim]") {
  // M ṙ + C r + K r = Y(Θ̂ − Θ): evaluate both sides at a perturbed state.
  const auto spec = paper("high");
  const sim::Experiment& e = spec.experiment;
  sim::ClosedLoopWorkspace ws(e);
  ws.signals.want_regressor = true;
  std::vector<double> x(e.n_states()), xdot(e.n_states());
  sim::initial_state(e, x.data());
  for (int i = 0; i < e.n_states(); ++i) x[i] += 1e-3 * std::sin(3.0 * i + 1.0);
  const double t = 0.37, h = 1e-6;
  sim::evaluate_closed_loop(e, ws, t, x.data(), xdot.data());
  sim::evaluate_closed_loop(e, ws, t, x.data(), nullptr);  // the diagnostics: Y
  const VectorN r0 = ws.signals.r;
  const MatrixN M = ws.model_ws.M;
  const ParamVector theta_hat = e.controller.theta0 + ws.signals.delta_theta;
  const RegressorMatrix Y = ws.signals.Y;
  const VectorN K = e.controller.config.K;
  // ṙ by a central difference along the trajectory.
  std::vector<double> xp(x), xm(x);
  for (int i = 0; i < e.n_states(); ++i) xp[i] += h * xdot[i], xm[i] -= h * xdot[i];
  sim::evaluate_closed_loop(e, ws, t + h, xp.data(), nullptr);
  const VectorN rp = ws.signals.r;
  sim::evaluate_closed_loop(e, ws, t - h, xm.data(), nullptr);
  const VectorN rm = ws.signals.r;
  const VectorN r_dot = (rp - rm) / (2 * h);
  // C(q, q̇) r from the plant's parameters.
  model::Workspace mws(e.model);
  VectorN q = Eigen::Map<const Eigen::VectorXd>(x.data(), e.dof());
  VectorN qd = Eigen::Map<const Eigen::VectorXd>(x.data() + e.dof(), e.dof());
  model::update_kinematics(e.model, mws, q);
  RegressorMatrix Ys;
  model::standard_regressor(e.model, e.params.layout, mws, qd, r0, VectorN::Zero(e.dof()), Ys);
  VectorN g_plus_R = Ys * e.plant.pi;  // C r + g + R
  model::standard_regressor(e.model, e.params.layout, mws, qd, VectorN::Zero(e.dof()),
                            VectorN::Zero(e.dof()), Ys);
  const VectorN Cr = g_plus_R - Ys * e.plant.pi;
  const VectorN lhs = M * r_dot + Cr + K.cwiseProduct(r0);
  const VectorN rhs = Y * (theta_hat - e.plant.theta);
  INFO("lhs " << lhs.transpose() << "\nrhs " << rhs.transpose());
  CHECK((lhs - rhs).norm() <= 1e-5 * (1 + rhs.norm()));
}

TEST_CASE(
    "V's rate along the closed loop is the paper's and not positive when rho bounds the error",
    "[sim]") {
  // V = ½rᵀMr + Σ_MC Λ_j K_j q̃_j². With Eq. 11 and Ṁ − 2C skew:
  //   V̇ = −Σ_MC K_j (q̃̇_j² + Λ_j² q̃_j²) − Σ_IC K_j r_j² + (Yᵀr)·(δΘ − Θ̃),   Θ̃ = Θ − Θ₀,
  // and the switching law's δΘ = −ρ Yᵀr/‖Yᵀr‖ makes the last term ≤ (‖Θ̃‖ − ρ)‖Yᵀr‖ ≤ 0. V̇ is
  // taken by a central difference along ẋ and compared with that formula; without the robust
  // term (ρ = 0) the same states must show V̇ > 0 somewhere, or the check would be vacuous.
  // Small errors (q̃ ~ 1e-6 rad) make the linear term dominate the quadratic ones.
  auto rates = [](double rho_relative, std::vector<double>& vdot, std::vector<double>& bound) {
    const auto spec = paper(
        "low", {"/controller/robust/law=\"switching\"", "/controller/robust/switching_hold_s=0",
                "/controller/robust/rho_relative=" + std::to_string(rho_relative)});
    const sim::Experiment& e = spec.experiment;
    const auto& cfg = e.controller.config;
    const int n = e.dof(), N = e.n_states();
    const ParamVector theta_tilde = e.plant.theta - e.controller.theta0;
    if (rho_relative > 0) REQUIRE(theta_tilde.norm() <= cfg.rho * (1 + 1e-12));
    sim::ClosedLoopWorkspace ws(e);
    std::vector<double> x(N), xdot(N), xp(N), xm(N);
    const double h = 2e-7;  // the difference's O(h²) error: 2e-5 of the scale here, 5e-4 at 1e-6
    for (int k = 0; k < 24; ++k) {
      const double t = 0.045 * k;  // across a stride: heel, toe, both and no contact
      e.reference.evaluate(t, ws.q_d, ws.qd_d, ws.qdd_d);
      for (int j = 0; j < n; ++j) {
        x[j] = ws.q_d[j] + 1e-6 * std::sin(1.0 + 3.0 * j + k);
        x[n + j] = ws.qd_d[j] + 1e-5 * std::cos(2.0 * j + 0.7 * k);
      }
      for (int c = 0; c < e.n_impedance(); ++c) x[2 * n + c] = 1e-6 * std::sin(c + 2.0 * k);
      sim::evaluate_closed_loop(e, ws, t, x.data(), xdot.data());
      sim::evaluate_closed_loop(e, ws, t, x.data(), nullptr);  // the signals and M at x
      const control::ControlSignals s = ws.signals;
      double formula = s.Ytr.dot(s.delta_theta - theta_tilde), quadratic = 0;
      for (int j = 0; j < n; ++j) {
        const bool mc = e.controller.ic_slot[j] < 0;
        const double qt = s.tracking_error[j], qtd = ws.qd[j] - ws.qd_d[j];
        quadratic -= mc ? cfg.K[j] * (qtd * qtd + cfg.Lambda[j] * cfg.Lambda[j] * qt * qt)
                        : cfg.K[j] * s.r[j] * s.r[j];
      }
      formula += quadratic;
      for (int i = 0; i < N; ++i) xp[i] = x[i] + h * xdot[i], xm[i] = x[i] - h * xdot[i];
      sim::evaluate_closed_loop(e, ws, t + h, xp.data(), nullptr);
      const double Vp = control::lyapunov_function(e.controller, ws.model_ws.M, ws.signals);
      sim::evaluate_closed_loop(e, ws, t - h, xm.data(), nullptr);
      const double Vm = control::lyapunov_function(e.controller, ws.model_ws.M, ws.signals);
      const double measured = (Vp - Vm) / (2 * h);
      const double scale = std::abs(quadratic) + s.Ytr.norm() * (cfg.rho + theta_tilde.norm());
      INFO("t " << t << ": V' measured " << measured << ", formula " << formula);
      CHECK(std::abs(measured - formula) <= 1e-4 * scale);
      vdot.push_back(measured);
      bound.push_back(quadratic + s.Ytr.norm() * (theta_tilde.norm() - cfg.rho));
    }
  };
  std::vector<double> vdot, bound;
  rates(0.1, vdot, bound);  // ρ = 0.1‖Θ₀‖ = ‖Θ̃‖
  for (std::size_t k = 0; k < vdot.size(); ++k) {
    INFO("state " << k << ": V' " << vdot[k] << ", bound " << bound[k]);
    CHECK(vdot[k] < 0);
    CHECK(vdot[k] <= bound[k] + 1e-4 * std::abs(bound[k]));
  }
  std::vector<double> vdot_free, unused;
  rates(0.0, vdot_free, unused);
  const auto rising =
      std::count_if(vdot_free.begin(), vdot_free.end(), [](double v) { return v > 0; });
  INFO("states with V' > 0 without the robust term: " << rising << " of " << vdot_free.size());
  CHECK(rising > 0);
}

TEST_CASE("the right-hand side does not depend on what the workspace computed before", "[sim]") {
  // The planar fast path (no regressor asked) and the 3D one give the same ẋ, and an output
  // sample (which skips M's factor) or a Jacobian column at another q leaves no stale cache.
  const auto spec = paper("low");
  const sim::Experiment& e = spec.experiment;
  const int N = e.n_states();
  sim::ClosedLoopWorkspace planar(e), spatial(e), reused(e);
  spatial.signals.want_regressor = true;
  std::vector<double> x(N), x_other(N), fresh(N), xd_planar(N), xd_spatial(N), xd_reused(N),
      scratch(N);
  for (int k = 0; k < 12; ++k) {
    const double t = 0.09 * k;  // across a stride: heel, toe, both and no contact
    sim::ClosedLoopWorkspace ws_fresh(e);
    e.reference.evaluate(t, ws_fresh.q_d, ws_fresh.qd_d, ws_fresh.qdd_d);
    for (int j = 0; j < e.dof(); ++j) {
      x[j] = ws_fresh.q_d[j] + 2e-3 * std::sin(1.0 + 3.0 * j + k);
      x[e.dof() + j] = ws_fresh.qd_d[j] + 0.05 * std::cos(2.0 * j + k);
    }
    for (int c = 0; c < e.n_impedance(); ++c) x[2 * e.dof() + c] = 1e-3 * std::sin(c + k);
    sim::evaluate_closed_loop(e, ws_fresh, t, x.data(), fresh.data());
    sim::evaluate_closed_loop(e, planar, t, x.data(), xd_planar.data());
    sim::evaluate_closed_loop(e, spatial, t, x.data(), xd_spatial.data());
    // An output sample at x with q̈ given, then a column at another q, then x again.
    reused.plant_acceleration_given = true;
    sim::evaluate_closed_loop(e, reused, t, x.data(), nullptr);
    reused.plant_acceleration_given = false;
    sim::evaluate_closed_loop(e, reused, t, x.data(), xd_reused.data());
    x_other = x;
    x_other[1] += 1e-7;
    sim::evaluate_closed_loop(e, reused, t, x_other.data(), scratch.data());
    sim::evaluate_closed_loop(e, reused, t, x.data(), scratch.data());
    for (int i = 0; i < N; ++i) {
      INFO("t " << t << " state " << i);
      const double tol = 1e-12 * (1 + std::abs(fresh[i]));
      CHECK(std::abs(xd_planar[i] - fresh[i]) <= tol);
      CHECK(std::abs(xd_spatial[i] - fresh[i]) <= tol);
      CHECK(xd_reused[i] == fresh[i]);
      CHECK(scratch[i] == fresh[i]);
    }
  }
}

TEST_CASE("with contact and a small epsilon the attained impedance matches the target", "[sim]") {
  // ε is in the mixed units of ‖Yᵀr‖ and acts as a gain (model card): ε = 10 keeps the law in
  // its linear zone. (ε = 1 was measured to leave the ankle's attained I 15 % off.)
  const auto spec = paper("high", {"/controller/robust/epsilon=10", "/duration_s=3"});
  const sim::RunResult r = sim::simulate(spec.experiment);
  REQUIRE(r.ok);
  REQUIRE(r.impedance.size() == 2);
  for (const auto& f : r.impedance) {
    INFO(f.joint << " attained I " << f.attained[0] << " b " << f.attained[1] << " k "
                 << f.attained[2]);
    REQUIRE(f.identifiable);
    // Measured: I 3.9e-4, b 8e-5, k 1.5e-5. A gain slip the size of K_d's A·I term (0.36 % of
    // the ankle's b) or K_f = 1.01 would fail.
    CHECK(f.relative_error[0] < 4e-3);
    CHECK(f.relative_error[1] < 1e-3);
    CHECK(f.relative_error[2] < 1e-3);
  }
}

TEST_CASE("V under the sampled switching law vanishes with the hold time", "[sim][slow]") {
  // (V̇ ≤ 0 itself, at states, is the test of V's rate above.) The switching law sampled and held
  // (the exact law stalls any error-controlled solver); the plant's ‖Θ − Θ₀‖ = 0.1‖Θ₀‖ = ρ. V
  // starts at 0 on the reference and, were δΘ exact, would stay there: what it gains is the hold's
  // error, which vanishes with the hold time.
  auto vmax = [&](const char* hold) {
    const auto spec = paper(
        "low", {"/controller/robust/law=\"switching\"", "/duration_s=0.01", "/output/rate_hz=20000",
                std::string("/controller/robust/switching_hold_s=") + hold});
    REQUIRE(spec.plant.relative_norm <= 0.1 + 1e-12);
    const sim::RunResult r = sim::simulate(spec.experiment);
    REQUIRE(r.ok);
    return r.lyapunov_max;
  };
  const double v_fine = vmax("1e-6"), v_coarse = vmax("4e-6");
  INFO("V max: hold 1e-6 s " << v_fine << ", hold 4e-6 s " << v_coarse);
  CHECK(v_fine < 1e-5);  // the deadzone law's V: 1.5e-5 in this window, 9e-4 over 5 s
  CHECK(v_fine < 0.5 * v_coarse);
}

TEST_CASE("halving the tolerances changes the summary metrics by well under 1 %", "[sim][slow]") {
  const auto a = sim::simulate(paper("low", {"/duration_s=2.5"}).experiment);
  const auto b = sim::simulate(
      paper("low", {"/duration_s=2.5", "/integrator/rtol=5e-7", "/integrator/atol=5e-9"})
          .experiment);
  REQUIRE(a.ok);
  REQUIRE(b.ok);
  auto rel = [](double x, double y) { return std::abs(x - y) / std::max(std::abs(x), 1e-300); };
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    if (!a.joints[j].impedance_controlled) continue;  // MC errors sit at the tolerance floor
    INFO(a.joints[j].name);
    CHECK(rel(a.joints[j].peak_square_error, b.joints[j].peak_square_error) < 0.01);
    CHECK(rel(a.joints[j].max_abs_torque, b.joints[j].max_abs_torque) < 0.01);
  }
  for (std::size_t c = 0; c < a.contacts.size(); ++c)
    CHECK(rel(a.contacts[c].peak_normal_force_N, b.contacts[c].peak_normal_force_N) < 0.01);
  CHECK(rel(a.energy_consumed_J, b.energy_consumed_J) < 0.01);
}

TEST_CASE("the same spec and seed give byte-identical summaries", "[sim]") {
  const auto spec = paper("low", {"/duration_s=1"});
  const std::string s1 = io::dump_json(io::summary_json(spec, sim::simulate(spec.experiment)));
  const auto spec2 = paper("low", {"/duration_s=1"});
  const std::string s2 = io::dump_json(io::summary_json(spec2, sim::simulate(spec2.experiment)));
  CHECK(s1 == s2);
}

TEST_CASE("every Newton-matrix setup of the closed loop eliminates its q rows", "[sim]") {
  // simulate declares ẋ_q = q̇ (OdeSystem::kinematic_rows); the setups find the pattern under
  // either Jacobian, contact on and off the belt included.
  for (const char* jacobian : {"analytic", "difference_quotient"}) {
    INFO(jacobian);
    const auto spec =
        paper("low", {"/duration_s=1.3", std::string("/integrator/newton_jacobian=") + jacobian});
    const sim::RunResult r = sim::simulate(spec.experiment);
    REQUIRE(r.ok);
    CHECK(r.solver.linear_setups > 100);
    CHECK(r.solver.linear_setups_eliminated == r.solver.linear_setups);
  }
}

TEST_CASE("the output rate chooses where the trajectory is read, never the trajectory", "[sim]") {
  // Outputs are read from the solver's interpolating polynomial between its steps, with no
  // solver call of their own: at 1 kHz and at 250 Hz the solver takes the same steps, and the
  // samples both rates share are the same bits.
  const auto fine = paper("low", {"/duration_s=1", "/output/rate_hz=1000"});
  const auto coarse = paper("low", {"/duration_s=1", "/output/rate_hz=250"});
  RowCollector a, b;
  const sim::RunResult ra = sim::simulate(fine.experiment, &a);
  const sim::RunResult rb = sim::simulate(coarse.experiment, &b);
  REQUIRE(ra.ok);
  REQUIRE(rb.ok);
  CHECK(ra.solver.steps == rb.solver.steps);
  CHECK(ra.solver.rhs_evals == rb.solver.rhs_evals);
  CHECK(ra.solver.root_evals == rb.solver.root_evals);
  REQUIRE(a.rows.size() == 1001);
  REQUIRE(b.rows.size() == 251);
  int differing = 0;
  for (std::size_t i = 0; i < b.rows.size(); ++i) differing += a.rows[4 * i] != b.rows[i];
  CHECK(differing == 0);
}

TEST_CASE("samples a step passes on its way to a stop are all recorded", "[sim]") {
  // A gait-phase schedule stops the solver at every phase switch and blend end. A step can pass
  // samples and end at such a stop (at 1 kHz nearly every one does): those samples must come
  // from that step, not be lost.
  const std::vector<std::string> schedule{
      "/duration_s=1.2",
      "/controller/schedule={\"blend_s\": 0.02, \"impedance\": {\"ankle\": {\"stance\": {\"k\": "
      "600}, \"pre_swing\": {\"k\": 300}}}}",
      "/controller/schedule/phases/source=\"gait_fraction\""};
  auto with_rate = [&](const char* rate) {
    auto sets = schedule;
    sets.push_back(std::string("/output/rate_hz=") + rate);
    return paper("low", sets);
  };
  const auto coarse = with_rate("10"), fine = with_rate("1000");
  RowCollector a, b;
  const sim::RunResult ra = sim::simulate(fine.experiment, &a);
  const sim::RunResult rb = sim::simulate(coarse.experiment, &b);
  INFO(rb.reason);
  REQUIRE(ra.ok);
  REQUIRE(rb.ok);
  REQUIRE(b.rows.size() == 13);
  CHECK(rb.phase_changes > 0);
  const int n = coarse.experiment.dof();
  for (std::size_t i = 0; i < b.rows.size(); ++i) {
    const auto &x_coarse = b.rows[i], &x_fine = a.rows[100 * i];
    REQUIRE(x_fine.size() == x_coarse.size());
    CHECK(x_coarse[0] == Approx(x_fine[0]).epsilon(1e-12));  // k·(1/10) vs 100k·(1/1000)
    for (double value : x_coarse) CHECK(std::isfinite(value));
    // The same trajectory, up to the integration error: a stop that meets a sample at one
    // rate only is snapped to it, and the steps after it differ. At rtol 1e-6 each run is
    // within 0.4–1.5e-5·(1 + |x|) of an rtol-1e-10 one over these 1.2 s (measured with either
    // Newton Jacobian and nonlinear convergence coefficients 0.02–0.1), so two runs differ by
    // up to 3e-5; the analytic Jacobian's pair differs by 2.6e-5. A sample read at the wrong
    // time would be off by q̇·(1 ms) ~ 1e-3.
    for (int j = 0; j < n; ++j)
      for (int c : {1 + 6 * j, 2 + 6 * j}) {  // q_j, q̇_j
        INFO("sample " << i << " column " << c);
        CHECK(std::abs(x_coarse[c] - x_fine[c]) <= 5e-5 * (1 + std::abs(x_fine[c])));
      }
  }
}

TEST_CASE("a restartable solver failure restarts from the accepted state, at most 5 times",
          "[sim][slow]") {
  // The failure that made the rule: campaign sample 973, on one build's step sequence, failed
  // CVODE's error test 7 times on a smooth stretch (h from 3.2 ms to 3.3e-8 s) while the same
  // plant passed on another step sequence. Such a plant is an accident of the last bits, so
  // the failure is provoked here by allowing fewer error-test failures per step.
  auto rel = [](double x, double y) { return std::abs(x - y) / std::max(std::abs(x), 1e-300); };
  auto run = [](double duration, int max_error_test_failures) {
    auto spec = paper("low", {"/duration_s=" + std::to_string(duration)});
    spec.experiment.ode.max_error_test_failures = max_error_test_failures;
    return sim::simulate(spec.experiment);
  };
  // One failure allowed: the run meets failures early and often, restarts at most 5 times,
  // then fails, and says after how many restarts.
  const sim::RunResult strict = run(0.5, 1);
  CHECK_FALSE(strict.ok);
  CHECK(strict.solver.restarts >= 1);
  CHECK(strict.solver.restarts <= 5);
  CHECK_THAT(strict.reason, Catch::Contains("CV_ERR_FAILURE") &&
                                Catch::Contains("after " + std::to_string(strict.solver.restarts) +
                                                " restart(s) of the solver"));
  // Two to four allowed: the runs that complete after restarts give the unrestricted run's
  // results to the solver tolerance (9 settings, so that on a new step sequence some are still
  // likely to complete).
  int completed_after_restart = 0;
  for (double duration : {0.5, 1.0, 2.0}) {
    const sim::RunResult reference = run(duration, 0);
    REQUIRE(reference.ok);
    for (int max_failures : {2, 3, 4}) {
      const sim::RunResult r = run(duration, max_failures);
      INFO("duration " << duration << " s, at most " << max_failures << ": " << r.reason);
      CHECK(r.solver.restarts <= 5);
      if (!r.ok) {
        CHECK_THAT(r.reason, Catch::Contains("after " + std::to_string(r.solver.restarts) +
                                             " restart(s) of the solver"));
        continue;
      }
      CHECK(r.end_time_s == duration);
      if (r.solver.restarts > 0) ++completed_after_restart;
      for (std::size_t k = 0; k < r.contacts.size(); ++k)
        CHECK(rel(r.contacts[k].peak_normal_force_N, reference.contacts[k].peak_normal_force_N) <
              1e-3);
      for (std::size_t j = 0; j < r.joints.size(); ++j)
        CHECK(rel(r.joints[j].max_abs_torque, reference.joints[j].max_abs_torque) < 1e-3);
    }
  }
  CHECK(completed_after_restart >= 1);
}

TEST_CASE("an unstable target impedance ends with a failed status and a reason", "[sim]") {
  const auto spec = paper("low", {"/controller/impedance/ankle/k=-20000", "/duration_s=5"});
  const sim::RunResult r = sim::simulate(spec.experiment);
  CHECK_FALSE(r.ok);
  CHECK(r.status == "failed");
  CHECK_FALSE(r.reason.empty());
  CHECK(r.end_time_s < 5.0);
}

TEST_CASE("the paper's trend: stiffer impedance, smaller ankle error, larger toe force",
          "[sim][slow]") {
  const auto low = sim::simulate(paper("low", {"/duration_s=2.5"}).experiment);
  const auto high = sim::simulate(paper("high", {"/duration_s=2.5"}).experiment);
  REQUIRE(low.ok);
  REQUIRE(high.ok);
  auto joint = [](const sim::RunResult& r, const std::string& n) {
    for (const auto& j : r.joints)
      if (j.name == n) return j;
    FAIL("no joint " << n);
    return sim::JointMetrics{};
  };
  auto point = [](const sim::RunResult& r, const std::string& n) {
    for (const auto& c : r.contacts)
      if (c.name == n) return c;
    FAIL("no point " << n);
    return sim::ContactMetrics{};
  };
  CHECK(joint(high, "ankle").peak_square_error < 0.5 * joint(low, "ankle").peak_square_error);
  CHECK(point(high, "toe").peak_normal_force_N > 1.5 * point(low, "toe").peak_normal_force_N);
  for (const char* mc : {"hip", "thigh"}) {
    CHECK(joint(low, mc).peak_square_error < 1e-7);
    CHECK(joint(high, mc).peak_square_error < 1e-7);
  }
  // One heel and one toe touchdown per stride (T = 1.1 s): no bouncing.
  CHECK(point(low, "toe").touchdowns <= 3);
  CHECK(point(low, "heel").touchdowns <= 3);
}

TEST_CASE("any joint split works on other robots: all-MC and all-IC", "[sim]") {
  const auto path = test::source_path("experiments/planar_2link_sinusoid.json");
  const auto mc = spec::load_experiment(path, {"/output/timeseries=false"});
  const auto ic =
      spec::load_experiment(path, {"/output/timeseries=false",
                                   "/controller/impedance_controlled=[\"shoulder\",\"elbow\"]",
                                   "/controller/"
                                   "impedance={\"shoulder\":{\"I\":0.5,\"b\":10,\"k\":40},"
                                   "\"elbow\":{\"I\":0.2,\"b\":5,\"k\":20}}"});
  for (const auto* s : {&mc, &ic}) {
    const sim::RunResult r = sim::simulate(s->experiment);
    REQUIRE(r.ok);
    for (const auto& j : r.joints) CHECK(j.peak_square_error < 1e-4);
  }
  // The spatial 3-DOF arm (full inertia tensors, Coulomb friction) under the same controller.
  nlohmann::json doc = nlohmann::json::parse(test::read_all_text(path));
  doc["model"] = "models/spatial_3dof.json";
  doc["reference"]["joints"] = {
      {"waist", {{"kind", "sinusoid"}, {"amplitude", 0.6}, {"frequency_hz", 0.3}}},
      {"shoulder",
       {{"kind", "sinusoid"}, {"mean", -0.4}, {"amplitude", 0.3}, {"frequency_hz", 0.5}}},
      {"elbow", {{"kind", "constant"}, {"value", 0.8}}}};
  doc["controller"]["K"] = {{"waist", 60}, {"shoulder", 80}, {"elbow", 40}};
  doc["controller"]["Lambda"] = {{"waist", 20}, {"shoulder", 20}, {"elbow", 20}};
  doc["controller"]["impedance_controlled"] = {"elbow"};
  doc["controller"]["impedance"] = {{"elbow", {{"I", 0.3}, {"b", 8}, {"k", 30}}}};
  doc["output"]["timeseries"] = false;
  doc["checks"] = nlohmann::json::array();
  const auto arm = spec::build_experiment(doc, "spatial", path.parent_path());
  const sim::RunResult r = sim::simulate(arm.experiment);
  REQUIRE(r.ok);
  for (const auto& j : r.joints) CHECK(j.peak_square_error < 1e-3);
}

TEST_CASE("a run whose energy leaves its bound fails with when and how much", "[sim]") {
  const auto spec = paper("low", {"/duration_s=0.5", "/integrator/max_kinetic_energy_J=1"});
  const sim::RunResult r = sim::simulate(spec.experiment);
  CHECK_FALSE(r.ok);
  CHECK(r.failure == "diverged");
  CHECK_THAT(r.reason, Catch::Contains("kinetic energy") && Catch::Contains("at t = "));
  // Within the default bound the same run is healthy and reports its peak kinetic energy.
  const auto healthy = paper("low", {"/duration_s=0.5"});
  const sim::RunResult ok = sim::simulate(healthy.experiment);
  REQUIRE(ok.ok);
  CHECK(ok.max_kinetic_energy_J > 1);
  CHECK(ok.max_kinetic_energy_J < 1e3);
}

TEST_CASE("a plant whose mass matrix loses definiteness fails as such, with the time", "[sim]") {
  // No loader accepts such a plant; built by hand to check the guard: a negative inertia of
  // the foot about its joint axis makes M(q) indefinite.
  auto spec = paper("low", {"/duration_s=0.2"});
  sim::Experiment& e = spec.experiment;
  const auto& names = e.params.layout.names;
  const auto it = std::find(names.begin(), names.end(), "ankle.Izz");
  REQUIRE(it != names.end());
  e.plant.pi[it - names.begin()] = -5.0;
  const sim::RunResult r = sim::simulate(e);
  CHECK_FALSE(r.ok);
  CHECK(r.failure == "mass_matrix_indefinite");
  CHECK_THAT(r.reason, Catch::Contains("not positive definite at t = "));
}

TEST_CASE("the energy and peak metrics are those of the time series", "[sim]") {
  // Recomputed from the written columns alone: per joint ∫max(0, ±u q̇) by the trapezoidal rule
  // over the output samples, the run's as the sums of the joints', the peak of the signed
  // Σ u q̇, max |u| and the peak normal forces.
  const auto spec = paper("low", {"/duration_s=0.6"});  // the sink gets the rows regardless
  const sim::Experiment& e = spec.experiment;
  RowCollector sink;
  const sim::RunResult r = sim::simulate(e, &sink);
  REQUIRE(r.ok);
  const auto columns = sim::timeseries_columns(e);
  auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    REQUIRE(it != columns.end());
    return static_cast<std::size_t>(it - columns.begin());
  };
  const int n = e.dof();
  REQUIRE(sink.rows.size() > 500);
  double consumed = 0, regenerated = 0, peak_power = -INFINITY;
  for (int j = 0; j < n; ++j) {
    const std::string& name = e.model.joints[j].name;
    const std::size_t u = column("u_" + name), qd = column("dq_" + name);
    double plus = 0, minus = 0, max_u = 0;
    for (std::size_t k = 0; k < sink.rows.size(); ++k) {
      const auto& row = sink.rows[k];
      max_u = std::max(max_u, std::abs(row[u]));
      if (k == 0) continue;
      const auto& prev = sink.rows[k - 1];
      const double p = row[u] * row[qd], p_prev = prev[u] * prev[qd], dt = row[0] - prev[0];
      plus += 0.5 * dt * (std::max(0.0, p) + std::max(0.0, p_prev));
      minus += 0.5 * dt * (std::max(0.0, -p) + std::max(0.0, -p_prev));
    }
    INFO(name << ": consumed " << plus << " J, regenerated " << minus << " J, max |u| " << max_u);
    CHECK(r.joints[j].energy_consumed_J == Approx(plus).epsilon(1e-12).margin(1e-12));
    CHECK(r.joints[j].energy_regenerated_J == Approx(minus).epsilon(1e-12).margin(1e-12));
    CHECK(r.joints[j].max_abs_torque == max_u);
    consumed += plus, regenerated += minus;
  }
  const std::size_t power = column("power_W");
  for (const auto& row : sink.rows) {
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      const std::string& name = e.model.joints[j].name;
      sum += row[column("u_" + name)] * row[column("dq_" + name)];
    }
    CHECK(row[power] == Approx(sum).epsilon(1e-12).margin(1e-12));
    peak_power = std::max(peak_power, sum);
  }
  CHECK(consumed > 1e-3);  // the window has work both ways: the comparison is not of zeros
  CHECK(regenerated > 1e-3);
  CHECK(r.energy_consumed_J == Approx(consumed).epsilon(1e-12));
  CHECK(r.energy_regenerated_J == Approx(regenerated).epsilon(1e-12));
  CHECK(r.peak_power_W == Approx(peak_power).epsilon(1e-12));
  for (std::size_t p = 0; p < e.environment.points.size(); ++p) {
    const std::size_t fn = column("Fn_" + e.model.contact_points[e.environment.points[p]].name);
    double peak = 0;
    for (const auto& row : sink.rows) peak = std::max(peak, row[fn]);
    CHECK(peak > 0);  // the window has contact: not a comparison of zeros
    CHECK(r.contacts[p].peak_normal_force_N == peak);
  }
}

TEST_CASE("a switching-law spec sampled below its hold rate warns that its maxima alias", "[sim]") {
  auto aliasing_warned = [](std::vector<std::string> sets) {
    const auto spec = paper("low", std::move(sets));
    return std::any_of(spec.warnings.begin(), spec.warnings.end(), [](const std::string& w) {
      return w.find("can miss that chattering") != std::string::npos;
    });
  };
  const std::string switching = "/controller/robust/law=\"switching\"";
  CHECK(aliasing_warned({switching}));  // hold 1e-5 s, outputs every 1e-3 s
  CHECK(aliasing_warned({switching, "/controller/robust/switching_hold_s=0"}));
  CHECK_FALSE(aliasing_warned({switching, "/output/rate_hz=100000"}));  // one per hold
  CHECK_FALSE(aliasing_warned({}));                                     // the deadzone law
  CHECK_FALSE(aliasing_warned({switching, "/controller/robust/rho_relative=0"}));
  CHECK_FALSE(aliasing_warned({switching, "/controller/type=\"computed_torque\""}));  // no δΘ
  // A digital controller flips δΘ at its control steps instead of the holds.
  const std::string digital = "/controller/digital/enabled=true";
  CHECK(aliasing_warned({switching, digital, "/controller/digital/sample_rate_hz=20000"}));
  CHECK_FALSE(aliasing_warned({switching, digital, "/controller/digital/sample_rate_hz=1000"}));
  CHECK_FALSE(aliasing_warned({digital, "/controller/digital/sample_rate_hz=20000"}));
}
