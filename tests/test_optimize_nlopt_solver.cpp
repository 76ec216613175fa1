// The NLopt wrapper against analytic optima (Rosenbrock, Branin, a disc-constrained linear
// objective), and its own contracts: one evaluation per distinct point, the budget, repeatable
// seeds, cancellation, exceptions passed through unchanged, and option validation.
#include <nlopt.h>

#include <atomic>
#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimize/nlopt_solver.hpp"

using namespace rpbc::optimize;

namespace {

using Point = std::vector<double>;

double rosenbrock(const Point& x) {
  return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
}

// Global minimum 0.397887 at (−π, 12.275), (π, 2.275) and (9.42478, 2.475) on [−5,10]×[0,15].
double branin(const Point& x) {
  const double pi = M_PI, a = 1, b = 5.1 / (4 * pi * pi), c = 5 / pi, r = 6, s = 10,
               t = 1 / (8 * pi);
  return a * std::pow(x[1] - b * x[0] * x[0] + c * x[0] - r, 2) + s * (1 - t) * std::cos(x[0]) + s;
}
constexpr double kBraninMin = 0.397887357729739;

Evaluation unconstrained(double f) {
  return Evaluation{f, {}};
}

// Minimise x + y subject to x² + y² <= 1: the optimum is −√2 at (−1/√2, −1/√2).
Evaluation disc_problem(const Point& x) {
  return Evaluation{x[0] + x[1], {x[0] * x[0] + x[1] * x[1] - 1}};
}

bool same_bits(const Point& a, const Point& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

SolverOptions with(const std::string& algorithm, long budget) {
  SolverOptions o;
  o.algorithm = algorithm;
  o.max_evaluations = budget;
  return o;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST_CASE("local methods find the Rosenbrock minimum (1, 1) from (-1.2, 1)", "[optimize]") {
  const Point lower{-5, -5}, upper{5, 5}, x0{-1.2, 1};
  // Budgets with margin over what each method needs (232, 462, 31249 and 208 evaluations):
  // COBYLA's linear models creep along the curved valley.
  for (const auto& [name, budget] :
       std::vector<std::pair<std::string, long>>{{"LN_BOBYQA", 2000},
                                                 {"LN_SBPLX", 5000},
                                                 {"LN_COBYLA", 50000},
                                                 {"LN_NELDERMEAD", 5000}}) {
    INFO(name);
    SolverOptions o = with(name, budget);
    o.xtol_rel = 1e-10;
    o.ftol_abs = 1e-16;
    const SolverResult r = minimize(o, lower, upper, x0, 0,
                                    [](const Point& x) { return unconstrained(rosenbrock(x)); });
    CHECK(r.x_best[0] == Approx(1).margin(1e-4));
    CHECK(r.x_best[1] == Approx(1).margin(1e-4));
    CHECK(r.objective_best == Approx(0).margin(1e-8));
    CHECK(r.feasible);
    CHECK(r.evaluations <= budget);
    CHECK(r.nlopt_code > 0);
    CHECK(r.constraint_method == "none");
  }
}

TEST_CASE("global methods find the Branin global minimum 0.397887 within their budgets",
          "[optimize]") {
  const Point lower{-5, 0}, upper{10, 15}, x0{0, 7.5};
  struct Case {
    std::string name;
    long budget;
    double tolerance;
  };
  // Budgets and tolerances hold for seeds 1..20 (the worst of those 20 runs, in parentheses):
  // ESCH converges slowly and gets a loose tolerance.
  for (const Case& c : std::vector<Case>{{"GN_DIRECT_L", 1000, 1e-6},    // (< 1e-9)
                                         {"GN_CRS2_LM", 2000, 1e-6},     // (< 1e-9)
                                         {"GN_ISRES", 6000, 1e-3},       // (3.3e-5)
                                         {"GN_ESCH", 4000, 0.1},         // (6.6e-2)
                                         {"G_MLSL_LDS", 1000, 1e-6}}) {  // (< 1e-9)
    INFO(c.name);
    SolverOptions o = with(c.name, c.budget);
    o.local_algorithm = "LN_BOBYQA";
    const SolverResult r =
        minimize(o, lower, upper, x0, 0, [](const Point& x) { return unconstrained(branin(x)); });
    CHECK(r.objective_best == Approx(kBraninMin).margin(c.tolerance));
    CHECK(r.objective_best >= kBraninMin - 1e-9);  // never below the true minimum
    CHECK(r.evaluations <= c.budget);
  }
}

TEST_CASE("LN_COBYLA takes the disc constraint natively and reaches -sqrt(2)", "[optimize]") {
  SolverOptions o = with("LN_COBYLA", 2000);
  o.xtol_rel = 1e-10;
  const SolverResult r = minimize(o, {-2, -2}, {2, 2}, {0.5, 0.5}, 1, disc_problem);
  CHECK(r.constraint_method == "native");
  CHECK(r.feasible);
  CHECK(r.objective_best == Approx(-std::sqrt(2.0)).margin(1e-4));
  CHECK(r.x_best[0] == Approx(-1 / std::sqrt(2.0)).margin(1e-4));
  CHECK(r.x_best[1] == Approx(-1 / std::sqrt(2.0)).margin(1e-4));
  CHECK(r.max_violation <= o.constraint_tolerance);
}

TEST_CASE("LN_BOBYQA reaches -sqrt(2) on the disc through the augmented Lagrangian", "[optimize]") {
  const SolverOptions o = with("LN_BOBYQA", 3000);
  const SolverResult r = minimize(o, {-2, -2}, {2, 2}, {0.5, 0.5}, 1, disc_problem);
  CHECK(r.constraint_method == "augmented_lagrangian");
  CHECK(r.feasible);
  CHECK(r.max_violation <= o.constraint_tolerance);
  CHECK(r.objective_best == Approx(-std::sqrt(2.0)).margin(1e-4));
  CHECK(r.x_best[0] == Approx(-1 / std::sqrt(2.0)).margin(1e-4));
  CHECK(r.x_best[1] == Approx(-1 / std::sqrt(2.0)).margin(1e-4));
  CHECK(r.evaluations <= 3000);
}

TEST_CASE("GN_ISRES takes the disc constraint natively and gets near -sqrt(2)", "[optimize]") {
  const SolverResult r =
      minimize(with("GN_ISRES", 5000), {-2, -2}, {2, 2}, {0.5, 0.5}, 1, disc_problem);
  CHECK(r.constraint_method == "native");
  CHECK(r.feasible);
  CHECK(r.objective_best == Approx(-std::sqrt(2.0)).margin(1e-2));
  CHECK(r.objective_best >= -std::sqrt(2.0) - 1e-7);  // feasible points cannot beat the optimum
}

TEST_CASE("the same seed repeats the evaluated points bitwise and another seed changes them",
          "[optimize]") {
  for (const std::string name : {"GN_CRS2_LM", "GN_ISRES"}) {
    INFO(name);
    auto points_for = [&](std::uint64_t seed) {
      std::vector<Point> seen;
      SolverOptions o = with(name, 200);
      o.seed = seed;
      minimize(o, {-5, 0}, {10, 15}, {0, 7.5}, 0, [&](const Point& x) {
        seen.push_back(x);
        return unconstrained(branin(x));
      });
      return seen;
    };
    const auto a = points_for(42), b = points_for(42), c = points_for(43);
    REQUIRE(a.size() == b.size());
    bool all_same = true;
    for (std::size_t i = 0; i < a.size(); ++i) all_same = all_same && same_bits(a[i], b[i]);
    CHECK(all_same);
    bool any_differs = a.size() != c.size();
    for (std::size_t i = 0; i < std::min(a.size(), c.size()); ++i) {
      any_differs = any_differs || !same_bits(a[i], c[i]);
    }
    CHECK(any_differs);
  }
}

TEST_CASE("evaluate is never called twice in a row at the same point, with constraints too",
          "[optimize]") {
  // Two constraints: NLopt asks for the objective and each constraint separately, so without
  // the memo every point would be evaluated three times.
  auto two_constraints = [](const Point& x) {
    return Evaluation{x[0] + x[1], {x[0] * x[0] + x[1] * x[1] - 1, -x[0] - 0.9}};
  };
  for (const std::string name :
       {"LN_COBYLA", "LN_BOBYQA", "GN_ISRES", "GN_ORIG_DIRECT_L", "G_MLSL_LDS", "AUGLAG"}) {
    for (int m : {0, 2}) {
      INFO(name << " with " << m << " constraints");
      long calls = 0, repeats = 0;
      Point last;
      const SolverResult r =
          minimize(with(name, 300), {-2, -2}, {2, 2}, {0.5, 0.5}, m, [&](const Point& x) {
            ++calls;
            if (same_bits(x, last)) ++repeats;
            last = x;
            Evaluation e = two_constraints(x);
            if (m == 0) e.constraints.clear();
            return e;
          });
      CHECK(repeats == 0);
      CHECK(calls == r.evaluations);
      CHECK(r.evaluations > 10);
    }
  }
}

TEST_CASE("max_evaluations bounds the evaluations and reports MAXEVAL_REACHED", "[optimize]") {
  // GN_ORIG_DIRECT on its own overshoots NLopt's maxeval (127 evaluations for 100 in 2-D): the
  // wrapper's own count stops it.
  for (const std::string name : {"LN_BOBYQA", "LN_NELDERMEAD", "GN_CRS2_LM", "GN_ORIG_DIRECT",
                                 "GN_ORIG_DIRECT_L", "GN_DIRECT_L"}) {
    INFO(name);
    long calls = 0;
    const SolverResult r =
        minimize(with(name, 100), {-5, 0}, {10, 15}, {0, 7.5}, 0, [&](const Point& x) {
          ++calls;
          return unconstrained(rosenbrock(x));
        });
    CHECK(calls <= 100);
    CHECK(r.evaluations == calls);
    CHECK(r.code_name == "MAXEVAL_REACHED");
    CHECK(r.nlopt_code == 5);
    CHECK(r.message.find("max_evaluations") != std::string::npos);
  }
}

TEST_CASE("a cancel flag stops the run with FORCED_STOP and the best point so far", "[optimize]") {
  for (const std::string name : {"LN_SBPLX", "GN_ISRES", "G_MLSL", "LN_BOBYQA"}) {
    INFO(name);
    std::atomic<bool> cancel{false};
    std::vector<std::pair<Point, Evaluation>> seen;
    // LN_BOBYQA with a constraint runs under AUGLAG: the stop must reach its subsidiary.
    const int m = name == "LN_BOBYQA" ? 1 : 0;
    const SolverResult r = minimize(
        with(name, 1000), {-2, -2}, {2, 2}, {0.5, 0.5}, m,
        [&](const Point& x) {
          Evaluation e = disc_problem(x);
          e.objective += x[0] * x[0];
          if (m == 0) e.constraints.clear();
          seen.emplace_back(x, e);
          if (seen.size() == 15) cancel = true;
          return e;
        },
        &cancel);
    CHECK(r.evaluations == 15);
    CHECK(seen.size() == 15);
    CHECK(r.code_name == "FORCED_STOP");
    CHECK(r.nlopt_code == -5);
    // The best of what was seen: feasible first, then the lowest objective.
    std::size_t best = 0;
    auto feasible = [&](std::size_t i) {
      return seen[i].second.constraints.empty() || seen[i].second.constraints[0] <= 1e-8;
    };
    for (std::size_t i = 1; i < seen.size(); ++i) {
      if ((feasible(i) && !feasible(best)) ||
          (feasible(i) == feasible(best) &&
           seen[i].second.objective < seen[best].second.objective)) {
        best = i;
      }
    }
    REQUIRE(feasible(best));
    CHECK(same_bits(r.x_best, seen[best].first));
    CHECK(r.objective_best == seen[best].second.objective);
  }
}

TEST_CASE("a cancel flag set before the start evaluates nothing and returns x0", "[optimize]") {
  std::atomic<bool> cancel{true};
  long calls = 0;
  const SolverResult r = minimize(
      with("LN_BOBYQA", 100), {-2, -2}, {2, 2}, {0.5, 0.25}, 0,
      [&](const Point& x) {
        ++calls;
        return unconstrained(x[0]);
      },
      &cancel);
  CHECK(calls == 0);
  CHECK(r.evaluations == 0);
  CHECK(r.code_name == "FORCED_STOP");
  CHECK(r.x_best == Point{0.5, 0.25});
  CHECK(std::isnan(r.objective_best));
  CHECK_FALSE(r.feasible);
}

TEST_CASE("every algorithm survives a stop at its first point", "[optimize]") {
  // GN_ORIG_DIRECT reads an uninitialised index when force-stopped during its first point (seen
  // as a crash and under valgrind); the wrapper defers the stop to the next point.
  for (const auto& name : derivative_free_algorithms()) {
    for (int m : {0, 1}) {
      INFO(name << " with " << m << " constraints");
      SolverOptions o = with(name, 100);
      if (name.find("AUGLAG_EQ") != std::string::npos) o.local_algorithm = "LN_COBYLA";
      std::atomic<bool> cancel{false};
      const SolverResult r = minimize(
          o, {-2, -2}, {2, 2}, {0.5, 0.5}, m,
          [&](const Point& x) {
            cancel = true;
            Evaluation e = disc_problem(x);
            if (m == 0) e.constraints.clear();
            return e;
          },
          &cancel);
      CHECK(r.evaluations == 1);
      CHECK(r.code_name == "FORCED_STOP");
    }
  }
}

namespace {
struct SimulationFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};
}  // namespace

TEST_CASE("an exception from evaluate reaches the caller with its type and message", "[optimize]") {
  for (const std::string name : {"LN_BOBYQA", "LN_COBYLA", "GN_ORIG_DIRECT", "G_MLSL_LDS"}) {
    for (int m : {0, 1}) {
      for (long throw_at : {1L, 7L}) {
        INFO(name << " with " << m << " constraints, throwing at evaluation " << throw_at);
        long calls = 0;
        auto run = [&] {
          minimize(with(name, 100), {-2, -2}, {2, 2}, {0.5, 0.5}, m, [&](const Point& x) {
            if (++calls == throw_at) throw SimulationFailed("the simulation diverged");
            Evaluation e = disc_problem(x);
            if (m == 0) e.constraints.clear();
            return e;
          });
        };
        CHECK_THROWS_MATCHES(run(), SimulationFailed, Catch::Message("the simulation diverged"));
        CHECK(calls == throw_at);  // nothing is evaluated after the failure
      }
    }
  }
  // A plain std::runtime_error stays a std::runtime_error (NLopt's C++ wrapper would make any
  // callback exception its own nlopt failure).
  CHECK_THROWS_MATCHES(
      minimize(with("LN_SBPLX", 50), {0}, {1}, {0.5}, 0,
               [](const Point&) -> Evaluation { throw std::runtime_error("disk full"); }),
      std::runtime_error, Catch::Message("disk full"));
}

TEST_CASE("evaluate returning the wrong number of constraints is an invalid_argument",
          "[optimize]") {
  CHECK_THROWS_WITH(minimize(with("LN_COBYLA", 50), {-1, -1}, {1, 1}, {0, 0}, 2,
                             [](const Point& x) {
                               return Evaluation{x[0], {x[1]}};
                             }),
                    Catch::Contains("expected n_constraints = 2"));
}

TEST_CASE("an infeasible problem returns the least-violating point and says so", "[optimize]") {
  // c(x) = 1 + (x - 0.3)² > 0 everywhere: the least violation is at x = 0.3.
  const SolverResult r = minimize(with("LN_COBYLA", 300), {-1}, {1}, {0.9}, 1, [](const Point& x) {
    return Evaluation{-x[0], {1 + (x[0] - 0.3) * (x[0] - 0.3)}};
  });
  CHECK_FALSE(r.feasible);
  CHECK(r.max_violation == Approx(1).margin(1e-6));
  CHECK(r.x_best[0] == Approx(0.3).margin(1e-3));
  CHECK(r.message.find("no feasible point") != std::string::npos);
}

TEST_CASE("a feasible point beats every infeasible one whatever their objectives", "[optimize]") {
  // Minimise x subject to x >= 0.5 from x0 = -1: the infeasible start has the lowest objective.
  const SolverResult r = minimize(with("LN_COBYLA", 200), {-1}, {1}, {-1}, 1, [](const Point& x) {
    return Evaluation{x[0], {0.5 - x[0]}};
  });
  CHECK(r.feasible);
  CHECK(r.objective_best == Approx(0.5).margin(1e-6));
  CHECK(r.max_violation <= 1e-8);
}

TEST_CASE("among equally good points the earliest is kept", "[optimize]") {
  Point first;
  const SolverResult r =
      minimize(with("LN_NELDERMEAD", 30), {-1, -1}, {1, 1}, {0.25, -0.5}, 0, [&](const Point& x) {
        if (first.empty()) first = x;
        return unconstrained(7.0);
      });
  CHECK(r.evaluations > 5);
  CHECK(same_bits(r.x_best, first));
}

TEST_CASE("a NaN objective is the worst value: never the best, and no NLopt failure",
          "[optimize]") {
  // GN_DIRECT_L_RAND fails on this NaN region (NLopt FAILURE): the wrapper hands NLopt +inf.
  const SolverResult r = minimize(
      with("GN_DIRECT_L_RAND", 200), {-1, -1}, {1, 1}, {0, 0}, 0,
      [](const Point& x) { return unconstrained(x[0] > 0.5 ? std::nan("") : x[0] + x[1]); });
  CHECK(r.code_name == "MAXEVAL_REACHED");
  CHECK(r.objective_best == Approx(-2).margin(1e-2));
  CHECK(r.x_best[0] <= 0.5);
}

TEST_CASE("a NaN constraint value makes the point infeasible", "[optimize]") {
  const SolverResult r =
      minimize(with("GN_ISRES", 300), {-1, -1}, {1, 1}, {0, 0}, 1, [](const Point& x) {
        return Evaluation{x[0] + x[1], {x[0] < 0 ? std::nan("") : -1.0}};
      });
  CHECK(r.feasible);
  CHECK(r.x_best[0] >= 0);
}

TEST_CASE("validate rejects an unknown algorithm name with the closest valid one", "[optimize]") {
  SolverOptions o;
  o.algorithm = "LN_BOBYQ";
  const std::string m = message_of([&] { validate(o, 2, 0); });
  CHECK(m.find("algorithm") != std::string::npos);
  CHECK(m.find("did you mean \"LN_BOBYQA\"") != std::string::npos);
  o.algorithm = "LN_BOBYQA";
  o.local_algorithm = "LN_SBPLEX";
  const std::string l = message_of([&] { validate(o, 2, 0); });
  CHECK(l.find("local_algorithm") != std::string::npos);
  CHECK(l.find("did you mean \"LN_SBPLX\"") != std::string::npos);
}

TEST_CASE("validate rejects gradient-based algorithms", "[optimize]") {
  for (const std::string name : {"LD_MMA", "LD_LBFGS", "GD_STOGO", "LD_SLSQP", "GD_MLSL"}) {
    INFO(name);
    SolverOptions o;
    o.algorithm = name;
    const std::string m = message_of([&] { validate(o, 2, 0); });
    CHECK(m.find("gradient") != std::string::npos);
    CHECK(m.find(name) != std::string::npos);
  }
}

TEST_CASE("validate rejects the derivative-free methods that misbehave in NLopt 2.7.1",
          "[optimize]") {
  for (const auto& [name, reason] :
       std::vector<std::pair<std::string, std::string>>{{"LN_NEWUOA", "ignores the bounds"},
                                                        {"LN_NEWUOA_BOUND", "hangs"},
                                                        {"GN_AGS", "crashes"}}) {
    INFO(name);
    SolverOptions o;
    o.algorithm = name;
    const std::string m = message_of([&] { validate(o, 2, 0); });
    CHECK(m.find(reason) != std::string::npos);
    CHECK(m.find("LN_BOBYQA") != std::string::npos);
  }
}

TEST_CASE("minimize rejects x0 outside the bounds, lower >= upper and non-finite bounds",
          "[optimize]") {
  const SolverOptions o;
  auto f = [](const Point& x) { return unconstrained(x[0]); };
  auto fails = [&](const Point& lo, const Point& hi, const Point& x0) {
    return message_of([&] { minimize(o, lo, hi, x0, 0, f); });
  };
  CHECK(fails({0, 0}, {1, 1}, {0.5, 1.5}).find("x0[1]") != std::string::npos);
  // The numbers in full: a point just outside a bound does not print as the bound.
  CHECK(fails({0, 0}, {1, 1}, {0.5, 1.0000001}).find("x0[1] = 1.0000001 is outside [0, 1]") !=
        std::string::npos);
  CHECK(fails({0, 1}, {1, 1}, {0.5, 1}).find("lower[1] must be < upper[1]") != std::string::npos);
  CHECK(fails({2, 0}, {1, 1}, {1.5, 0.5}).find("lower[0] must be < upper[0]") != std::string::npos);
  CHECK(fails({std::nan(""), 0}, {1, 1}, {0.5, 0.5}).find("finite") != std::string::npos);
  CHECK(fails({0, 0}, {1, HUGE_VAL}, {0.5, 0.5}).find("finite") != std::string::npos);
  CHECK(fails({0, 0}, {1, 1}, {std::nan(""), 0.5}).find("x0[0]") != std::string::npos);
  CHECK(fails({0, 0}, {1, 1}, {0.5}).find("one size") != std::string::npos);
  CHECK(fails({}, {}, {}).find("variables") != std::string::npos);
}

TEST_CASE("validate rejects bad numbers and combinations that could not run", "[optimize]") {
  auto check = [](SolverOptions o, const std::string& expected, int n = 2, int m = 0) {
    INFO(expected);
    CHECK(message_of([&] { validate(o, n, m); }).find(expected) != std::string::npos);
  };
  SolverOptions o;
  CHECK_NOTHROW(validate(o, 2, 1));
  o.max_evaluations = -1;
  check(o, "max_evaluations");
  o = {};
  o.xtol_rel = std::nan("");
  check(o, "xtol_rel");
  o = {};
  o.constraint_tolerance = -1e-3;
  check(o, "constraint_tolerance");
  o = {};
  o.stopval = std::nan("");
  check(o, "stopval");
  o = {};
  o.algorithm = "GN_ISRES";
  o.max_evaluations = 0;
  o.xtol_rel = 1e-6;  // a global method does not stop on tolerances
  check(o, "max_evaluations and max_time_s");
  o = {};
  o.max_evaluations = 0;
  check(o, "no stop criterion");
  o = {};
  o.algorithm = "G_MLSL";
  o.local_algorithm = "GN_DIRECT";
  check(o, "local_algorithm");
  o.local_algorithm = "AUGLAG";
  check(o, "local_algorithm");
  o = {};
  o.algorithm = "AUGLAG_EQ";  // passes inequality constraints on to a local that must take them
  check(o, "LN_COBYLA", 2, 1);
  check(SolverOptions{}, "n_constraints", 2, -1);
}

TEST_CASE("the algorithm tables agree with NLopt", "[optimize]") {
  for (const auto& name : derivative_free_algorithms()) {
    INFO(name);
    CHECK(nlopt_algorithm_from_string(name.c_str()) >= 0);
    CHECK(name.rfind("LD_", 0) != 0);
    CHECK(name.rfind("GD_", 0) != 0);
  }
  CHECK(algorithm_supports_constraints("LN_COBYLA"));
  CHECK(algorithm_supports_constraints("GN_ISRES"));
  CHECK(algorithm_supports_constraints("GN_ORIG_DIRECT_L"));
  CHECK(algorithm_supports_constraints("AUGLAG"));
  CHECK_FALSE(algorithm_supports_constraints("LN_BOBYQA"));
  CHECK_FALSE(algorithm_supports_constraints("GN_DIRECT_L"));
  CHECK(algorithm_needs_local("G_MLSL_LDS"));
  CHECK(algorithm_needs_local("AUGLAG_EQ"));
  CHECK_FALSE(algorithm_needs_local("GN_CRS2_LM"));
}

TEST_CASE("every derivative-free algorithm runs a 2-D quadratic for 50 evaluations", "[optimize]") {
  const Point lower{-2, -1}, upper{3, 2};
  for (const auto& name : derivative_free_algorithms()) {
    for (int m : {0, 1}) {
      INFO(name << " with " << m << " constraints");
      SolverOptions o = with(name, 50);
      if (name.find("AUGLAG_EQ") != std::string::npos) o.local_algorithm = "LN_COBYLA";
      bool inside = true;
      SolverResult r;
      REQUIRE_NOTHROW(r = minimize(o, lower, upper, {1.5, 1.5}, m, [&](const Point& x) {
                        for (int i = 0; i < 2; ++i)
                          inside = inside && lower[i] <= x[i] && x[i] <= upper[i];
                        Evaluation e{std::pow(x[0] - 0.3, 2) + std::pow(x[1] - 0.6, 2), {}};
                        if (m == 1) e.constraints.push_back(x[0] + x[1] + 0.5);
                        return e;
                      }));
      CHECK(std::isfinite(r.objective_best));
      CHECK(r.evaluations >= 1);
      CHECK(r.evaluations <= 50);
      CHECK(r.nlopt_code > 0);
      CHECK(inside);
      CHECK(r.constraint_method == (m == 0 ? "none"
                                    : algorithm_supports_constraints(name)
                                        ? "native"
                                        : "augmented_lagrangian"));
    }
  }
}
