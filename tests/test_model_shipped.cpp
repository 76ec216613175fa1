// The shipped models against closed forms: the prosthesis robot against the model card
// (shared/design/model.md), the two-link arm against its textbook M, C, g.
#include <catch2/catch.hpp>
#include <cmath>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/model_loader.hpp"
#include "model/regressor.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::model;

TEST_CASE("prosthesis contact points follow the model card's kinematics", "[model][card]") {
  const Model m = load_model_file(test::model_path("prosthesis_test_robot"));
  REQUIRE(m.dof() == 4);
  Workspace ws(m);
  const double l2 = 0.448, l3 = 0.450, L = l2 + l3 + 0.071;
  std::mt19937_64 rng(11);
  for (int s = 0; s < 50; ++s) {
    const auto x = test::random_state(m, rng);
    update_kinematics(m, ws, x.q);
    const double phi2 = x.q[1], phi3 = x.q[1] - x.q[2], phi4 = x.q[1] - x.q[2] + x.q[3];
    const Eigen::Vector2d hip(0, L + x.q[0]);
    const Eigen::Vector2d knee = hip + l2 * Eigen::Vector2d(std::sin(phi2), -std::cos(phi2));
    const Eigen::Vector2d ankle = knee + l3 * Eigen::Vector2d(std::sin(phi3), -std::cos(phi3));
    const Eigen::Vector2d ex(std::cos(phi4), std::sin(phi4)), ez(-std::sin(phi4), std::cos(phi4));
    const Eigen::Vector2d heel = ankle - 0.06 * ex - 0.071 * ez;
    const Eigen::Vector2d toe = ankle + 0.19 * ex - 0.071 * ez;
    for (auto [name, expected] : {std::pair{"heel", heel}, std::pair{"toe", toe}}) {
      const auto& cp = m.contact_points[m.contact_index(name)];
      const Vec3 p = point_position(ws, cp.body, cp.position);
      CHECK(std::abs(p.x() - expected.x()) < 1e-12);
      CHECK(std::abs(p.y()) < 1e-12);
      CHECK(std::abs(p.z() - expected.y()) < 1e-12);
    }
  }
  // At q = 0 the leg is vertical and fully extended: the sole just touches the belt.
  update_kinematics(m, ws, VectorN::Zero(4));
  CHECK(std::abs(point_position(ws, 3, m.contact_points[0].position).z()) < 1e-12);
}

TEST_CASE("prosthesis base parameters are the model card's table", "[model][card]") {
  const Model m = load_model_file(test::model_path("prosthesis_test_robot"));
  const Parameterization p = make_parameterization(m);
  REQUIRE(p.base.size() == 14);
  const ParamVector theta = base_from_standard(p.base, standard_parameters(m, p.layout));
  const double m1 = 20, m2 = 6, m3 = 3, m4 = 1.3, l2 = 0.448, l3 = 0.45;
  const double c2 = 0.194, c3 = 0.195, c4 = 0.05, e4 = -0.035;
  const double J2 = 0.12, J3 = 0.06, J4 = 0.012;
  const std::pair<const char*, double> card[] = {
      {"hip.m", m1 + m2 + m3 + m4},
      {"thigh.mx", m2 * c2 + (m3 + m4) * l2},
      {"thigh.my", 0.0},
      {"thigh.Izz", J2 + m2 * c2 * c2 + (m3 + m4) * l2 * l2},
      {"knee.mx", m3 * c3 + m4 * l3},
      {"knee.my", 0.0},
      {"knee.Izz", J3 + m3 * c3 * c3 + m4 * l3 * l3},
      {"ankle.mx", m4 * c4},
      {"ankle.my", m4 * e4},
      {"ankle.Izz", J4 + m4 * (c4 * c4 + e4 * e4)},
      {"hip.fv", 80.0},
      {"thigh.fv", 2.0},
      {"knee.fv", 1.0},
      {"ankle.fv", 0.5}};
  for (int k = 0; k < 14; ++k) {
    INFO("card θ" << k + 1 << " = " << card[k].first << ": " << p.base.expressions[k]);
    CHECK(p.base.names[k] == card[k].first);
    CHECK(std::abs(theta[k] - card[k].second) <= 1e-12 * std::max(1.0, std::abs(card[k].second)));
  }
}

TEST_CASE("two-link arm matches its textbook M, C and g", "[model]") {
  const Model m = load_model_file(test::model_path("planar_2link"));
  const ParameterLayout layout = make_parameter_layout(m);
  const ParamVector pi = standard_parameters(m, layout);
  Workspace ws(m);
  const double m1 = 2, m2 = 1.5, l1 = 1, lc1 = 0.5, lc2 = 0.4, I1 = 0.17, I2 = 0.08, g0 = 9.81;
  std::mt19937_64 rng(12);
  MatrixN M, C;
  VectorN g;
  for (int s = 0; s < 50; ++s) {
    const auto x = test::random_state(m, rng);
    const double q1 = x.q[0], q2 = x.q[1], dq1 = x.qd[0], dq2 = x.qd[1];
    update_kinematics(m, ws, x.q);
    mass_matrix(m, pi, ws, M);
    coriolis_matrix(m, layout, pi, ws, x.qd, C);
    gravity_torque(m, layout, pi, ws, g);
    const double d11 =
        m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * std::cos(q2)) + I1 + I2;
    const double d12 = m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2;
    const double d22 = m2 * lc2 * lc2 + I2;
    const double h = -m2 * l1 * lc2 * std::sin(q2);
    CHECK(std::abs(M(0, 0) - d11) < 1e-12);
    CHECK(std::abs(M(0, 1) - d12) < 1e-12);
    CHECK(std::abs(M(1, 1) - d22) < 1e-12);
    CHECK(std::abs(C(0, 0) - h * dq2) < 1e-12);
    CHECK(std::abs(C(0, 1) - h * (dq1 + dq2)) < 1e-12);
    CHECK(std::abs(C(1, 0) + h * dq1) < 1e-12);
    CHECK(std::abs(C(1, 1)) < 1e-12);
    CHECK(std::abs(g[0] - ((m1 * lc1 + m2 * l1) * g0 * std::cos(q1) +
                           m2 * lc2 * g0 * std::cos(q1 + q2))) < 1e-12);
    CHECK(std::abs(g[1] - m2 * lc2 * g0 * std::cos(q1 + q2)) < 1e-12);
  }
}
