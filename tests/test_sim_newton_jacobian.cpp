// The analytic Newton-matrix Jacobian (sim/newton_jacobian.hpp) against central differences of
// the closed loop: the rows it keeps exactly, the stiff terms it keeps to the dropped ones' size,
// and runs that reach the same solution as with CVODE's difference quotient.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "campaign/sample_draw.hpp"
#include "contact/belt.hpp"
#include "model/kinematics.hpp"
#include "sim/digital_controller.hpp"
#include "sim/newton_jacobian.hpp"
#include "sim/ode_integrator.hpp"
#include "sim/simulate.hpp"
#include "sim_support.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/experiment_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

namespace {
using test::paper;

using Dense = Eigen::MatrixXd;

// A digital controller's u and δΘ are held from its last sample: take one at (t, x) (on a copy
// of x, whose z the step would advance), as the driver does.
void hold_control(const sim::Experiment& e, sim::ClosedLoopWorkspace& ws, double t,
                  std::vector<double> x) {
  if (e.digital.enabled) sim::digital_control_step(e, ws, t, x.data());
}

// ∂ẋ/∂x by central differences of closed_loop_rhs, h_k = step·max(1, |x_k|).
Dense central_difference_jacobian(const sim::Experiment& e, double t, const std::vector<double>& x,
                                  double step = 1e-6) {
  const int N = e.n_states();
  sim::ClosedLoopWorkspace ws(e);
  sim::ClosedLoopContext ctx{&e, &ws};
  hold_control(e, ws, t, x);
  Dense J(N, N);
  std::vector<double> xp = x, xm = x, fp(N), fm(N);
  for (int k = 0; k < N; ++k) {
    const double h = step * std::max(1.0, std::abs(x[k]));
    xp = x, xm = x;
    xp[k] += h, xm[k] -= h;
    REQUIRE(sim::closed_loop_rhs(t, xp.data(), fp.data(), &ctx) == 0);
    REQUIRE(sim::closed_loop_rhs(t, xm.data(), fm.data(), &ctx) == 0);
    for (int i = 0; i < N; ++i) J(i, k) = (fp[i] - fm[i]) / (2 * h);
  }
  return J;
}

Dense analytic_jacobian(const sim::Experiment& e, double t, const std::vector<double>& x) {
  const int N = e.n_states();
  sim::ClosedLoopWorkspace ws(e);
  hold_control(e, ws, t, x);
  Dense J(N, N);
  REQUIRE(sim::newton_jacobian(e, ws, t, x.data(), J.data()) == 0);
  return J;
}

// States along the first 0.7 s of a run (swing, touchdown, stance), at `count` instants.
std::vector<std::pair<double, std::vector<double>>> states_along(const sim::Experiment& e,
                                                                 int count) {
  test::BareClosedLoop loop(e);
  loop.start();
  const sim::OdeIntegrator& integrator = loop.integrator;
  std::vector<std::pair<double, std::vector<double>>> out;
  for (int i = 1; i <= count; ++i) {
    const double t = 0.7 * i / count;
    REQUIRE(loop.integrator.advance(t).status == sim::AdvanceStatus::Reached);
    out.emplace_back(
        t, std::vector<double>(integrator.state(), integrator.state() + integrator.n_states()));
  }
  return out;
}
}  // namespace

TEST_CASE("the Newton Jacobian keeps q's rows and the compensator's rows exact", "[sim]") {
  const auto spec = paper("low");
  const sim::Experiment& e = spec.experiment;
  const int n = e.dof(), m = e.n_impedance();
  for (const auto& [t, x] : states_along(e, 7)) {
    const Dense J = analytic_jacobian(e, t, x), D = central_difference_jacobian(e, t, x);
    INFO("t = " << t);
    // dq/dt = q̇.
    CHECK((J.topRows(n) - D.topRows(n)).norm() < 1e-6);
    // ż = A z + K_p q̃ + K_d q̃̇ + K_f T_I is kept whole, the contact's part by differences.
    const double scale = D.bottomRows(m).norm();
    INFO("compensator rows: " << (J.bottomRows(m) - D.bottomRows(m)).norm() << " of " << scale);
    CHECK((J.bottomRows(m) - D.bottomRows(m)).norm() < 1e-5 * scale);
  }
}

