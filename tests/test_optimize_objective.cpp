// The optimiser's building blocks as identities: aggregates, the decision vector's unit box,
// scoring with failed members, and the constant schedule's objective equal to the constant
// controller's.
#include <catch2/catch.hpp>
#include <cmath>

#include "optimize/candidate_evaluation.hpp"
#include "optimize/objective.hpp"
#include "sim/simulate.hpp"
#include "spec/optimize_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;

namespace {
spec::LoadedSpec balanced(std::vector<std::string> sets = {}) {
  sets.push_back("/duration_s=1.0");
  return spec::load_experiment(test::source_path("experiments/optimize_balanced.json"), sets);
}
}  // namespace

TEST_CASE("mean, worst case and CVaR aggregate as defined", "[optimize]") {
  const std::vector<double> v{3, 1, 4, 1, 5, 9, 2, 6, 5, 3};
  CHECK(optimize::aggregate(optimize::Aggregate::Mean, 0.8, v) == Approx(3.9));
  CHECK(optimize::aggregate(optimize::Aggregate::Worst, 0.8, v) == 9);
  // CVaR at 80 %: the mean of the ⌈0.2·10⌉ = 2 largest.
  CHECK(optimize::aggregate(optimize::Aggregate::Cvar, 0.8, v) == Approx(7.5));
  CHECK(optimize::aggregate(optimize::Aggregate::Cvar, 0.0, v) == Approx(3.9));  // all: mean
  CHECK(optimize::aggregate(optimize::Aggregate::Cvar, 0.95, v) == 9);           // one: worst
  CHECK(optimize::aggregate(optimize::Aggregate::Cvar, 0.8, {2.5}) == 2.5);
}

TEST_CASE("the decision vector maps its bounds to the unit box and back", "[optimize]") {
  optimize::DecisionVector d;
  d.variables.push_back({0, 0, optimize::Field::Stiffness, 50, 5000, true, "k"});
  d.variables.push_back({0, 0, optimize::Field::Damping, -2, 6, false, "b"});
  for (double value : {50.0, 123.4, 5000.0})
    CHECK(d.from_unit(0, d.to_unit(0, value)) == Approx(value));
  CHECK(d.to_unit(0, 500) == Approx(0.5));  // geometric midpoint of [50, 5000]
  CHECK(d.to_unit(1, 2) == Approx(0.5));
  CHECK(d.from_unit(0, 0.0) == 50);  // the ends are the bounds exactly
  CHECK(d.from_unit(0, 1.0) == 5000);
  CHECK(d.from_unit(1, 1.5) == 6);  // clamped
}

TEST_CASE("a failed member is penalised, never a crash", "[optimize]") {
  auto spec = balanced();
  optimize::OptimizationPlan plan = spec::build_optimization(spec);
  plan.members.push_back(plan.members[0]);
  plan.member_failures.push_back("no physical plant in 51 draws");
  plan.member_samples = {0, 1};
  const auto values = plan.decision.values_of(*plan.base.controller.schedule);
  const auto outcome = optimize::evaluate_candidate(plan, values, 2);
  REQUIRE(outcome.size() == 2);
  CHECK(outcome[0].ok);
  CHECK_FALSE(outcome[1].ok);
  CHECK(outcome[1].failure == "non_physical_plant");
  const auto s = optimize::score(plan, outcome);
  CHECK_FALSE(s.ok);
  CHECK(s.failed_members == 1);
  CHECK_THAT(s.reason, Catch::Contains("member 1"));
  const double J0 = optimize::member_objective(plan.terms, outcome[0].raw.data());
  CHECK(s.objective == Approx((J0 + plan.failure_penalty) / 2));
  CHECK_FALSE(s.feasible);
}

TEST_CASE("the objective of the spec's constant schedule is the constant controller's",
          "[optimize]") {
  // optimize_balanced starts from the paper's low impedance: its J at the initial point is
  // that of paper_low_impedance's run, term by term.
  auto spec = balanced();
  optimize::OptimizationPlan plan = spec::build_optimization(spec);
  const auto values = plan.decision.values_of(*plan.base.controller.schedule);
  const auto outcome = optimize::evaluate_candidate(plan, values, 1);
  REQUIRE(outcome[0].ok);
  const auto paper =
      spec::load_experiment(test::source_path("experiments/paper_low_impedance.json"),
                            {"/duration_s=1.0", "/output/timeseries=false"});
  const sim::RunResult r = sim::simulate(paper.experiment);
  const auto& terms = plan.terms;
  double peak = 0;
  for (const auto& c : r.contacts) peak = std::max(peak, c.peak_normal_force_N);
  CHECK(outcome[0].raw[0] == peak);
  CHECK(outcome[0].raw[1] == r.joints[2].peak_square_error + r.joints[3].peak_square_error);
  CHECK(outcome[0].raw[2] == r.joints[2].energy_consumed_J + r.joints[3].energy_consumed_J);
  CHECK(terms[0].scale == 1000);
  // The per-joint energies add up to the run's total.
  double consumed = 0;
  for (const auto& j : r.joints) consumed += j.energy_consumed_J;
  CHECK(consumed == Approx(r.energy_consumed_J).epsilon(1e-12));
}

