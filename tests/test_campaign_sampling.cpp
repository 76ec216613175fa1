// Campaign samples: each perturbation model's promise, streams independent of the work split,
// and failure isolation in the runner.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <map>
#include <random>

#include "campaign/campaign_runner.hpp"
#include "campaign/sample_draw.hpp"
#include "campaign/sample_runner.hpp"
#include "campaign/samples_file.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "spec/campaign_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

namespace {
spec::LoadedCampaign paper_campaign(std::vector<std::string> sets) {
  sets.push_back("/duration_s=0.3");
  sets.push_back("/output/impedance_fit_start_s=0.1");
  const auto spec =
      spec::load_experiment(test::source_path("experiments/paper_low_impedance.json"), sets);
  return spec::build_campaign(spec);
}

double min_mass_eigenvalue(const sim::Experiment& e, const ParamVector& pi, std::mt19937_64& rng) {
  model::Workspace ws(e.model);
  MatrixN M;
  double lowest = INFINITY;
  for (int s = 0; s < 50; ++s) {
    const auto st = test::random_state(e.model, rng);
    model::update_kinematics(e.model, ws, st.q);
    model::mass_matrix(e.model, pi, ws, M);
    lowest = std::min(
        lowest,
        Eigen::SelfAdjointEigenSolver<MatrixN>(M, Eigen::EigenvaluesOnly).eigenvalues().minCoeff());
  }
  return lowest;
}
}  // namespace

TEST_CASE("physical perturbations never give an indefinite mass matrix", "[campaign]") {
  // Gaussian, 30 %: far tails included; every accepted plant is a rigid-body chain.
  const auto c = paper_campaign({"/campaign/perturbation/model=physical",
                                 "/campaign/perturbation/distribution=gaussian",
                                 "/campaign/perturbation/relative=0.3"});
  const auto& plan = c.plan;
  REQUIRE_FALSE(plan.layout.factors.empty());
  std::mt19937_64 rng(3);
  int accepted = 0;
  for (long i = 0; i < 300; ++i) {
    const auto d = campaign::draw_sample(plan.base, plan.uncertainty, plan.seed, i);
    if (!d.physical) continue;
    ++accepted;
    CHECK(min_mass_eigenvalue(plan.base, d.plant.pi, rng) > 0);
    // π is the plant's physical standard vector, and Θ = K π.
    CHECK((model::base_from_standard(plan.base.params.base, d.plant.pi) - d.plant.theta).norm() <=
          1e-12 * d.plant.theta.norm());
    CHECK(d.factors.size() == plan.layout.factors.size());
  }
  CHECK(accepted == 300);
}

TEST_CASE("each perturbation model keeps its promise", "[campaign]") {
  SECTION("paper: exact norm") {
    const auto c = paper_campaign({});
    const auto& th0 = c.plan.base.controller.theta0;
    for (long i = 0; i < 30; ++i) {
      const auto d = campaign::draw_sample(c.plan.base, c.plan.uncertainty, 1, i);
      REQUIRE(d.physical);
      CHECK((d.plant.theta - th0).norm() == Approx(0.1 * th0.norm()).epsilon(1e-12));
    }
  }
  SECTION("base, uniform: every parameter within ±p") {
    const auto c = paper_campaign({"/campaign/perturbation/model=base"});
    const auto& th0 = c.plan.base.controller.theta0;
    for (long i = 0; i < 100; ++i) {
      const auto d = campaign::draw_sample(c.plan.base, c.plan.uncertainty, 1, i);
      REQUIRE(d.physical);
      for (int k = 0; k < th0.size(); ++k)
        CHECK(std::abs(d.plant.theta[k] - th0[k]) <= 0.1 * std::abs(th0[k]) * (1 + 1e-12));
    }
  }
  SECTION("environment: the belt within ±p, recorded as factors") {
    const auto c = paper_campaign({"/campaign/environment/stiffness_relative=0.2",
                                   "/campaign/environment/belt_speed_relative=0.1"});
    const auto& belt0 = c.plan.base.environment.belt;
    const auto& names = c.plan.layout.factors;
    REQUIRE(names[names.size() - 2] == "environment/stiffness");
    for (long i = 0; i < 50; ++i) {
      const auto d = campaign::draw_sample(c.plan.base, c.plan.uncertainty, 1, i);
      const double ds = d.belt.stiffness_N_per_m / belt0.stiffness_N_per_m - 1;
      CHECK(std::abs(ds) <= 0.2);
      CHECK(ds == Approx(d.factors[names.size() - 2]).epsilon(1e-12));
      CHECK(d.belt.friction_coefficient == belt0.friction_coefficient);
    }
  }
}

TEST_CASE("a sample's draw depends on the master seed and its index only", "[campaign]") {
  const auto c = paper_campaign({"/campaign/perturbation/model=physical"});
  std::vector<campaign::SampleDraw> forward, backward(20);
  for (long i = 0; i < 20; ++i)
    forward.push_back(campaign::draw_sample(c.plan.base, c.plan.uncertainty, 99, i));
  for (long i = 19; i >= 0; --i)
    backward[i] = campaign::draw_sample(c.plan.base, c.plan.uncertainty, 99, i);
  for (long i = 0; i < 20; ++i) {
    CHECK(forward[i].seed == backward[i].seed);
    CHECK(forward[i].plant.theta == backward[i].plant.theta);
  }
  CHECK(forward[0].plant.theta != forward[1].plant.theta);
  CHECK(campaign::draw_sample(c.plan.base, c.plan.uncertainty, 98, 0).plant.theta !=
        forward[0].plant.theta);
}

TEST_CASE("the runner delivers in index order for any thread count, and isolates failures",
          "[campaign]") {
  const auto c = paper_campaign({});
  auto run = [&](int threads, bool inject) {
    campaign::RunOptions o;
    o.threads = threads;
    if (inject)
      o.evaluate = [&](long i, const std::atomic<bool>* cancel) {
        if (i == 3) throw std::runtime_error("injected fault");
        return campaign::run_sample(c.plan, i, cancel);
      };
    std::vector<std::string> rows;
    const auto outcome = campaign::run_samples(
        c.plan, 2, 10, o, [&](const auto& r) { rows.push_back(campaign::format_sample_row(r)); });
    CHECK(outcome.next_index == 10);
    CHECK_FALSE(outcome.interrupted);
    return rows;
  };
  const auto one = run(1, false), two = run(2, false), three = run(3, false);
  CHECK(one == two);
  CHECK(one == three);
  REQUIRE(one.size() == 8);
  CHECK(one[0].rfind("2,", 0) == 0);

  const auto faulty = run(2, true);
  REQUIRE(faulty.size() == 8);
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    if (k == 1) {
      CHECK(faulty[k].find(",failed,internal_error,internal error: injected fault,") !=
            std::string::npos);
    } else {
      CHECK(faulty[k] == one[k]);  // the others are untouched
    }
  }
}

TEST_CASE("a stop request ends the run with a complete prefix", "[campaign]") {
  const auto c = paper_campaign({});
  std::atomic<bool> stop{false};
  campaign::RunOptions o;
  o.threads = 2;
  o.stop = &stop;
  long delivered = 0;
  const auto outcome = campaign::run_samples(c.plan, 0, 1000, o, [&](const auto& r) {
    CHECK(r.index == delivered);
    if (++delivered == 5) stop = true;
  });
  CHECK(outcome.interrupted);
  CHECK(outcome.next_index == delivered);
  CHECK(delivered >= 5);
  CHECK(delivered < 1000);
}