namespace {
// The q̈ rows' relative error (Frobenius) at every state along the first 0.7 s.
// The states come from the continuous law's run of the same spec (a digital controller's run
// needs the driver's sampling).
// With `absolute`, the largest ‖J − D‖ instead [1/s²]. `states_from` (default: e) runs them.
double worst_acceleration_rows_error(const sim::Experiment& e, double step = 1e-6,
                                     bool absolute = false,
                                     const sim::Experiment* states_from = nullptr) {
  const int n = e.dof();
  double worst = 0;
  sim::Experiment continuous = states_from ? *states_from : e;
  continuous.digital.enabled = false;
  for (const auto& [t, x] : states_along(continuous, 7)) {
    const Dense J = analytic_jacobian(e, t, x), D = central_difference_jacobian(e, t, x, step);
    const Dense Ja = J.middleRows(n, n), Da = D.middleRows(n, n);
    worst = std::max(worst, (Ja - Da).norm() / (absolute ? 1.0 : Da.norm()));
  }
  return worst;
}
}  // namespace

TEST_CASE("the Newton Jacobian's compensator rows follow a blended schedule", "[sim]") {
  // Eq. 3's gains of the target in force, mid-blend included: the paper's low case with the
  // ankle's stiffness and inertia scheduled over the gait phases and blended over 0.05 s.
  const auto spec = paper("low", {"/controller/schedule={\"blend_s\": 0.05, \"impedance\": "
                                  "{\"ankle\": {\"stance\": {\"k\": 600}, \"pre_swing\": "
                                  "{\"k\": 300, \"I\": 0.3}}}}",
                                  "/controller/schedule/phases/source=\"gait_fraction\""});
  const sim::Experiment& e = spec.experiment;
  const int n = e.dof(), m = e.n_impedance();
  for (const auto& [t, x] : states_along(e, 7)) {
    const Dense J = analytic_jacobian(e, t, x), D = central_difference_jacobian(e, t, x);
    INFO("t = " << t);
    CHECK((J.bottomRows(m) - D.bottomRows(m)).norm() < 1e-5 * D.bottomRows(m).norm());
    const Dense Ja = J.middleRows(n, n), Da = D.middleRows(n, n);
    CHECK((Ja - Da).norm() < 2e-3 * Da.norm());
  }
}

