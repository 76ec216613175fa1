// The belt contact law (paper Eqs. 14–15) and its joint-space map T_e = −Σ JᵀF.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "contact/belt.hpp"
#include "model/kinematics.hpp"
#include "model/model_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

namespace {
struct Setup {
  model::Model m = model::load_model_file(test::model_path("prosthesis_test_robot"));
  contact::Environment env;
  Setup() { env.points = {0, 1}; }
};
}  // namespace

TEST_CASE("no force above the belt, Hooke's law below it", "[contact]") {
  Setup s;
  model::Workspace ws(s.m);
  VectorN q = VectorN::Zero(4), qd = VectorN::Zero(4), Te;
  contact::PointContact c[2];
  q[0] = 0.01;  // lifted 1 cm: no contact
  model::update_kinematics(s.m, ws, q);
  contact::contact_forces(s.m, ws, s.env, qd, c, Te);
  CHECK(c[0].normal_force_N == 0);
  CHECK(Te.norm() == 0);
  q[0] = -0.02;  // 2 cm into the belt, foot flat: both points penetrate 2 cm
  model::update_kinematics(s.m, ws, q);
  contact::contact_forces(s.m, ws, s.env, qd, c, Te);
  for (auto& pc : c) {
    CHECK(pc.penetration_m == Approx(0.02));
    CHECK(pc.normal_force_N == Approx(7.0e4 * 0.02));
  }
  // The hip slide carries both normal forces: T_e,1 = −ΣF_z (Eq. 1 sign convention).
  CHECK(Te[0] == Approx(-2 * 7.0e4 * 0.02));
}

TEST_CASE("belt friction opposes the slip relative to the moving belt", "[contact]") {
  Setup s;
  model::Workspace ws(s.m);
  VectorN q = VectorN::Zero(4), qd = VectorN::Zero(4), Te;
  q[0] = -0.01;
  contact::PointContact c[2];
  model::update_kinematics(s.m, ws, q);
  // Foot at rest, belt moving backwards at 1.25 m/s: slip s = +1.25, friction pulls backwards.
  contact::contact_forces(s.m, ws, s.env, qd, c, Te);
  const double Fz = 7.0e4 * 0.01;
  CHECK(c[0].tangential_force_N == Approx(-0.5 * Fz * std::tanh(1.25 / 0.05)));
  // Point 0 moving with the belt (ẋ = −1.25 m/s, by the thigh's rate): no slip, no friction.
  const auto& heel = s.m.contact_points[0];
  Jacobian3 J;
  model::point_jacobian(s.m, ws, heel.body, heel.position, J);
  REQUIRE(std::abs(J(0, 1)) > 0.1);
  qd[1] = -1.25 / J(0, 1);
  contact::contact_forces(s.m, ws, s.env, qd, c, Te);
  CHECK(c[0].velocity.x() == Approx(-1.25));
  CHECK(std::abs(c[0].tangential_force_N) < 1e-9 * Fz);
  // Any slip s = ẋ + v_belt: F_t = −μ F_z tanh(s / v_s) (Eq. 15), each point at its own ẋ.
  for (double slip : {-0.3, -0.02, 0.01, 0.04, 0.5}) {
    qd[1] = (slip - 1.25) / J(0, 1);
    contact::contact_forces(s.m, ws, s.env, qd, c, Te);
    INFO("slip " << slip << " m/s at point 0");
    CHECK(c[0].velocity.x() + 1.25 == Approx(slip));
    for (auto& pc : c) {
      const double s_point = pc.velocity.x() + 1.25;
      CHECK(pc.tangential_force_N ==
            Approx(-0.5 * pc.normal_force_N * std::tanh(s_point / 0.05)).margin(1e-12));
      CHECK(pc.tangential_force_N * s_point <= 0);
    }
  }
}

TEST_CASE("belt damping resists penetration only", "[contact]") {
  // F_z = K d + c·max(0, −ż): damping pushes back while the point sinks, never pulls it in.
  Setup s;
  s.env.belt.damping_Ns_per_m = 300;
  model::Workspace ws(s.m);
  VectorN q = VectorN::Zero(4), qd = VectorN::Zero(4), Te;
  q[0] = -0.01;
  contact::PointContact c[2];
  model::update_kinematics(s.m, ws, q);
  for (double hip_rate : {-0.2, -0.01, 0.0, 0.05}) {
    qd[0] = hip_rate;  // the hip slide moves both points vertically at its rate
    qd[3] = 0.3;       // and the ankle gives heel and toe different vertical velocities
    contact::contact_forces(s.m, ws, s.env, qd, c, Te);
    for (auto& pc : c) {
      INFO("hip rate " << hip_rate << ": point at z' = " << pc.velocity.z() << " m/s");
      REQUIRE(pc.penetration_m == Approx(0.01));
      CHECK(pc.normal_force_N ==
            Approx(7.0e4 * pc.penetration_m + 300 * std::max(0.0, -pc.velocity.z())));
    }
  }
  // And the sinking case does add damping (the check above is not vacuous).
  qd[0] = -0.2, qd[3] = 0;
  contact::contact_forces(s.m, ws, s.env, qd, c, Te);
  CHECK(c[0].normal_force_N == Approx(7.0e4 * 0.01 + 300 * 0.2));
}

TEST_CASE("contact torques equal minus J transpose F", "[contact]") {
  // Virtual work: the belt's forces F_k on the points do the work T_e·δq = −Σ F_k·δp_k, with
  // δp_k/δq_i taken by central differences of the points' positions (not the code's Jacobian).
  Setup s;
  s.env.belt.damping_Ns_per_m = 300;
  model::Workspace ws(s.m), ws_fd(s.m);
  std::mt19937_64 rng(3);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    auto x = test::random_state(s.m, rng);
    x.q[1] *= 0.2, x.q[2] *= 0.2, x.q[3] *= 0.2, x.q[0] = 0;
    // The hip slide lowers both points alike: put the higher one 1 cm into the belt.
    double gap[2];
    model::update_kinematics(s.m, ws, x.q);
    contact::contact_gaps(s.m, ws, s.env, gap);
    x.q[0] = -(std::max(gap[0], gap[1]) + 0.01);
    VectorN Te;
    contact::PointContact c[2];
    model::update_kinematics(s.m, ws, x.q);
    contact::contact_forces(s.m, ws, s.env, x.qd, c, Te);
    VectorN expected = VectorN::Zero(4);
    for (int k = 0; k < 2; ++k) {
      const auto& cp = s.m.contact_points[k];
      const Vec3 F(c[k].tangential_force_N, 0, c[k].normal_force_N);
      CHECK(c[k].normal_force_N > 0);  // both points in the belt: every trial has forces
      for (int i = 0; i < 4; ++i) {
        VectorN q = x.q;
        q[i] = x.q[i] + h;
        model::update_kinematics(s.m, ws_fd, q);
        const Vec3 p_plus = model::point_position(s.m, ws_fd, cp.body, cp.position);
        q[i] = x.q[i] - h;
        model::update_kinematics(s.m, ws_fd, q);
        const Vec3 p_minus = model::point_position(s.m, ws_fd, cp.body, cp.position);
        expected[i] -= F.dot((p_plus - p_minus) / (2 * h));
      }
    }
    INFO("T_e " << Te.transpose() << " expected " << expected.transpose());
    CHECK((Te - expected).norm() < 1e-6 * (1 + Te.norm()));
  }
}
