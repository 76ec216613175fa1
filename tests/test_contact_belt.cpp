// The belt contact law (paper Eqs. 14–15) and its joint-space map T_e = −Σ JᵀF.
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
  // Foot moving with the belt: no slip, no friction.
  qd[1] = 1.25 / 0.969;  // thigh rotation moves the sole backwards at ≈ −1.25 m/s? check sign below
  model::update_kinematics(s.m, ws, q);
  contact::contact_forces(s.m, ws, s.env, qd, c, Te);
  for (auto& pc : c) CHECK(pc.tangential_force_N * (pc.velocity.x() + 1.25) <= 0);
}

TEST_CASE("contact torques equal minus J transpose F", "[contact]") {
  Setup s;
  s.env.belt.damping_Ns_per_m = 300;
  model::Workspace ws(s.m);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    auto x = test::random_state(s.m, rng);
    x.q[1] *= 0.2, x.q[2] *= 0.2, x.q[3] *= 0.2, x.q[0] = -0.03;
    VectorN Te;
    contact::PointContact c[2];
    model::update_kinematics(s.m, ws, x.q);
    contact::contact_forces(s.m, ws, s.env, x.qd, c, Te);
    VectorN expected = VectorN::Zero(4);
    Jacobian3 J;
    for (int k = 0; k < 2; ++k) {
      const auto& cp = s.m.contact_points[k];
      model::point_jacobian(s.m, ws, cp.body, cp.position, J);
      expected -= J.transpose() * Vec3(c[k].tangential_force_N, 0, c[k].normal_force_N);
      CHECK(c[k].normal_force_N >= 0);
    }
    CHECK((Te - expected).norm() < 1e-9 * (1 + Te.norm()));
  }
}
