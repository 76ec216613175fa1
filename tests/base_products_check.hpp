#pragma once
// The base products (model::base_regressor_transpose_times, base_regressor_rows,
// base_torque_from_pass, base_mass_matrix) against the standard route they replace, to the bit, at
// random states and random base vectors.
#include <catch2/catch.hpp>
#include <random>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/regressor.hpp"
#include "test_support.hpp"

namespace rpbc::test {

inline void check_base_products(const model::Model& m, const model::Parameterization& params,
                                std::mt19937_64& rng, int states) {
  using namespace rpbc::model;
  Workspace ws(m);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  const int p = params.base.size();
  ParamVector w_standard, w_base;
  VectorN tau_standard, tau_base;
  for (int s = 0; s < states; ++s) {
    INFO("state " << s);
    const auto x = random_state(m, rng);
    ParamVector theta(p);
    for (int k = 0; k < p; ++k) theta[k] = uniform(rng);
    const ParamVector pi = standard_from_base(params.base, params.layout, theta);
    update_kinematics(m, ws, x.q);
    // M first: the products below would leave θ's body parameters in the workspace.
    MatrixN M_standard, M_base;
    mass_matrix(m, pi, ws, M_standard);
    base_mass_matrix(m, params, theta, ws, M_base);
    REQUIRE(M_base.rows() == m.dof());
    REQUIRE(M_base.cols() == m.dof());
    CHECK((M_base.array() == M_standard.array()).all());
    reference_pass(m, ws, x.qd, x.v, x.a);
    regressor_transpose_times(m, params.layout, ws, x.qd, x.a, w_standard);  // r = a: any vector
    base_regressor_transpose_times(m, params, ws, x.qd, x.a, w_base);
    REQUIRE(w_base.size() == p);
    for (int k = 0; k < p; ++k) {
      INFO("base column " << k);
      CHECK(w_base[k] == w_standard[params.base.independent[k]]);
    }
    // Y_b row by row against Yᵀe_j's independent entries.
    RegressorMatrix Y_rows;
    base_regressor_rows(m, params, ws, x.qd, true, Y_rows);
    REQUIRE(Y_rows.rows() == m.dof());
    REQUIRE(Y_rows.cols() == p);
    for (int j = 0; j < m.dof(); ++j) {
      VectorN unit = VectorN::Zero(m.dof());
      unit[j] = 1;
      regressor_transpose_times(m, params.layout, ws, x.qd, unit, w_standard);
      for (int k = 0; k < p; ++k) {
        INFO("row " << j << " base column " << k);
        CHECK(Y_rows(j, k) == w_standard[params.base.independent[k]]);
      }
    }
    for (const TorqueTerms terms : {TorqueTerms{}, TorqueTerms{false, true},
                                    TorqueTerms{true, false}, TorqueTerms{false, false}}) {
      INFO("gravity " << terms.gravity << " friction " << terms.friction);
      torque_from_pass(m, params.layout, pi, ws, x.qd, tau_standard, terms);
      base_torque_from_pass(m, params, theta, ws, x.qd, tau_base, terms);
      REQUIRE(tau_base.size() == m.dof());
      for (int j = 0; j < m.dof(); ++j) CHECK(tau_base[j] == tau_standard[j]);
    }
  }
}

}  // namespace rpbc::test
