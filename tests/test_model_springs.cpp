// Parallel joint springs τ_s = k_s (q − q_rest) as identities: the regressor, the dynamics
// terms and the base set of models with springs against the same models without them, energy
// conservation with the spring potential, the sign convention, and the loader's checks.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "campaign/perturbation.hpp"
#include "campaign/sample_draw.hpp"
#include "cli_support.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/model_loader.hpp"
#include "model/regressor.hpp"
#include "sim/simulate.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/schema.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::model;

namespace {

nlohmann::json model_doc(const std::string& name) {
  return nlohmann::json::parse(test::read_all(test::model_path(name)));
}

Model from_doc(const nlohmann::json& doc, const std::string& label) {
  spec::validate_against_schema(doc, "model", label);
  return build_model(doc, label);
}

// The planar two-link arm with a spring at each joint.
nlohmann::json planar_with_springs() {
  nlohmann::json doc = model_doc("planar_2link");
  doc["joints"][0]["spring"] = {{"stiffness", 30.0}, {"rest", 0.4}};
  doc["joints"][1]["spring"] = {{"stiffness", 12.5}, {"rest", -0.7}};
  return doc;
}

// A model with springs and its twin without them (every other datum equal).
struct SpringPair {
  std::string label;
  Model with, without;
};

std::vector<SpringPair> spring_pairs() {
  std::vector<SpringPair> out;
  auto add = [&](const std::string& label, const nlohmann::json& doc) {
    nlohmann::json plain = doc;
    for (auto& j : plain["joints"]) j.erase("spring");
    out.push_back({label, from_doc(doc, label), from_doc(plain, label + " without springs")});
  };
  add("planar_2link + springs", planar_with_springs());
  add("prosthesis_test_robot_springs", model_doc("prosthesis_test_robot_springs"));
  // A spring on the vertical prismatic hip, whose constant column −1 meets the gravity load.
  nlohmann::json hip = model_doc("prosthesis_test_robot_springs");
  hip["joints"][0]["spring"] = {{"stiffness", 5000.0}, {"rest", -0.05}};
  add("prosthesis + hip spring", hip);
  return out;
}

// τ_s from the model's physical data, independently of the parameter layout.
VectorN spring_by_hand(const Model& m, const VectorN& q) {
  VectorN t = VectorN::Zero(m.dof());
  for (int i = 0; i < m.dof(); ++i)
    if (m.springs[i].present) t[i] = m.springs[i].stiffness * (q[i] - m.springs[i].rest);
  return t;
}

double rel_err(const VectorN& a, const VectorN& b) {
  return (a - b).norm() / (1.0 + b.norm());
}

}  // namespace

