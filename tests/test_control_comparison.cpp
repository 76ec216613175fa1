// The comparison controllers, the digital controller and the target offsets (issue 6).
#include <Eigen/Cholesky>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <span>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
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

// The two-link arm with its elbow impedance-controlled: slow enough for a sampled law (the
// prosthesis's paper gains need tens of kHz, docs/controllers.md).
spec::LoadedSpec planar_ic(std::vector<std::string> sets = {}) {
  sets.insert(
      sets.begin(),
      {"/output/timeseries=false", "/controller/impedance_controlled=[\"elbow\"]",
       "/controller/impedance={\"elbow\": {\"I\": 0.5, \"b\": 10, \"k\": 60}}", "/duration_s=2",
       "/controller/robust/epsilon=1000", "/integrator/rtol=1e-10", "/integrator/atol=1e-12"});
  return spec::load_experiment(test::source_path("experiments/planar_2link_sinusoid.json"), sets);
}

// Keeps every output row.
struct RecordingSink : sim::TimeseriesSink {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  void header(const std::vector<std::string>& c) override { columns = c; }
  void row(std::span<const double> v) override { rows.emplace_back(v.begin(), v.end()); }
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i);
    FAIL("no column " << name);
    return -1;
  }
};

void require_same_run(const sim::RunResult& a, const sim::RunResult& b) {
  REQUIRE(a.ok);
  REQUIRE(b.ok);
  CHECK(a.solver.steps == b.solver.steps);
  CHECK(a.solver.rhs_evals == b.solver.rhs_evals);
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    CHECK(a.joints[j].peak_square_error == b.joints[j].peak_square_error);
    CHECK(a.joints[j].max_abs_torque == b.joints[j].max_abs_torque);
    CHECK(a.joints[j].torque_total_variation == b.joints[j].torque_total_variation);
    CHECK(a.joints[j].energy_consumed_J == b.joints[j].energy_consumed_J);
  }
  for (std::size_t p = 0; p < a.contacts.size(); ++p)
    CHECK(a.contacts[p].peak_normal_force_N == b.contacts[p].peak_normal_force_N);
}

}  // namespace

TEST_CASE("with exact parameters and rho = 0 the robust and non-robust controllers coincide",
          "[control][sim]") {
  const std::vector<std::string> base{"/duration_s=1.5", "/plant={\"kind\": \"nominal\"}",
                                      "/controller/robust/rho_relative=0"};
  auto robust = base, plain = base;
  plain.push_back("/controller/type=\"passivity\"");
  const auto a = paper_low(robust), b = paper_low(plain);
  REQUIRE(a.experiment.controller.config.rho == 0);
  require_same_run(sim::simulate(a.experiment), sim::simulate(b.experiment));
  // With rho > 0 the robust term acts, so the comparison above can fail.
  const auto c = paper_low({"/duration_s=1.5", "/plant={\"kind\": \"nominal\"}"});
  CHECK(sim::simulate(c.experiment).joints[3].torque_total_variation !=
        sim::simulate(b.experiment).joints[3].torque_total_variation);
}

TEST_CASE("computed torque with exact parameters and no contact tracks to the tolerance floor",
          "[control][sim]") {
  const std::vector<std::string> sets{"/duration_s=2",
                                      "/plant={\"kind\": \"nominal\"}",
                                      "/environment={\"kind\": \"none\"}",
                                      "/reference/joints/hip/offset={\"offset\": 0}",
                                      "/integrator/rtol=1e-10",
                                      "/integrator/atol=1e-12",
                                      "/controller/type=\"computed_torque\""};
  const sim::RunResult ct = sim::simulate(paper_low(sets).experiment);
  REQUIRE(ct.ok);
  // q̃̈ + K_d q̃̇ + K_p q̃ = 0 from q̃(0) = 0: only the integration error is left.
  for (const auto& j : ct.joints) {
    INFO(j.name);
    CHECK(j.max_abs_error < 1e-6);
  }
  // The same task under PD + gravity leaves an error orders of magnitude larger.
  auto pd_sets = sets;
  pd_sets.back() = "/controller/type=\"pd_gravity\"";
  const sim::RunResult pd = sim::simulate(paper_low(pd_sets).experiment);
  REQUIRE(pd.ok);
  CHECK(pd.joints[2].max_abs_error > 100 * ct.joints[2].max_abs_error);
}