TEST_CASE("the Newton Jacobian's acceleration rows match the loop's to the dropped terms",
          "[sim]") {
  // The dropped terms (∂M, ∂C, ∂g times accelerations and velocities, ∂Y times δΘ, w's terms
  // in q and v) are small against the gains, the robust term and the belt, in stance and swing.
  struct Case {
    std::vector<std::string> sets;
    double bound;
  };
  const std::vector<Case> cases{
      {{"/controller/type=\"robust_passivity\""}, 2e-3},
      {{"/controller/type=\"passivity\""}, 1e-3},
      {{"/controller/type=\"computed_torque\""}, 1e-3},
      {{"/controller/type=\"pd_gravity\""}, 1e-4},
      {{"/controller/type=\"finite_state_impedance\""}, 5e-3},
      {{"/controller/torque_limits={\"hip\": 420, \"thigh\": 130}"}, 1e-2},
      {{"/reference/joints/hip/offset={\"preload_m\": 0.06}"}, 2e-3},  // deeper in the belt
  };
  for (const auto& c : cases) {
    const auto spec = paper("low", c.sets);
    INFO(c.sets.front());
    CHECK(worst_acceleration_rows_error(spec.experiment) < c.bound);
  }
  SECTION("the +T_I feed-through") {
    // Only the IC rows feed T_e through. Its own run chatters (docs/controllers.md), so the
    // states are the default run's. Feeding it through every row instead is 1e-2 off.
    const auto full = paper("low");
    const auto ic_only = paper("low", {"/controller/force_feedthrough=\"impedance_joints\""});
    CHECK(worst_acceleration_rows_error(ic_only.experiment, 1e-6, false, &full.experiment) < 1e-3);
  }
  SECTION("Coulomb friction and stiff springs") {
    // The shipped models have viscous friction only and soft springs: this fixture's friction
    // and spring slopes (15 N·m over v_c = 0.2 rad/s; 2000 and 8000 N·m/rad) are large enough
    // for the bound to see them (leaving out the Coulomb slope is 1.2e-4 off, a spring's sign
    // 9e-2).
    const std::string model =
        "/model=\"" +
        test::source_path("tests/data/models/prosthesis_coulomb_stiff_springs.json").string() +
        "\"";
    for (const char* law : {"pd_gravity", "robust_passivity"}) {
      INFO(law);
      const auto spec = paper("low", {model, std::string("/controller/type=\"") + law + "\""});
      CHECK(worst_acceleration_rows_error(spec.experiment) < (law[0] == 'p' ? 3e-5 : 5e-3));
    }
  }
  SECTION("a digital controller") {
    // u is held between samples, so only the plant and the belt move: the belt's terms are
    // exact, and the plant's own ∂(C q̇ + g)/∂x it drops are a few hundred 1/s² (against
    // 1e6–1e7 for the belt in stance and for the continuous law).
    const auto spec = paper("low", {"/controller/digital/enabled=true"});
    CHECK(worst_acceleration_rows_error(spec.experiment, 1e-6, true) < 500);
  }
  SECTION("outside the deadzone") {
    // ε below ‖Yᵀr‖: δΘ = −ρ w/‖w‖, whose slope ρ/‖w‖ needs a fine difference step.
    const auto spec = paper("low", {"/controller/robust/epsilon=0.01"});
    CHECK(worst_acceleration_rows_error(spec.experiment, 1e-9) < 2e-3);
  }
}

TEST_CASE("the Newton Jacobian follows the robust term on a strongly perturbed plant", "[sim]") {
  // Sample 10 of the low-impedance campaign tracks with ‖Yᵀr‖ up to ~27 (0.6 on the paper's
  // plant): the robust term's dependence on the acceleration a, which carries the belt's
  // stiffness through ż, is then a large part of the matrix (23 % of it when left out).
  const auto loaded = spec::load_experiment(
      test::source_path("experiments/campaign_low_impedance.json"), {"/output/timeseries=false"});
  const auto campaign = spec::build_campaign(loaded);
  const auto& plan = campaign.plan;
  const auto draw = campaign::draw_sample(plan.base, plan.uncertainty, plan.seed, 10);
  REQUIRE(draw.physical);
  const sim::Experiment e = campaign::sample_experiment(plan.base, draw);
  CHECK(worst_acceleration_rows_error(e) < 3e-3);
}

TEST_CASE("runs with either Newton Jacobian reach the same solution", "[sim]") {
  // The Newton matrix only decides how the corrector converges: both runs meet the same error
  // test, so they differ by the integration error, far below the metrics' own sensitivity to
  // halving the tolerances (< 1 %, test_sim_closed_loop.cpp).
  const auto analytic = paper("low", {"/duration_s=1.5"});
  const auto quotient =
      paper("low", {"/duration_s=1.5", "/integrator/newton_jacobian=\"difference_quotient\""});
  REQUIRE(analytic.experiment.ode.jacobian == sim::NewtonJacobian::System);
  REQUIRE(quotient.experiment.ode.jacobian == sim::NewtonJacobian::DifferenceQuotient);
  const sim::RunResult a = sim::simulate(analytic.experiment),
                       q = sim::simulate(quotient.experiment);
  REQUIRE(a.ok);
  REQUIRE(q.ok);
  CHECK(a.solver.rhs_evals_jacobian == 0);
  CHECK(q.solver.rhs_evals_jacobian == quotient.experiment.n_states() * q.solver.jacobian_evals);
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    INFO(a.joints[j].name);
    CHECK(a.joints[j].max_abs_torque == Approx(q.joints[j].max_abs_torque).epsilon(1e-4));
    if (a.joints[j].impedance_controlled)
      CHECK(a.joints[j].peak_square_error == Approx(q.joints[j].peak_square_error).epsilon(1e-4));
  }
  for (std::size_t k = 0; k < a.contacts.size(); ++k)
    CHECK(a.contacts[k].peak_normal_force_N ==
          Approx(q.contacts[k].peak_normal_force_N).epsilon(1e-4));
  CHECK(a.energy_consumed_J == Approx(q.energy_consumed_J).epsilon(1e-4));
}