TEST_CASE("springs: Y pi equals M a + C v + g + tau_s + R at random states", "[model][springs]") {
  for (const auto& pr : spring_pairs()) {
    const Model& m = pr.with;
    const ParameterLayout L = make_parameter_layout(m), L0 = make_parameter_layout(pr.without);
    const ParamVector pi = standard_parameters(m, L), pi0 = standard_parameters(pr.without, L0);
    REQUIRE(L.size == L0.size + 2 * L.n_springs);
    Workspace ws(m), ws0(pr.without);
    std::mt19937_64 rng(31);
    RegressorMatrix Y;
    MatrixN M, C;
    VectorN g0, R, tau, bias, tau_s, qdd, w_tau;
    ParamVector w;
    for (int s = 0; s < 50; ++s) {
      const auto x = test::random_state(m, rng);
      INFO(pr.label << " state " << s);
      update_kinematics(m, ws, x.q);
      update_kinematics(pr.without, ws0, x.q);
      // M, C, gravity and friction from the twin without springs; τ_s by hand.
      mass_matrix(pr.without, pi0, ws0, M);
      coriolis_matrix(pr.without, L0, pi0, ws0, x.qd, C);
      gravity_torque(pr.without, L0, pi0, ws0, g0);
      friction_torque(pr.without, L0, pi0, x.qd, R);
      const VectorN ts = spring_by_hand(m, x.q);
      const VectorN expected = M * x.a + C * x.v + g0 + ts + R;
      standard_regressor(m, L, ws, x.qd, x.v, x.a, Y);
      CHECK(rel_err(Y * pi, expected) <= 1e-10);
      slotine_li_torque(m, L, pi, ws, x.qd, x.v, x.a, tau);
      CHECK(rel_err(tau, expected) <= 1e-10);
      // The Newton–Euler bias C q̇ + g + τ_s + R, and the potential term alone.
      bias_torque(m, L, pi, ws, x.qd, bias);
      CHECK(rel_err(bias, C * x.qd + g0 + ts + R) <= 1e-10);
      spring_torque(m, L, pi, ws, tau_s);
      CHECK(rel_err(tau_s, ts) <= 1e-12);
      VectorN g;
      gravity_torque(m, L, pi, ws, g);
      CHECK(rel_err(g, g0 + ts) <= 1e-12);
      // Without the potential terms (coriolis_matrix's pass) the spring is absent.
      slotine_li_torque(m, L, pi, ws, x.qd, x.v, x.a, tau, {false, false});
      CHECK(rel_err(tau, M * x.a + C * x.v) <= 1e-10);
      // Forward dynamics inverts it; the O(n) Yᵀr matches the regressor's transpose.
      update_kinematics(m, ws, x.q);
      forward_dynamics(m, L, pi, ws, x.qd, x.a, qdd);
      slotine_li_torque(m, L, pi, ws, x.qd, x.qd, qdd, w_tau);
      CHECK(rel_err(w_tau, x.a) <= 1e-9);
      const VectorN r = x.a - x.v;
      reference_pass(m, ws, x.qd, x.v, x.a);
      regressor_transpose_times(m, L, ws, x.qd, r, w);
      const ParamVector wY = Y.transpose() * r;
      CHECK((w - wY).norm() <= 1e-10 * (1.0 + wY.norm()));
    }
  }
}

TEST_CASE("springs: free motion conserves kinetic, gravity and spring energy", "[model][springs]") {
  // RK4 at 1e-4 s for 1 s without friction or input; the stiff ankle spring (ω ≈ 110 rad/s)
  // keeps ω·dt ≈ 0.01, far inside RK4's accuracy for the 1e-6 bound.
  for (auto pr : spring_pairs()) {
    Model& m = pr.with;
    for (auto& fr : m.friction) fr = Friction{};
    const ParameterLayout L = make_parameter_layout(m);
    const ParamVector pi = standard_parameters(m, L);
    Workspace ws(m);
    const int n = m.dof();
    std::mt19937_64 rng(9);
    const auto x0 = test::random_state(m, rng);
    VectorN q = x0.q, qd = x0.qd, zero = VectorN::Zero(n);
    auto accel = [&](const VectorN& qq, const VectorN& vv) {
      VectorN out;
      update_kinematics(m, ws, qq);
      forward_dynamics(m, L, pi, ws, vv, zero, out);
      return out;
    };
    double spring_max = 0, kinetic_max = 0;
    auto energy = [&]() {
      update_kinematics(m, ws, q);
      const double T = kinetic_energy(m, pi, ws, qd), U = potential_energy(m, L, pi, ws);
      double Us = 0;  // ½k_s(q − q_rest)² by hand
      for (int i = 0; i < n; ++i)
        if (m.springs[i].present)
          Us += 0.5 * m.springs[i].stiffness * std::pow(q[i] - m.springs[i].rest, 2);
      spring_max = std::max(spring_max, Us);
      kinetic_max = std::max(kinetic_max, T);
      // The layout-free overload agrees; the twin's potential is gravity alone.
      CHECK(std::abs(potential_energy(m, pi, ws) - U) <= 1e-12 * (1.0 + std::abs(U)));
      Workspace ws0(pr.without);
      update_kinematics(pr.without, ws0, q);
      const ParamVector pi0 = standard_parameters(pr.without, make_parameter_layout(pr.without));
      CHECK(std::abs(U - potential_energy(pr.without, pi0, ws0) - Us) <= 1e-9 * (1.0 + Us));
      return T + U;
    };
    const double E0 = energy();
    const double dt = 1e-4;
    for (int step = 0; step < 10000; ++step) {
      const VectorN k1q = qd, k1v = accel(q, qd);
      const VectorN k2q = qd + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
      const VectorN k3q = qd + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
      const VectorN k4q = qd + dt * k3v, k4v = accel(q + dt * k3q, k4q);
      q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      if (step % 100 == 0) (void)energy();
    }
    const double E1 = energy();
    INFO(pr.label << ": E0 = " << E0 << ", E - E0 = " << E1 - E0 << ", max spring energy "
                  << spring_max << ", max kinetic " << kinetic_max);
    CHECK(spring_max > 0.1);  // the springs really exchange energy
    CHECK(std::abs(E1 - E0) <= 1e-6 * std::max({1.0, std::abs(E0), kinetic_max, spring_max}));
  }
}