TEST_CASE("the comparison laws are their formulas at random states", "[control]") {
  const auto fsi =
      paper_low({"/plant={\"kind\": \"nominal\"}", "/controller/type=\"finite_state_impedance\"",
                 "/controller/impedance/knee/q0=0.2", "/controller/impedance/knee/f=3",
                 "/controller/impedance/ankle/q0=-0.1"});
  const auto pdg =
      paper_low({"/plant={\"kind\": \"nominal\"}", "/controller/type=\"pd_gravity\"",
                 "/controller/pd_gravity={\"K_p\": {\"hip\": 5000}, \"K_d\": {\"knee\": 7}}"});
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    for (const auto* spec : {&fsi, &pdg}) {
      const sim::Experiment& e = spec->experiment;
      const int n = e.dof();
      const auto state = test::random_state(e.model, rng);
      sim::ClosedLoopWorkspace ws(e);
      std::vector<double> x(e.n_states(), 0.0), xdot(e.n_states());
      for (int i = 0; i < n; ++i) x[i] = state.q[i], x[n + i] = state.qd[i];
      const double t = 0.37;
      sim::evaluate_closed_loop(e, ws, t, x.data(), xdot.data());
      VectorN q_d(n), qd_d(n), qdd_d(n), g(n);
      e.reference.evaluate(t, q_d, qd_d, qdd_d);
      model::update_kinematics(e.model, ws.model_ws, state.q);
      model::gravity_torque(e.model, e.params.layout, e.plant.pi, ws.model_ws, g);  // Θ = Θ₀
      const auto& cfg = e.controller.config;
      for (int j = 0; j < n; ++j) {
        const int c = e.controller.ic_slot[j];
        double expected =
            g[j] - cfg.pd_K_p[j] * (state.q[j] - q_d[j]) - cfg.pd_K_d[j] * (state.qd[j] - qd_d[j]);
        if (spec == &fsi && c >= 0) {
          // A fixed spring-damper about an absolute rest angle.
          const auto& tg = cfg.target[c];
          expected =
              -tg.stiffness * (state.q[j] - tg.equilibrium) - tg.damping * state.qd[j] + tg.force;
        }
        INFO("joint " << j);
        CHECK(ws.signals.u[j] == Approx(expected).epsilon(1e-12).margin(1e-9));
      }
      for (int c = 0; c < e.n_impedance(); ++c) CHECK(xdot[2 * n + c] == 0.0);  // no compensator
    }
  }
  CHECK(pdg.experiment.controller.config.pd_K_p[0] == 5000);
  CHECK(pdg.experiment.controller.config.pd_K_d[2] == 7);
  // Defaults: K Λ and K.
  CHECK(pdg.experiment.controller.config.pd_K_p[1] ==
        pdg.experiment.controller.config.K[1] * pdg.experiment.controller.config.Lambda[1]);
}

TEST_CASE("the finite-state controller with a single phase equals a fixed spring-damper",
          "[control][sim]") {
  const std::vector<std::string> base{
      "/duration_s=1.5", "/controller/type=\"finite_state_impedance\"",
      "/controller/impedance/knee={\"b\": 8, \"k\": 150, \"q0\": 0.3}",
      "/controller/impedance/ankle={\"b\": 4, \"k\": 300, \"q0\": -0.05}"};
  const auto fixed = paper_low(base);
  auto one_phase = base;
  one_phase.push_back(
      "/controller/schedule={\"phases\": {\"names\": [\"all\"], \"boundaries\": [0]}, "
      "\"impedance\": {\"knee\": {\"all\": {}}, \"ankle\": {\"all\": {}}}}");
  const auto scheduled = paper_low(one_phase);
  REQUIRE(scheduled.experiment.controller.schedule);
  REQUIRE(scheduled.experiment.controller.schedule->phases.size() == 1);
  require_same_run(sim::simulate(fixed.experiment), sim::simulate(scheduled.experiment));
}

