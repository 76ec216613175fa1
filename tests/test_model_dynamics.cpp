// Identities of the dynamics engine at many random states of every shipped model.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "base_products_check.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/mass_factor.hpp"
#include "model/model_loader.hpp"
#include "model/regressor.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::model;

namespace {
constexpr int kStates = 50;

struct Fixture {
  Model m;
  Parameterization params;
  ParamVector pi;
  explicit Fixture(const std::string& name)
      : m(load_model_file(test::model_path(name))),
        params(make_parameterization(m)),
        pi(standard_parameters(m, params.layout)) {}
};

MatrixN mass_at(const Fixture& f, Workspace& ws, const VectorN& q) {
  MatrixN M;
  update_kinematics(f.m, ws, q);
  mass_matrix(f.m, f.pi, ws, M);
  return M;
}

// Runs body(f, ws, x) at kStates seeded random states of every shipped model, with the
// kinematics updated for x.q.
template <class Body>
void at_random_states(unsigned seed, Body&& body) {
  for (const char* name : test::kShippedModels) {
    Fixture f(name);
    Workspace ws(f.m);
    std::mt19937_64 rng(seed);
    for (int s = 0; s < kStates; ++s) {
      const auto x = test::random_state(f.m, rng);
      update_kinematics(f.m, ws, x.q);
      INFO(name << " state " << s);
      body(f, ws, x);
    }
  }
}
}  // namespace

TEST_CASE("regressor times parameters equals the Slotine-Li torque", "[model]") {
  RegressorMatrix Y;
  VectorN tau;
  at_random_states(1, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    standard_regressor(f.m, f.params.layout, ws, x.qd, x.v, x.a, Y);
    slotine_li_torque(f.m, f.params.layout, f.pi, ws, x.qd, x.v, x.a, tau);
    CHECK((Y * f.pi - tau).norm() <= 1e-10 * (1.0 + tau.norm()));
  });
}

TEST_CASE("Slotine-Li torque equals M a + C v + g + R", "[model]") {
  MatrixN M, C;
  VectorN g, R, tau;
  at_random_states(2, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    mass_matrix(f.m, f.pi, ws, M);
    coriolis_matrix(f.m, f.params.layout, f.pi, ws, x.qd, C);
    gravity_torque(f.m, f.params.layout, f.pi, ws, g);
    friction_torque(f.m, f.params.layout, f.pi, x.qd, R);
    slotine_li_torque(f.m, f.params.layout, f.pi, ws, x.qd, x.v, x.a, tau);
    const VectorN expected = M * x.a + C * x.v + g + R;
    CHECK((expected - tau).norm() <= 1e-10 * (1.0 + tau.norm()));
  });
}

TEST_CASE("the O(n) product Y transpose r equals the regressor's transpose times r", "[model]") {
  RegressorMatrix Y;
  ParamVector w;
  at_random_states(13, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    const VectorN r = x.a - x.v;
    standard_regressor(f.m, f.params.layout, ws, x.qd, x.v, x.a, Y);
    reference_pass(f.m, ws, x.qd, x.v, x.a);
    regressor_transpose_times(f.m, f.params.layout, ws, x.qd, r, w);
    const ParamVector expected = Y.transpose() * r;
    CHECK((w - expected).norm() <= 1e-10 * (1.0 + expected.norm()));
  });
}

TEST_CASE("base regressor reproduces the standard one", "[model]") {
  RegressorMatrix Y, Yb;
  at_random_states(3, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    const ParamVector theta = base_from_standard(f.params.base, f.pi);
    const ParamVector pi_equiv = standard_from_base(f.params.base, f.params.layout, theta);
    base_regressor(f.m, f.params, ws, x.qd, x.v, x.a, Y, Yb);
    const VectorN full = Y * f.pi;
    CHECK((Yb * theta - full).norm() <= 1e-10 * (1.0 + full.norm()));
    CHECK((Y * pi_equiv - full).norm() <= 1e-10 * (1.0 + full.norm()));
  });
}