TEST_CASE("springs: the spring torque vanishes at rest and resists a displacement",
          "[model][springs]") {
  // Convention: τ_s = k_s (q − q_rest) is on the left of M q̈ + … + τ_s = u like g, so the
  // torque the spring applies to the joint is −τ_s = −k_s Δq.
  nlohmann::json doc = planar_with_springs();
  doc["gravity"] = {0, 0, 0};
  const Model m = from_doc(doc, "planar, springs, no gravity");
  const ParameterLayout L = make_parameter_layout(m);
  const ParamVector pi = standard_parameters(m, L);
  Workspace ws(m);
  const VectorN rest = (VectorN(2) << 0.4, -0.7).finished();
  VectorN tau_s, qdd, g;
  update_kinematics(m, ws, rest);
  spring_torque(m, L, pi, ws, tau_s);
  CHECK(tau_s.norm() == 0.0);
  forward_dynamics(m, L, pi, ws, VectorN::Zero(2), VectorN::Zero(2), qdd);
  CHECK(qdd.norm() <= 1e-14);  // at rest, without gravity, the arm stays
  for (double dq : {0.05, -0.3}) {
    VectorN q = rest;
    q[1] += dq;
    update_kinematics(m, ws, q);
    spring_torque(m, L, pi, ws, tau_s);
    CHECK(tau_s[0] == 0.0);
    CHECK(tau_s[1] == Approx(12.5 * dq).epsilon(1e-12));
    gravity_torque(m, L, pi, ws, g);  // gravity is off: the potential force is the spring's
    CHECK((g - tau_s).norm() <= 1e-12);
    // Released from rest, the arm accelerates back towards q_rest: M q̈ = −τ_s.
    forward_dynamics(m, L, pi, ws, VectorN::Zero(2), VectorN::Zero(2), qdd);
    MatrixN M;
    mass_matrix(m, pi, ws, M);
    CHECK(((M * qdd) - (-tau_s)).norm() <= 1e-12);
    CHECK(qdd[1] * dq < 0);
  }
  // The physical spring back from π.
  const Spring back = spring_from_standard(L, pi, 1);
  CHECK(back.stiffness == 12.5);
  CHECK(back.rest == Approx(-0.7).epsilon(1e-14));
}