TEST_CASE("the step budget is per stretch between stops, not per output sample",
          "[control][sim][digital]") {
  // 4 kHz control samples stop the solver 8,000 times in 2 s; at 1 Hz output 4,000 steps fall
  // between two output samples. A budget of 50 steps applies to each stretch between stops,
  // so the output rate cannot decide whether the run passes.
  for (const char* rate : {"1", "1000"}) {
    const sim::RunResult r = sim::simulate(
        planar_ic({"/controller/digital={\"enabled\": true, \"sample_rate_hz\": 4000}",
                   std::string("/output/rate_hz=") + rate, "/integrator/max_steps_per_output=50"})
            .experiment);
    INFO("output " << rate << " Hz: " << r.reason);
    CHECK(r.ok);
    CHECK(r.control_steps == 8000);
  }
  // Without the stops the same budget is too small for 1 s between samples.
  const sim::RunResult r = sim::simulate(
      planar_ic({"/output/rate_hz=1", "/integrator/max_steps_per_output=50"}).experiment);
  CHECK_FALSE(r.ok);
  CHECK(r.failure == "too_much_work");
}

TEST_CASE("the digital controller converges to the continuous one as the sample rate grows",
          "[control][sim][digital]") {
  RecordingSink continuous;
  REQUIRE(sim::simulate(planar_ic().experiment, &continuous).ok);
  const int iq = continuous.column("q_elbow"), iu = continuous.column("u_elbow");
  std::vector<double> deviation;
  for (double rate : {250.0, 1000.0, 4000.0}) {
    RecordingSink digital;
    const sim::RunResult r =
        sim::simulate(planar_ic({"/controller/digital={\"enabled\": true, \"sample_rate_hz\": " +
                                 std::to_string(rate) + "}"})
                          .experiment,
                      &digital);
    REQUIRE(r.ok);
    CHECK(r.control_steps == std::lround(rate * 2.0));  // t_k = k T < 2 s
    REQUIRE(digital.rows.size() == continuous.rows.size());
    double worst = 0;
    for (std::size_t k = 0; k < digital.rows.size(); ++k)
      worst = std::max(worst, std::abs(digital.rows[k][iq] - continuous.rows[k][iq]));
    deviation.push_back(worst);
    INFO("rate " << rate << " Hz: max |dq_elbow| = " << worst);
    CHECK(std::isfinite(digital.rows.back()[iu]));
  }
  // Zero-order hold is first order in the period: 4x the rate, about 1/4 the deviation.
  CHECK(deviation[1] < 0.4 * deviation[0]);
  CHECK(deviation[2] < 0.4 * deviation[1]);
  CHECK(deviation[2] < 1e-4);
}

