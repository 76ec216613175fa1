// The controller's algebra: compensator gains realise the target impedance (Eq. 12) and the
// robust laws (Eq. 13). The control law itself (Eqs. 4–10) is checked through the closed loop
// it produces, Eq. 11, in test_sim_closed_loop.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "control/controller.hpp"
#include "control/impedance.hpp"
#include "control/robust_term.hpp"

using namespace rpbc;
using namespace rpbc::control;

TEST_CASE("compensator gains make Eq. 12 the target impedance", "[control]") {
  // With r_IC = 0: z = −F_r⁻¹(q̃̇ + Λq̃) and Eq. 3 give coefficients (F_r⁻¹,
  // F_r⁻¹Λ − A F_r⁻¹ + K_d, K_p − A F_r⁻¹ Λ) that must equal (I, b, k).
  const std::vector<TargetImpedance> targets{{0.1, 150, 1000}, {0.9, 250, 2000}, {2.0, -5, 30}};
  VectorN Lambda(3), A(3);
  Lambda << 350, 550, 12;
  A << -1, -7.5, -0.2;
  const CompensatorGains g = compensator_gains(targets, Lambda, A);
  for (int c = 0; c < 3; ++c) {
    const double Finv = 1.0 / g.F_r[c];
    CHECK(Finv == Approx(targets[c].inertia).epsilon(1e-14));
    CHECK(Finv * Lambda[c] - A[c] * Finv + g.K_d[c] == Approx(targets[c].damping).epsilon(1e-12));
    CHECK(g.K_p[c] - A[c] * Finv * Lambda[c] == Approx(targets[c].stiffness).epsilon(1e-12));
    CHECK(g.K_f[c] == 1.0);
  }
}

TEST_CASE("switching law has magnitude rho and opposes Y^T r", "[control]") {
  ParamVector w(3), d;
  w << 3, -4, 12;
  const double norm = robust_adjustment(RobustLaw::Switching, 2.5, 1.0, w, d);
  CHECK(norm == Approx(13));
  CHECK(d.norm() == Approx(2.5));
  CHECK(d.dot(w) == Approx(-2.5 * 13));
  ParamVector zero = ParamVector::Zero(3);
  robust_adjustment(RobustLaw::Switching, 2.5, 1.0, zero, d);
  CHECK(d.norm() == 0);
}

TEST_CASE("deadzone law is linear inside and continuous at epsilon", "[control]") {
  const double rho = 2.0, eps = 10.0;
  ParamVector w(2), d_in, d_edge_in, d_edge_out;
  w << 3, 4;  // ‖w‖ = 5 < ε
  robust_adjustment(RobustLaw::Deadzone, rho, eps, w, d_in);
  CHECK((d_in + rho / eps * w).norm() < 1e-15);
  ParamVector edge = w * (eps / 5.0) * (1 - 1e-12), edge_out = w * (eps / 5.0) * (1 + 1e-12);
  robust_adjustment(RobustLaw::Deadzone, rho, eps, edge, d_edge_in);
  robust_adjustment(RobustLaw::Deadzone, rho, eps, edge_out, d_edge_out);
  CHECK((d_edge_in - d_edge_out).norm() < 1e-9);
  CHECK(d_edge_out.norm() == Approx(rho));
  robust_adjustment(RobustLaw::None, rho, eps, w, d_in);
  CHECK(d_in.norm() == 0);
}

TEST_CASE("robust laws stay finite for a tiny epsilon and a tiny Y^T r", "[control]") {
  // ρ/ε and ρ/‖w‖ overflow here; δΘ itself is bounded by ρ.
  const double rho = 10.0, tiny = 1e-320;  // subnormal: the schema allows any ε > 0
  ParamVector zero = ParamVector::Zero(3), w(3), d;
  robust_adjustment(RobustLaw::Deadzone, rho, tiny, zero, d);  // r = 0 at the initial state
  CHECK(d.allFinite());
  CHECK(d.norm() == 0);
  w << 3e-321, -4e-321, 0;  // ‖w‖ = 5e-321 ≤ ε
  robust_adjustment(RobustLaw::Deadzone, rho, tiny, w, d);
  REQUIRE(d.allFinite());
  CHECK(d.norm() <= rho);
  CHECK(d.dot(w) <= 0);
  // The switching law at a subnormal w (‖w‖² underflows to 0): still magnitude ρ, opposing w.
  robust_adjustment(RobustLaw::Switching, rho, 1.0, w, d);
  REQUIRE(d.allFinite());
  CHECK(d.norm() == Approx(rho).epsilon(1e-2));  // a subnormal w has few significant digits
  CHECK(d.dot(w) < 0);
  // ε < ‖w‖ though ‖w‖² underflows: outside the deadzone, so the switching law's magnitude ρ.
  w << 1e-200, 0, 0;
  const double norm = robust_adjustment(RobustLaw::Deadzone, rho, tiny, w, d);
  CHECK(norm == Approx(1e-200));
  REQUIRE(d.allFinite());
  CHECK(d.norm() == Approx(rho));
  CHECK(d[0] == Approx(-rho));
}