TEST_CASE("springs: the base regressor times the base parameters is the full one",
          "[model][springs]") {
  for (const auto& pr : spring_pairs()) {
    INFO(pr.label);
    const Parameterization p = make_parameterization(pr.with);
    const Parameterization p0 = make_parameterization(pr.without);
    const ParamVector pi = standard_parameters(pr.with, p.layout);
    const ParamVector theta = base_from_standard(p.base, pi);
    // The twin's base set comes first, unchanged; each spring adds both of its parameters.
    REQUIRE(p.base.size() == p0.base.size() + 2 * p.layout.n_springs);
    for (int k = 0; k < p0.base.size(); ++k) {
      CHECK(p.base.names[k] == p0.base.names[k]);
      CHECK(p.base.expressions[k] == p0.base.expressions[k]);
    }
    for (int k = p0.base.size(); k < p.base.size(); ++k) {
      const std::string& name = p.base.names[k];
      CHECK((name.ends_with(".ks") || name.ends_with(".ks_qrest")));
      CHECK(p.base.expressions[k] == name);
    }
    const ParamVector pi_equiv = standard_from_base(p.base, p.layout, theta);
    Workspace ws(pr.with);
    std::mt19937_64 rng(33);
    RegressorMatrix Y, Yb;
    for (int s = 0; s < 50; ++s) {
      const auto x = test::random_state(pr.with, rng);
      update_kinematics(pr.with, ws, x.q);
      base_regressor(pr.with, p, ws, x.qd, x.v, x.a, Y, Yb);
      const VectorN full = Y * pi;
      CHECK(rel_err(Yb * theta, full) <= 1e-10);
      CHECK(rel_err(Y * pi_equiv, full) <= 1e-10);
    }
    // Nominal Θ is physical, and a negative stiffness in Θ is not.
    CHECK(campaign::physical_violation(pr.with, p, theta, theta).empty());
    ParamVector bad = theta;
    for (int k = 0; k < p.base.size(); ++k)
      if (p.base.names[k].ends_with(".ks")) bad[k] = -1.0;
    CHECK(campaign::physical_violation(pr.with, p, theta, bad).find("negative spring stiffness") !=
          std::string::npos);
  }
  // The shipped springs model: the model card's 14 base parameters, then the four spring ones.
  const Model m = load_model_file(test::model_path("prosthesis_test_robot_springs"));
  const Parameterization p = make_parameterization(m);
  REQUIRE(p.base.size() == 18);
  const char* springs[] = {"knee.ks", "knee.ks_qrest", "ankle.ks", "ankle.ks_qrest"};
  const double values[] = {50.0, 5.0, 200.0, 0.0};
  const ParamVector theta = base_from_standard(p.base, standard_parameters(m, p.layout));
  for (int k = 0; k < 4; ++k) {
    CHECK(p.base.names[14 + k] == springs[k]);
    CHECK(theta[14 + k] == Approx(values[k]).margin(1e-12));
  }
}

TEST_CASE("springs: a negative stiffness is an error naming the file and the pointer",
          "[model][springs]") {
  nlohmann::json doc = model_doc("prosthesis_test_robot_springs");
  doc["joints"][3]["spring"]["stiffness"] = -200.0;
  const auto path = test::write_temp_file("negative_spring.json", doc.dump(2));
  // The schema (load_model_file) and the semantic check (build_model) agree.
  const UserError by_schema = test::user_error_of([&] { load_model_file(path); });
  CHECK(by_schema.pointer() == "/joints/3/spring/stiffness");
  CHECK(std::string(by_schema.what()).find("negative_spring.json") != std::string::npos);
  const UserError by_check = test::user_error_of([&] { build_model(doc, path.string()); });
  CHECK(by_check.pointer() == "/joints/3/spring/stiffness");
  CHECK(std::string(by_check.what()).find("negative_spring.json") != std::string::npos);
  CHECK(std::string(by_check.what()).find("negative") != std::string::npos);
  const test::Run r = test::run_rpbc("validate " + test::shell_quote(path.string()));
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/joints/3/spring/stiffness") != std::string::npos);
  // A spring without stiffness, or with an unknown key, is a schema error too.
  doc["joints"][3]["spring"] = {{"rest", 0.1}};
  const auto path2 = test::write_temp_file("spring_no_stiffness.json", doc.dump(2));
  CHECK(test::user_error_of([&] { load_model_file(path2); }).pointer() == "/joints/3/spring");
  // Zero stiffness is allowed: the parameters exist, the torque is the (zero) preload.
  doc["joints"][3]["spring"] = {{"stiffness", 0.0}};
  const Model m = from_doc(doc, "zero spring");
  CHECK(make_parameter_layout(m).n_springs == 2);
}