TEST_CASE("torque limits are never exceeded, continuous or sampled", "[control][sim][digital]") {
  for (bool digital : {false, true}) {
    // The prosthesis continuous, the arm sampled at 1 kHz.
    const auto spec = digital
                          ? planar_ic({"/controller/torque_limits={\"shoulder\": 20, \"elbow\": 8}",
                                       "/controller/digital/enabled=true"})
                          : paper_low({"/duration_s=1.5",
                                       "/controller/torque_limits={\"hip\": 400, "
                                       "\"thigh\": 120, \"knee\": 60, \"ankle\": 90}"});
    RecordingSink sink;
    const sim::RunResult r = sim::simulate(spec.experiment, &sink);
    INFO("digital " << digital);
    REQUIRE(r.ok);
    const auto& limit = spec.experiment.controller.config.torque_limit;
    bool binds = false;
    for (int j = 0; j < spec.experiment.dof(); ++j) {
      const int col = sink.column("u_" + spec.experiment.model.joints[j].name);
      for (const auto& row : sink.rows) CHECK(std::abs(row[col]) <= limit[j]);
      CHECK(r.joints[j].max_abs_torque <= limit[j]);
      binds = binds || r.joints[j].saturation_fraction > 0;
    }
    // The limits bind, so the test can fail.
    CHECK(binds);
  }
  // The plant is driven by the clamped torque: q̈ = M⁻¹(u_clamped − T_e − C q̇ − g − R).
  const auto spec = paper_low({"/controller/torque_limits={\"knee\": 5, \"ankle\": 5}"});
  const sim::Experiment& e = spec.experiment;
  sim::ClosedLoopWorkspace ws(e);
  std::vector<double> x(e.n_states()), xdot(e.n_states());
  sim::initial_state(e, x.data());
  for (int i = 0; i < e.dof(); ++i) x[i] += 0.05;  // off the reference: a large command
  sim::evaluate_closed_loop(e, ws, 0.3, x.data(), xdot.data());
  REQUIRE(std::abs(ws.signals.u_command[2]) > 5);
  CHECK(std::abs(ws.signals.u[2]) == 5);
  VectorN bias(e.dof());
  model::bias_torque(e.model, e.params.layout, e.plant.pi, ws.model_ws, ws.qd, bias);
  const VectorN qdd = ws.model_ws.M.llt().solve(ws.signals.u - ws.T_e - bias);
  for (int j = 0; j < e.dof(); ++j) CHECK(xdot[e.dof() + j] == Approx(qdd[j]).epsilon(1e-10));
}

TEST_CASE("a sampled law with a gait-fraction schedule takes every control step",
          "[control][sim][digital]") {
  // A stride and rate whose schedule breakpoints fall within rounding of output samples.
  const auto spec =
      planar_ic({"/duration_s=5", "/reference/stride_period_s=1.2",
                 "/controller/digital={\"enabled\": true, \"sample_rate_hz\": 3000}",
                 "/controller/schedule={\"phases\": {\"names\": [\"a\", \"b\", \"c\", \"d\"], "
                 "\"boundaries\": [0, 0.1, 0.5, 0.61]}, \"impedance\": {\"elbow\": "
                 "{\"b\": {\"k\": 90}, \"d\": {\"b\": 5}}}}"});
  const sim::RunResult r = sim::simulate(spec.experiment);
  INFO(r.reason);
  REQUIRE(r.ok);
  CHECK(r.control_steps == 15000);
}

TEST_CASE("measurement noise is reproducible by seed", "[control][sim][digital]") {
  auto noisy = [](int seed) {
    return planar_ic(
        {"/controller/digital={\"enabled\": true, \"velocity\": "
         "\"backward_difference\", \"velocity_filter_hz\": 100, \"noise\": "
         "{\"position_std\": 1e-4, \"force_std\": 0.5, \"seed\": " +
         std::to_string(seed) + "}}"});
  };
  const sim::RunResult a = sim::simulate(noisy(7).experiment);
  const sim::RunResult b = sim::simulate(noisy(7).experiment);
  const sim::RunResult c = sim::simulate(noisy(8).experiment);
  require_same_run(a, b);
  CHECK(a.joints[1].torque_total_variation != c.joints[1].torque_total_variation);
  // Noise shows in the control signal: more variation than without it.
  const sim::RunResult quiet =
      sim::simulate(planar_ic({"/controller/digital/enabled=true"}).experiment);
  CHECK(a.joints[1].torque_total_variation > quiet.joints[1].torque_total_variation);
}

