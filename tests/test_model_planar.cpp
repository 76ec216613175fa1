// The planar dynamics passes (planar.hpp) against the spatial ones they replace, term by term,
// at random states of every shipped planar model.
#include <catch2/catch.hpp>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/model_loader.hpp"
#include "model/regressor.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::model;

namespace {
constexpr int kStates = 50;
constexpr double kTol = 1e-12;  // relative; both paths round differently, nothing else

bool close(const VectorN& a, const VectorN& b) {
  return (a - b).norm() <= kTol * (1.0 + b.norm());
}
}  // namespace

TEST_CASE("planar chains are recognised and the spatial 3-DOF arm is not", "[model][planar]") {
  CHECK(load_model_file(test::model_path("prosthesis_test_robot")).planar.enabled);
  CHECK(load_model_file(test::model_path("prosthesis_test_robot_springs")).planar.enabled);
  CHECK(load_model_file(test::model_path("planar_2link")).planar.enabled);
  CHECK_FALSE(load_model_file(test::model_path("spatial_3dof")).planar.enabled);
}

TEST_CASE("the planar passes equal the spatial ones at random states", "[model][planar]") {
  for (const char* name : test::kShippedModels) {
    const Model planar_model = load_model_file(test::model_path(name));
    if (!planar_model.planar.enabled) continue;
    Model spatial_model = planar_model;
    spatial_model.planar = planar::Structure{};  // the same chain through the spatial passes
    const Parameterization params = make_parameterization(planar_model);
    const ParamVector pi = standard_parameters(planar_model, params.layout);
    Workspace wp(planar_model), wsp(spatial_model);
    std::mt19937_64 rng(21);
    for (int s = 0; s < kStates; ++s) {
      INFO(name << " state " << s);
      const auto x = test::random_state(planar_model, rng);
      update_kinematics(planar_model, wp, x.q);
      update_kinematics(spatial_model, wsp, x.q);
      MatrixN Mp, Ms;
      mass_matrix(planar_model, pi, wp, Mp);
      mass_matrix(spatial_model, pi, wsp, Ms);
      CHECK((Mp - Ms).norm() <= kTol * Ms.norm());
      VectorN tp, ts;
      slotine_li_torque(planar_model, params.layout, pi, wp, x.qd, x.v, x.a, tp);
      slotine_li_torque(spatial_model, params.layout, pi, wsp, x.qd, x.v, x.a, ts);
      CHECK(close(tp, ts));
      bias_torque(planar_model, params.layout, pi, wp, x.qd, tp);
      bias_torque(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
      gravity_torque(planar_model, params.layout, pi, wp, tp);
      gravity_torque(spatial_model, params.layout, pi, wsp, ts);
      CHECK(close(tp, ts));
      // One forward pass, then Yᵀr, Y·π and the bias reusing its velocities, as the control law.
      reference_pass(planar_model, wp, x.qd, x.v, x.a);
      reference_pass(spatial_model, wsp, x.qd, x.v, x.a);
      ParamVector wpl, wsl;
      regressor_transpose_times(planar_model, params.layout, wp, x.qd, x.a, wpl);
      regressor_transpose_times(spatial_model, params.layout, wsp, x.qd, x.a, wsl);
      CHECK((wpl - wsl).norm() <= kTol * (1.0 + wsl.norm()));
      torque_from_pass(planar_model, params.layout, pi, wp, x.qd, tp);
      torque_from_pass(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
      bias_torque_after_pass(planar_model, params.layout, pi, wp, x.qd, tp);
      bias_torque_after_pass(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
    }
  }
}

TEST_CASE("the planar Y transpose r equals the full regressor's transpose times r",
          "[model][planar]") {
  for (const char* name : test::kShippedModels) {
    const Model m = load_model_file(test::model_path(name));
    if (!m.planar.enabled) continue;
    const Parameterization params = make_parameterization(m);
    Workspace ws(m);
    std::mt19937_64 rng(22);
    RegressorMatrix Y;
    ParamVector w;
    for (int s = 0; s < kStates; ++s) {
      INFO(name << " state " << s);
      const auto x = test::random_state(m, rng);
      update_kinematics(m, ws, x.q);
      standard_regressor(m, params.layout, ws, x.qd, x.v, x.a, Y);  // spatial, by columns
      reference_pass(m, ws, x.qd, x.v, x.a);
      regressor_transpose_times(m, params.layout, ws, x.qd, x.a, w);  // r := x.a
      const ParamVector expected = Y.transpose() * x.a;
      CHECK((w - expected).norm() <= 1e-10 * (1.0 + expected.norm()));
    }
  }
}