TEST_CASE("base regressor rows from the forward pass equal the base regressor", "[model]") {
  // Every shipped model, a planar one with Coulomb friction and springs, and an R-P-R arm.
  std::vector<std::filesystem::path> files;
  for (const char* name : test::kShippedModels) files.push_back(test::model_path(name));
  files.push_back(test::source_path("tests/data/models/prosthesis_coulomb_stiff_springs.json"));
  files.push_back(test::source_path("tests/data/models/spatial_rpr.json"));
  RegressorMatrix Y, Yb, rows, body_rows;
  for (const auto& file : files) {
    const Model m = load_model_file(file);
    const Parameterization params = make_parameterization(m);
    Workspace ws(m);
    std::mt19937_64 rng(17);
    for (int s = 0; s < kStates; ++s) {
      INFO(file.filename().string() << " state " << s);
      const auto x = test::random_state(m, rng);
      update_kinematics(m, ws, x.q);
      base_regressor(m, params, ws, x.qd, x.v, x.a, Y, Yb);
      reference_pass(m, ws, x.qd, x.v, x.a);
      base_regressor_rows(m, params, ws, x.qd, /*joint_terms=*/true, rows);
      base_regressor_rows(m, params, ws, x.qd, /*joint_terms=*/false, body_rows);
      REQUIRE(rows.rows() == Yb.rows());
      REQUIRE(rows.cols() == Yb.cols());
      CHECK((rows - Yb).norm() <= 1e-10 * (1.0 + Yb.norm()));
      for (int k = 0; k < params.base.size(); ++k) {
        INFO("base column " << k);
        if (params.layout.is_body_parameter(params.base.independent[k]))
          CHECK((Yb.col(k) - body_rows.col(k)).norm() <= 1e-10 * (1.0 + Yb.norm()));
        else
          CHECK(body_rows.col(k).norm() == 0.0);  // the joint terms left out
      }
    }
  }
}

TEST_CASE("base products Y_b^T r and Y_b theta equal the standard route to the bit", "[model]") {
  // Every shipped model, a planar one with Coulomb friction and springs, and an R-P-R arm (the
  // general route); random base vectors, so every column and joint term counts. Tilted planes
  // and base sets with gaps: test_model_planar.cpp.
  std::vector<std::filesystem::path> files;
  for (const char* name : test::kShippedModels) files.push_back(test::model_path(name));
  files.push_back(test::source_path("tests/data/models/prosthesis_coulomb_stiff_springs.json"));
  files.push_back(test::source_path("tests/data/models/spatial_rpr.json"));
  int planar_models = 0;
  std::mt19937_64 rng(23);
  for (const auto& file : files) {
    INFO(file.filename().string());
    const Model m = load_model_file(file);
    const Parameterization params = make_parameterization(m);
    REQUIRE(params.planar_ready() == m.planar.enabled);
    if (params.planar_ready()) {
      ++planar_models;
      REQUIRE(static_cast<int>(params.planar_body_begin.size()) == m.dof() + 1);
    }
    test::check_base_products(m, params, rng, kStates);
  }
  CHECK(planar_models >= 2);
}

TEST_CASE("M and the bias from reduced parameters equal the plain ones to the bit", "[model]") {
  MatrixN M, M_reduced;
  VectorN bias, bias_reduced;
  at_random_states(3, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    const ReducedParameters reduced = reduce_parameters(f.m, f.pi);
    CHECK(reduced.planar == f.m.planar.enabled);
    mass_matrix(f.m, f.pi, ws, M);
    mass_matrix(f.m, f.pi, reduced, ws, M_reduced);
    CHECK(M_reduced == M);
    // Both with the body velocities computed on the way and reused from a reference pass.
    for (const bool after_pass : {false, true}) {
      INFO("after a reference pass " << after_pass);
      auto prepare = [&] {
        update_kinematics(f.m, ws, x.q);  // forgets the body velocities
        if (after_pass) reference_pass(f.m, ws, x.qd, x.v, x.a);
      };
      prepare();
      bias_torque(f.m, f.params.layout, f.pi, ws, x.qd, bias);
      prepare();
      bias_torque(f.m, f.params.layout, f.pi, reduced, ws, x.qd, bias_reduced);
      CHECK(bias_reduced == bias);
    }
  });
}

TEST_CASE("a planar chain's base columns refuse a base set out of order", "[model]") {
  const Model m = load_model_file(test::model_path(test::kShippedModels[0]));
  Parameterization params = make_parameterization(m);
  REQUIRE(params.planar_ready());
  std::swap(params.base.independent[0], params.base.independent[1]);
  CHECK_THROWS_AS(make_planar_base_columns(m, params), std::logic_error);
  // A base set edited after make_parameterization no longer matches its columns (in count or
  // in order): the products then take the general route.
  params = make_parameterization(m);
  CHECK(params.planar_ready());
  std::swap(params.base.independent[0], params.base.independent[1]);
  CHECK_FALSE(params.planar_ready());
  params = make_parameterization(m);
  params.base.independent.pop_back();
  CHECK_FALSE(params.planar_ready());
}