TEST_CASE("an ensemble's outcome does not depend on the thread count", "[optimize]") {
  auto spec = spec::load_experiment(test::source_path("experiments/optimize_robust.json"),
                                    {"/duration_s=0.5", "/optimize/ensemble/members=4"});
  const optimize::OptimizationPlan plan = spec::build_optimization(spec);
  REQUIRE(plan.members.size() == 4);
  auto values = plan.decision.values_of(*plan.base.controller.schedule);
  values[3] *= 1.5;
  const auto one = optimize::evaluate_candidate(plan, values, 1);
  const auto two = optimize::evaluate_candidate(plan, values, 3);
  for (std::size_t i = 0; i < one.size(); ++i) {
    REQUIRE(one[i].ok);
    CHECK(one[i].raw == two[i].raw);
  }
  // Common random numbers: member i is campaign sample i, not the spec's plant.
  CHECK(one[0].raw != one[1].raw);
}

TEST_CASE("optimize spec mistakes are user errors with the JSON path", "[optimize][spec]") {
  auto error = [](std::vector<std::string> sets) {
    return test::user_error_of([&] { spec::build_optimization(balanced(sets)); });
  };
  CHECK(error({"/optimize/variables/0/phases=[\"stanse\"]"}).pointer() ==
        "/optimize/variables/0/phases/0");
  CHECK(error({"/optimize/variables/0/joints=[\"hip\"]"}).pointer() ==
        "/optimize/variables/0/joints/0");
  CHECK(error({"/optimize/variables/2/upper=10"}).pointer() == "/optimize/variables/2/upper");
  // The spec's own value (knee k = 1000) outside the bounds.
  CHECK(error({"/optimize/variables/2/upper=500"}).pointer() == "/optimize/variables/2");
  CHECK(error({"/optimize/variables/2/lower=-1"}).pointer() == "/optimize/variables/2/lower");
  const auto algo = error({"/optimize/algorithm=\"LN_BOBYQ\""});
  CHECK(algo.pointer() == "/optimize/algorithm");
  CHECK_THAT(algo.message(), Catch::Contains("LN_BOBYQA"));
  CHECK_THAT(algo.message(), Catch::StartsWith("unknown NLopt algorithm"));  // pointer said once
  // With a constraint to pass on (without one there is nothing to refuse).
  const char* constraint =
      "/optimize/constraints=[{\"term\": {\"kind\": \"peak_contact_force\"}, \"max\": 1000}]";
  const auto local = error({"/optimize/algorithm=\"LN_AUGLAG_EQ\"", constraint});
  CHECK(local.pointer() == "/optimize/local_algorithm");
  CHECK_THAT(local.message(), Catch::StartsWith("\"LN_AUGLAG_EQ\" passes"));
  // An ε-constraint sweep's levels are constraints too, for a --pareto run only.
  const auto pareto_plan = spec::build_optimization(
      balanced({"/optimize/algorithm=\"LN_AUGLAG_EQ\"",
                "/optimize/pareto={\"objectives\": [{\"kind\": \"peak_contact_force\"}, "
                "{\"kind\": \"energy_consumed\"}]}"}));
  const auto swept = test::user_error_of([&] { spec::validate_for_run(pareto_plan, "spec.json"); });
  CHECK(swept.pointer() == "/optimize/local_algorithm");
  auto plain = pareto_plan;
  plain.pareto.reset();
  CHECK_NOTHROW(spec::validate_for_run(plain, "spec.json"));
  CHECK_NOTHROW(spec::build_optimization(balanced({"/optimize/algorithm=\"LN_AUGLAG_EQ\""})));
  CHECK(error({"/optimize/algorithm=\"LD_MMA\""}).pointer() == "/optimize/algorithm");
  CHECK(error({"/optimize/variables/3={\"joints\": [\"knee\"], \"fields\": [\"k\"], \"lower\": "
               "1, \"upper\": 9000}"})
            .pointer() == "/optimize/variables/3");  // listed twice
  const auto no_schedule = test::user_error_of([] {
    spec::build_optimization(spec::load_experiment(
        test::source_path("experiments/paper_low_impedance.json"),
        {"/optimize={\"variables\": [{\"joints\": [\"knee\"], \"fields\": [\"k\"], "
         "\"lower\": 1, \"upper\": 5000}], \"objective\": {\"terms\": [{\"kind\": "
         "\"peak_contact_force\"}]}}"}));
  });
  CHECK(no_schedule.pointer() == "/controller");
  CHECK_THAT(no_schedule.hint(), Catch::Contains("schedule"));
}