TEST_CASE("the Newton Jacobian does not depend on what the workspace computed before", "[sim]") {
  // CVODE asks for J right after f at the same state, and the workspace's evaluation is
  // reused then; any other call in between (another state, a root function) must not leak in.
  const auto spec = paper("low");
  const sim::Experiment& e = spec.experiment;
  const int N = e.n_states();
  const auto states = states_along(e, 3);
  const auto& [t, x] = states[1];  // in stance
  const Dense fresh = analytic_jacobian(e, t, x);
  sim::ClosedLoopWorkspace ws(e);
  sim::ClosedLoopContext ctx{&e, &ws};
  std::vector<double> f(N), g(e.environment.points.size());
  Dense J(N, N);
  // Reused: f at the same state just before.
  REQUIRE(sim::closed_loop_rhs(t, x.data(), f.data(), &ctx) == 0);
  REQUIRE(sim::newton_jacobian(e, ws, t, x.data(), J.data()) == 0);
  CHECK(J == fresh);
  // Not reused: f at another state, then a root evaluation at x.
  REQUIRE(sim::closed_loop_rhs(states[2].first, states[2].second.data(), f.data(), &ctx) == 0);
  REQUIRE(sim::newton_jacobian(e, ws, t, x.data(), J.data()) == 0);
  CHECK(J == fresh);
  REQUIRE(sim::closed_loop_rhs(t, x.data(), f.data(), &ctx) == 0);
  sim::closed_loop_roots(t, states[0].second.data(), g.data(), &ctx);
  REQUIRE(sim::newton_jacobian(e, ws, t, x.data(), J.data()) == 0);
  CHECK(J == fresh);
}