TEST_CASE("M is symmetric positive definite", "[model]") {
  for (const char* name : test::kShippedModels) {
    Fixture f(name);
    Workspace ws(f.m);
    std::mt19937_64 rng(4);
    for (int s = 0; s < kStates; ++s) {
      const MatrixN M = mass_at(f, ws, test::random_state(f.m, rng).q);
      CHECK((M - M.transpose()).norm() <= 1e-14 * M.norm());
      const Eigen::SelfAdjointEigenSolver<MatrixN> eig(M);
      CHECK(eig.eigenvalues().minCoeff() > 0);
    }
  }
}

TEST_CASE("Mdot - 2C is skew-symmetric and C is the Christoffel matrix", "[model]") {
  // Ṁ and ∂M/∂q_k by central differences (h = 1e-6: truncation ~1e-12, rounding ~1e-10).
  const double h = 1e-6;
  for (const char* name : test::kShippedModels) {
    Fixture f(name);
    Workspace ws(f.m);
    const int n = f.m.dof();
    std::mt19937_64 rng(5);
    MatrixN C;
    for (int s = 0; s < 20; ++s) {
      const auto x = test::random_state(f.m, rng);
      const MatrixN Mdot =
          (mass_at(f, ws, x.q + h * x.qd) - mass_at(f, ws, x.q - h * x.qd)) / (2 * h);
      update_kinematics(f.m, ws, x.q);
      coriolis_matrix(f.m, f.params.layout, f.pi, ws, x.qd, C);
      const MatrixN N = Mdot - 2 * C;
      INFO(name << " state " << s);
      CHECK((N + N.transpose()).norm() <= 1e-7 * (1.0 + Mdot.norm()));
      // C_kj = Σ_i ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) q̇_i
      std::vector<MatrixN> dM(n);
      for (int i = 0; i < n; ++i) {
        VectorN e = VectorN::Zero(n);
        e[i] = h;
        dM[i] = (mass_at(f, ws, x.q + e) - mass_at(f, ws, x.q - e)) / (2 * h);
      }
      MatrixN Cc = MatrixN::Zero(n, n);
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i)
            Cc(k, j) += 0.5 * (dM[i](k, j) + dM[j](k, i) - dM[k](i, j)) * x.qd[i];
      CHECK((Cc - C).norm() <= 1e-7 * (1.0 + C.norm()));
    }
  }
}

TEST_CASE("the Newton-Euler bias equals the Slotine-Li pass with v = qd and a = 0", "[model]") {
  VectorN bias, tau;
  at_random_states(14, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    bias_torque(f.m, f.params.layout, f.pi, ws, x.qd, bias);
    slotine_li_torque(f.m, f.params.layout, f.pi, ws, x.qd, x.qd, VectorN::Zero(f.m.dof()), tau);
    CHECK((bias - tau).norm() <= 1e-11 * (1.0 + tau.norm()));
  });
}

TEST_CASE("the Newton-Euler bias after a reference pass equals the full pass", "[model]") {
  VectorN bias, bias_reused;
  at_random_states(15, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    bias_torque(f.m, f.params.layout, f.pi, ws, x.qd, bias);
    // Poison the velocities the bias just left, so that only the reference pass can set them.
    for (auto& V : ws.V) V.setConstant(NAN);
    for (auto& V : ws.pV) V = {NAN, NAN, NAN};
    reference_pass(f.m, ws, x.qd, x.v, x.a);  // leaves the body velocities of x.qd (ws.V or pV)
    bias_torque_after_pass(f.m, f.params.layout, f.pi, ws, x.qd, bias_reused);
    CHECK((bias - bias_reused).norm() <= 1e-12 * (1.0 + bias.norm()));
  });
}