TEST_CASE("a target with a rest offset and a bias force is attained as specified",
          "[control][sim]") {
  // I q̃̈ + b q̃̇ + k (q̃ − q₀) = f − T_I: the fit (which knows w = f + k q₀) recovers I, b, k,
  // and the compensator is driven by T_I − w.
  const auto spec =
      paper_low({"/controller/impedance/knee/q0=0.02", "/controller/impedance/knee/f=-5",
                 "/plant={\"kind\": \"nominal\"}"});
  const sim::Experiment& e = spec.experiment;
  CHECK(e.controller.gains.offset[0] == Approx(-5 + 1000 * 0.02));
  // On the reference with z = 0, the compensator's rate is K_f (T_I − w).
  sim::ClosedLoopWorkspace ws(e);
  std::vector<double> x(e.n_states()), xdot(e.n_states());
  sim::initial_state(e, x.data());
  sim::evaluate_closed_loop(e, ws, 0.0, x.data(), xdot.data());
  const int knee = 2, n = e.dof();
  CHECK(xdot[2 * n] == Approx(ws.T_e[knee] - 15.0).epsilon(1e-14));
  const sim::RunResult r = sim::simulate(e);
  REQUIRE(r.ok);
  const auto& fit = r.impedance[0];
  REQUIRE(fit.joint == "knee");
  REQUIRE(fit.identifiable);
  // Measured: I 7.5e-5, b 1.1e-6, k 1.9e-6 (the nominal plant).
  CHECK(fit.relative_error[0] < 1e-3);  // I
  CHECK(fit.relative_error[1] < 1e-4);  // b
  CHECK(fit.relative_error[2] < 1e-4);  // k
  // The offsets move the knee: its error differs from the run without them.
  const sim::RunResult p = sim::simulate(paper_low({"/plant={\"kind\": \"nominal\"}"}).experiment);
  CHECK(std::abs(p.joints[knee].rms_error - r.joints[knee].rms_error) > 1e-3);
}

TEST_CASE("controller user errors name the field", "[control][spec]") {
  auto error_of = [](std::vector<std::string> sets) {
    return test::user_error_of([&] { paper_low(std::move(sets)); });
  };
  CHECK(error_of({"/controller/impedance/knee={\"b\": 1, \"k\": 2}"}).pointer() ==
        "/controller/impedance/knee");
  CHECK(error_of({"/controller/torque_limits/knee=0"}).pointer() ==
        "/controller/torque_limits/knee");
  CHECK(error_of({"/controller/pd_gravity={\"K_p\": {\"kne\": 1}}"}).pointer() ==
        "/controller/pd_gravity/K_p/kne");
  CHECK(error_of({"/controller/type=\"lqr\""}).pointer() == "/controller/type");
  CHECK(error_of({"/controller/digital={\"enabled\": true, \"velocity\": \"backward_difference\", "
                  "\"velocity_filter_hz\": 600}"})
            .pointer() == "/controller/digital/velocity_filter_hz");
  // A passivity law needs I: a schedule that leaves it out for a phase is an error there.
  CHECK(error_of({"/controller/impedance/knee={\"b\": 1, \"k\": 2}",
                  "/controller/schedule={\"impedance\": {\"knee\": {\"stance\": {\"I\": 0.2}}}}"})
            .pointer() == "/controller/schedule/impedance/knee/loading_response");
  CHECK_NOTHROW(paper_low(
      {"/controller/impedance/knee={\"b\": 1, \"k\": 2}",
       "/controller/schedule={\"impedance\": {\"knee\": {\"loading_response\": {\"I\": 0.2}, "
       "\"stance\": {\"I\": 0.2}, \"pre_swing\": {\"I\": 0.3}, \"swing\": {\"I\": 0.1}}}}"}));
  // The finite-state law needs no inertia.
  CHECK_NOTHROW(paper_low({"/controller/type=\"finite_state_impedance\"",
                           "/controller/impedance/knee={\"b\": 1, \"k\": 2}"}));
}