TEST_CASE("the belt's Jacobian equals central differences of the contact model", "[sim][contact]") {
  // T_e(q, q̇) of Eqs. 14–15 with damping and a slip through zero, on the planar prosthesis
  // (plane-frame kinematics) and on the spatial arm (3D axes, a tilted wrist axis).
  auto check = [](sim::Experiment e, const std::vector<double>& q, const std::vector<double>& qd,
                  double slip_offset) {
    const int n = e.dof(), N = e.n_states();
    sim::ClosedLoopWorkspace probe(e);
    VectorN qv = Eigen::Map<const Eigen::VectorXd>(q.data(), n);
    sim::update_loop_kinematics(e, probe, qv);
    // Every point 5 mm deep, moving against a belt whose speed leaves the given slip.
    const auto& cp = e.model.contact_points[e.environment.points.front()];
    const Vec3 p = model::point_position(e.model, probe.model_ws, cp.body, cp.position);
    e.environment.belt.surface_height_m = p.z() + 0.005;
    e.environment.belt.damping_Ns_per_m = 800;
    model::point_jacobian(e.model, probe.model_ws, cp.body, cp.position, probe.model_ws.J);
    const double vx = probe.model_ws.J.row(0).dot(Eigen::Map<const Eigen::VectorXd>(qd.data(), n));
    e.environment.belt.belt_speed_m_per_s = -vx + slip_offset;
    std::vector<double> x(N, 0.0);
    std::copy(q.begin(), q.end(), x.begin());
    std::copy(qd.begin(), qd.end(), x.begin() + n);
    sim::ClosedLoopWorkspace ws(e);
    sim::ClosedLoopContext ctx{&e, &ws};
    std::vector<double> f(N);
    REQUIRE(sim::closed_loop_rhs(0.3, x.data(), f.data(), &ctx) == 0);
    REQUIRE(ws.contacts.front().penetration_m > 0);
    sim::contact_force_jacobian(e, ws);
    const Dense analytic = ws.jacobian.dT_e.leftCols(2 * n);
    Dense numeric(n, 2 * n);
    auto T_e_at = [&](const std::vector<double>& y) {
      sim::ClosedLoopWorkspace w(e);
      const VectorN yq = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
      const VectorN yqd = Eigen::Map<const Eigen::VectorXd>(y.data() + n, n);
      sim::update_loop_kinematics(e, w, yq);
      VectorN T_e(n);
      contact::contact_forces(e.model, w.model_ws, e.environment, yqd, w.contacts.data(), T_e);
      return Eigen::VectorXd(T_e);
    };
    for (int k = 0; k < 2 * n; ++k) {
      std::vector<double> xp = x, xm = x;
      const double h = 1e-7;
      xp[k] += h, xm[k] -= h;
      numeric.col(k) = (T_e_at(xp) - T_e_at(xm)) / (2 * h);
    }
    INFO("analytic\n" << analytic << "\nnumeric\n" << numeric);
    CHECK((analytic - numeric).norm() < 1e-6 * numeric.norm());
  };
  // Both signs of q̇: the point moving down (damped) and up (undamped) while it penetrates.
  const auto prosthesis = paper("low");
  for (double sign : {1.0, -1.0})
    for (double slip : {0.2, 0.0, -0.03})
      check(prosthesis.experiment, {0.92, 0.3, -0.6, 0.2},
            {0.1 * sign, -0.8 * sign, 1.5 * sign, -2.0 * sign}, slip);
  // The spatial arm touching with its tool point.
  const auto path = test::source_path("experiments/planar_2link_sinusoid.json");
  nlohmann::json doc = nlohmann::json::parse(test::read_all_text(path));
  doc["model"] = "models/spatial_3dof.json";
  doc["reference"]["joints"] = {{"waist", {{"kind", "constant"}, {"value", 0.0}}},
                                {"shoulder", {{"kind", "constant"}, {"value", 0.0}}},
                                {"elbow", {{"kind", "constant"}, {"value", 0.0}}}};
  doc["controller"]["K"] = {{"waist", 60}, {"shoulder", 80}, {"elbow", 40}};
  doc["controller"]["Lambda"] = {{"waist", 20}, {"shoulder", 20}, {"elbow", 20}};
  doc["output"]["timeseries"] = false;
  doc["checks"] = nlohmann::json::array();
  auto arm = spec::build_experiment(doc, "spatial", path.parent_path());
  REQUIRE_FALSE(arm.experiment.model.planar.enabled);
  arm.experiment.environment.points = {0};
  for (double sign : {1.0, -1.0})
    for (double slip : {0.1, 0.0})
      check(arm.experiment, {0.4, -0.5, 0.9}, {0.7 * sign, -0.4 * sign, 1.1 * sign}, slip);
  // A prismatic joint after a revolute one (the arm with its shoulder sliding).
  doc["model"] = test::source_path("tests/data/models/spatial_rpr.json").string();
  auto rpr = spec::build_experiment(doc, "spatial_rpr", path.parent_path());
  REQUIRE(rpr.experiment.model.joints[1].type == model::JointType::Prismatic);
  rpr.experiment.environment.points = {0};
  for (double sign : {1.0, -1.0})
    check(rpr.experiment, {0.4, 0.1, 0.9}, {0.7 * sign, -0.3 * sign, 1.1 * sign}, 0.1);
}