TEST_CASE("the bias reuses body velocities only when they are of its own q and q-dot", "[model]") {
  VectorN fresh, reused;
  at_random_states(17, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    Workspace clean(f.m);
    update_kinematics(f.m, clean, x.q);
    bias_torque(f.m, f.params.layout, f.pi, clean, x.v, fresh);
    // A reference pass of q̇ = x.qd left its velocities: a bias of another q̇ must not use them.
    reference_pass(f.m, ws, x.qd, x.v, x.a);
    CHECK(ws.velocities_are(x.qd));
    CHECK_FALSE(ws.velocities_are(x.v));
    bias_torque(f.m, f.params.layout, f.pi, ws, x.v, reused);
    CHECK((fresh - reused).norm() <= 1e-12 * (1.0 + fresh.norm()));
    CHECK_THROWS_AS(bias_torque_after_pass(f.m, f.params.layout, f.pi, ws, x.qd, reused),
                    std::logic_error);  // they are of x.v now
    // New kinematics forget them.
    update_kinematics(f.m, ws, x.q);
    CHECK_FALSE(ws.velocities_are(x.v));
  });
}

TEST_CASE("the mass-matrix Cholesky solves M x = b like Eigen's LLT and refuses indefinite M",
          "[model]") {
  VectorN x_ours;
  at_random_states(16, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    MatrixN M;
    mass_matrix(f.m, f.pi, ws, M);
    MassMatrixFactor factor(f.m.dof());
    REQUIRE(factor.compute(M));
    factor.solve(x.a, x_ours);
    const VectorN x_eigen = M.llt().solve(x.a);
    CHECK((x_ours - x_eigen).norm() <= 1e-11 * (1.0 + x_eigen.norm()));
    CHECK((M * x_ours - x.a).norm() <= 1e-10 * (1.0 + x.a.norm()));
    const MatrixN L = factor.lower().triangularView<Eigen::Lower>();
    CHECK((L * L.transpose() - M).norm() <= 1e-12 * M.norm());
    // Shift M by more than its smallest eigenvalue: no longer positive definite.
    const double lambda_min = Eigen::SelfAdjointEigenSolver<MatrixN>(M).eigenvalues()[0];
    const MatrixN indefinite = M - (lambda_min * 1.5) * MatrixN::Identity(f.m.dof(), f.m.dof());
    CHECK_FALSE(factor.compute(indefinite));
    CHECK_FALSE(factor.ok());
  });
}

TEST_CASE("the mass-matrix Cholesky gives the textbook loops' bits at every size", "[model]") {
  // mass_factor.cpp unrolls n ≤ 8 and loops over a runtime n above: every size must do the
  // same operations in the same order as the plain algorithm, so the results are bitwise equal
  // (and a chain's results do not depend on which kernel its size picks).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (int n = 1; n <= 12; ++n) {
    INFO("n = " << n);
    MatrixN B(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) B(i, j) = normal(rng);
    const MatrixN M = B * B.transpose() + 0.1 * MatrixN::Identity(n, n);
    VectorN b(n);
    for (int i = 0; i < n; ++i) b[i] = normal(rng);
    // The textbook Cholesky with reciprocal pivots, and its two substitutions.
    MatrixN L = MatrixN::Zero(n, n);
    VectorN inv(n), x = b;
    for (int j = 0; j < n; ++j) {
      double d = M(j, j);
      for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
      L(j, j) = std::sqrt(d);
      inv[j] = 1.0 / L(j, j);
      for (int i = j + 1; i < n; ++i) {
        double s = M(i, j);
        for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
        L(i, j) = s * inv[j];
      }
    }
    for (int i = 0; i < n; ++i) {
      double s = x[i];
      for (int k = 0; k < i; ++k) s -= L(i, k) * x[k];
      x[i] = s * inv[i];
    }
    for (int i = n - 1; i >= 0; --i) {
      double s = x[i];
      for (int k = i + 1; k < n; ++k) s -= L(k, i) * x[k];
      x[i] = s * inv[i];
    }
    MassMatrixFactor factor(n);
    REQUIRE(factor.compute(M));
    VectorN x_ours;
    factor.solve(b, x_ours);
    const MatrixN L_ours = factor.lower().triangularView<Eigen::Lower>();
    CHECK(L_ours == L);
    CHECK(x_ours == x);
    // Several columns at once are the columns one by one.
    MatrixN columns(n, 3);
    for (int c = 0; c < 3; ++c) columns.col(c) = (c + 1.0) * b;
    factor.solve_columns(columns.data(), 3);
    for (int c = 0; c < 3; ++c) {
      VectorN one;
      factor.solve((c + 1.0) * b, one);
      CHECK(columns.col(c) == one);
    }
    // M − s·1 is positive definite exactly for s below the smallest eigenvalue.
    const double lambda_min = Eigen::SelfAdjointEigenSolver<MatrixN>(M).eigenvalues()[0];
    CHECK(positive_definite_above(M, 0.99 * lambda_min));
    CHECK_FALSE(positive_definite_above(M, 1.01 * lambda_min));
    CHECK_FALSE(positive_definite_above(M, NAN));
    CHECK_FALSE(factor.compute(M - 1.01 * lambda_min * MatrixN::Identity(n, n)));
  }
}

