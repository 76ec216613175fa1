// The paper's plant perturbation: exact norm, seeded, physical.
#include <catch2/catch.hpp>

#include "campaign/perturbation.hpp"
#include "campaign/random.hpp"
#include "model/model_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

TEST_CASE("perturbed plants have the exact norm, are physical and repeatable", "[campaign]") {
  const auto m = model::load_model_file(test::model_path("prosthesis_test_robot"));
  const auto p = model::make_parameterization(m);
  const ParamVector theta0 =
      model::base_from_standard(p.base, model::standard_parameters(m, p.layout));
  int redraws = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    campaign::PerturbationSpec spec;
    spec.seed = seed;
    const auto a = campaign::draw_perturbed_plant(m, p, theta0, spec);
    const auto b = campaign::draw_perturbed_plant(m, p, theta0, spec);
    REQUIRE(a.physical);
    CHECK((a.theta - theta0).norm() == Approx(0.1 * theta0.norm()).epsilon(1e-12));
    CHECK(a.theta == b.theta);
    CHECK(campaign::physical_violation(m, p, theta0, a.theta).empty());
    for (int k = 0; k < theta0.size(); ++k)
      if (theta0[k] == 0) CHECK(a.theta[k] == 0);  // scaled_gaussian keeps zeros
    redraws += a.redraws;
  }
  // The model card: about 13 % of scaled-Gaussian draws are not physical.
  CHECK(redraws > 0);
  CHECK(redraws < 20);
}

TEST_CASE("a plant with negative inertia is rejected", "[campaign]") {
  const auto m = model::load_model_file(test::model_path("prosthesis_test_robot"));
  const auto p = model::make_parameterization(m);
  const ParamVector theta0 =
      model::base_from_standard(p.base, model::standard_parameters(m, p.layout));
  ParamVector bad = theta0;
  bad[9] = -0.01;  // ankle.Izz
  CHECK_FALSE(campaign::physical_violation(m, p, theta0, bad).empty());
}

TEST_CASE("sample streams depend only on the master seed and the index", "[campaign]") {
  auto a = campaign::RandomStream::for_sample(42, 7), b = campaign::RandomStream::for_sample(42, 7);
  auto c = campaign::RandomStream::for_sample(42, 8);
  const double xa = a.normal(), xb = b.normal(), xc = c.normal();
  CHECK(xa == xb);
  CHECK(xa != xc);
  campaign::RandomStream u(1);
  double mean = 0, var = 0;
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    const double x = u.normal();
    mean += x / N;
    var += x * x / N;
  }
  CHECK(std::abs(mean) < 0.03);
  CHECK(std::abs(var - 1) < 0.05);
}