TEST_CASE("springs: rpbc model reports the spring torque alone and inside g", "[model][springs]") {
  const test::Run r = test::run_rpbc(
      "model " + test::shell_quote(test::model_path("prosthesis_test_robot_springs")) +
      " --q 0,0.2,0.5,-0.1");
  REQUIRE(r.exit_code == 0);
  const auto out = nlohmann::json::parse(r.out);
  const auto& spring = out["spring"];
  REQUIRE(spring.size() == 4);
  CHECK(spring[0].get<double>() == 0.0);
  CHECK(spring[1].get<double>() == 0.0);
  CHECK(spring[2].get<double>() == Approx(50.0 * (0.5 - 0.1)));
  CHECK(spring[3].get<double>() == Approx(200.0 * -0.1));
  // g minus the spring torque is the spring-less model's g.
  const test::Run r0 =
      test::run_rpbc("model " + test::shell_quote(test::model_path("prosthesis_test_robot")) +
                     " --q 0,0.2,0.5,-0.1");
  REQUIRE(r0.exit_code == 0);
  const auto out0 = nlohmann::json::parse(r0.out);
  for (int i = 0; i < 4; ++i)
    CHECK(out["g"][i].get<double>() - spring[i].get<double>() ==
          Approx(out0["g"][i].get<double>()).margin(1e-12));
  CHECK(out0["spring"] == nlohmann::json::array({0.0, 0.0, 0.0, 0.0}));
}

TEST_CASE("springs: the closed loop compensates the springs and tracks exactly",
          "[model][springs][sim]") {
  // The paper's low-impedance case on the springs model with exact Θ₀ and no contact: Y·Θ̂
  // includes τ_s, so the loop stays on the reference as it does without springs.
  const auto spec = spec::load_experiment(
      test::source_path("experiments/paper_low_impedance.json"),
      {"/model=\"models/prosthesis_test_robot_springs.json\"", "/output/timeseries=false",
       "/plant/kind=\"nominal\"", "/environment/kind=\"none\"", "/duration_s=1",
       "/reference/joints/hip/offset={\"offset\": 0}", "/integrator/rtol=1e-9",
       "/integrator/atol=1e-11"});
  REQUIRE(spec.experiment.params.layout.n_springs == 2);
  REQUIRE(spec.experiment.params.base.size() == 18);
  const sim::RunResult r = sim::simulate(spec.experiment);
  REQUIRE(r.ok);
  for (const auto& j : r.joints) {
    INFO(j.name << ": peak square error " << j.peak_square_error);
    CHECK(j.peak_square_error < 1e-14);
  }
}

TEST_CASE("springs: the physical perturbation moves stiffness and rest", "[model][springs]") {
  const auto spec = spec::load_experiment(
      test::source_path("experiments/campaign_low_impedance.json"),
      {"/model=\"models/prosthesis_test_robot_springs.json\"", "/duration_s=0.3",
       "/output/impedance_fit_start_s=0.1", "/campaign/perturbation/model=physical"});
  const auto c = spec::build_campaign(spec);
  const auto& names = c.plan.layout.factors;
  const std::vector<std::string> tail = {"knee/spring_stiffness", "knee/spring_rest",
                                         "ankle/spring_stiffness", "ankle/spring_rest"};
  // The spring factors follow every body and friction factor.
  REQUIRE(names.size() > tail.size());
  CHECK(std::vector<std::string>(names.end() - 4, names.end()) == tail);
  const auto& L = c.plan.base.params.layout;
  const int knee = c.plan.base.model.joint_index("knee");
  const int ankle = c.plan.base.model.joint_index("ankle");
  const std::size_t f0 = names.size() - 4;
  for (long i = 0; i < 50; ++i) {
    const auto d = campaign::draw_sample(c.plan.base, c.plan.uncertainty, 5, i);
    REQUIRE(d.physical);
    const Spring ks = spring_from_standard(L, d.plant.pi, knee);
    const Spring as = spring_from_standard(L, d.plant.pi, ankle);
    // Stiffness relatively within ±10 %, rest absolutely within ±0.1 rad, as recorded.
    CHECK(ks.stiffness == Approx(50.0 * (1 + d.factors[f0])).epsilon(1e-12));
    CHECK(ks.rest == Approx(0.1 + d.factors[f0 + 1]).epsilon(1e-12));
    CHECK(as.stiffness == Approx(200.0 * (1 + d.factors[f0 + 2])).epsilon(1e-12));
    CHECK(as.rest == Approx(d.factors[f0 + 3]).margin(1e-12));
    for (std::size_t k = f0; k < names.size(); ++k) CHECK(std::abs(d.factors[k]) <= 0.1);
    CHECK((model::base_from_standard(c.plan.base.params.base, d.plant.pi) - d.plant.theta).norm() <=
          1e-12 * d.plant.theta.norm());
  }
}