TEST_CASE("forward dynamics inverts the equation of motion", "[model]") {
  VectorN qdd, tau;
  at_random_states(6, [&](const Fixture& f, Workspace& ws, const test::RandomState& x) {
    forward_dynamics(f.m, f.params.layout, f.pi, ws, x.qd, x.a, qdd);  // u − T_e := x.a
    slotine_li_torque(f.m, f.params.layout, f.pi, ws, x.qd, x.qd, qdd, tau);
    CHECK((tau - x.a).norm() <= 1e-9 * (1.0 + x.a.norm()));
  });
}

TEST_CASE("point Jacobians and their derivatives match finite differences", "[model]") {
  const double h = 1e-6;
  for (const char* name : test::kShippedModels) {
    Fixture f(name);
    Workspace ws(f.m);
    const int n = f.m.dof();
    std::mt19937_64 rng(7);
    Jacobian3 J, Jp, Jm, Jdot;
    for (int s = 0; s < 20; ++s) {
      const auto x = test::random_state(f.m, rng);
      for (const auto& cp : f.m.contact_points) {
        update_kinematics(f.m, ws, x.q);
        point_jacobian(f.m, ws, cp.body, cp.position, J);
        point_jacobian_derivative(f.m, ws, cp.body, cp.position, x.qd, Jdot);
        for (int i = 0; i < n; ++i) {
          VectorN e = VectorN::Zero(n);
          e[i] = h;
          update_kinematics(f.m, ws, x.q + e);
          const Vec3 pp = point_position(ws, cp.body, cp.position);
          update_kinematics(f.m, ws, x.q - e);
          const Vec3 pm = point_position(ws, cp.body, cp.position);
          CHECK((J.col(i) - (pp - pm) / (2 * h)).norm() <= 1e-8);
        }
        update_kinematics(f.m, ws, x.q + h * x.qd);
        point_jacobian(f.m, ws, cp.body, cp.position, Jp);
        update_kinematics(f.m, ws, x.q - h * x.qd);
        point_jacobian(f.m, ws, cp.body, cp.position, Jm);
        CHECK((Jdot - (Jp - Jm) / (2 * h)).norm() <= 1e-7 * (1.0 + Jdot.norm()));
      }
    }
  }
}

TEST_CASE("free motion without friction conserves energy", "[model]") {
  // RK4 at 1e-4 s over 2 s: the method's energy drift is far below the 1e-8 bound used.
  for (const char* name : test::kShippedModels) {
    Model m = load_model_file(test::model_path(name));
    for (auto& fr : m.friction) fr = Friction{};
    const ParameterLayout layout = make_parameter_layout(m);
    const ParamVector pi = standard_parameters(m, layout);
    Workspace ws(m);
    const int n = m.dof();
    std::mt19937_64 rng(8);
    auto x0 = test::random_state(m, rng);
    VectorN q = x0.q, qd = x0.qd, zero = VectorN::Zero(n);
    auto accel = [&](const VectorN& qq, const VectorN& vv) {
      VectorN out;
      update_kinematics(m, ws, qq);
      forward_dynamics(m, layout, pi, ws, vv, zero, out);
      return out;
    };
    auto energy = [&]() {
      update_kinematics(m, ws, q);
      return kinetic_energy(m, pi, ws, qd) + potential_energy(m, pi, ws);
    };
    const double E0 = energy();
    const double dt = 1e-4;
    double scale = 0;
    for (int step = 0; step < 20000; ++step) {
      const VectorN k1q = qd, k1v = accel(q, qd);
      const VectorN k2q = qd + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
      const VectorN k3q = qd + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
      const VectorN k4q = qd + dt * k3v, k4v = accel(q + dt * k3q, k4q);
      q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      update_kinematics(m, ws, q);
      scale = std::max(scale, kinetic_energy(m, pi, ws, qd));
    }
    INFO(name << ": E0 = " << E0 << ", E = " << energy());
    CHECK(std::abs(energy() - E0) <= 1e-8 * std::max(1.0, scale));
  }
}
