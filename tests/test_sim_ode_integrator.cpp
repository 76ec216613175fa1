#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "sim/ode_integrator.hpp"

using namespace rpbc::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

int decay_rhs(double, const double* x, double* xdot, void* ctx) {
  xdot[0] = -*static_cast<double*>(ctx) * x[0];
  return 0;
}

// x'' = -w^2 x as (x, v).
int oscillator_rhs(double, const double* x, double* xdot, void* ctx) {
  const double w = *static_cast<double*>(ctx);
  xdot[0] = x[1];
  xdot[1] = -w * w * x[0];
  return 0;
}

constexpr double kGravity = 9.81;
int ball_rhs(double, const double* x, double* xdot, void*) {
  xdot[0] = x[1];
  xdot[1] = -kGravity;
  return 0;
}
int ball_roots(double, const double* x, double* g, void*) {
  g[0] = x[0];
  return 0;
}

// Eigenvalues -1 (along (1,1)) and -1e5 (along (1,-1)).
int stiff_rhs(double, const double* x, double* xdot, void*) {
  const double a = 0.5 * (-1.0 - 1e5), b = 0.5 * (-1.0 + 1e5);
  xdot[0] = a * x[0] + b * x[1];
  xdot[1] = b * x[0] + a * x[1];
  return 0;
}

int failing_rhs(double t, const double* x, double* xdot, void*) {
  if (t > 1.0) return -1;
  xdot[0] = -x[0];
  return 0;
}

// Valid only for x >= 0: a too-large step overshoots into the NaN region.
int nan_if_negative_rhs(double, const double* x, double* xdot, void*) {
  xdot[0] = x[0] < 0 ? std::numeric_limits<double>::quiet_NaN() : -x[0];
  return 0;
}

int nan_rhs(double t, const double* x, double* xdot, void*) {
  xdot[0] = t > 1.0 ? std::numeric_limits<double>::quiet_NaN() : -x[0];
  return 0;
}

// Van der Pol, mu = 10: nonlinear and mildly stiff, so Jacobian reuse logic is exercised.
int vdp_rhs(double, const double* x, double* xdot, void*) {
  xdot[0] = x[1];
  xdot[1] = 10.0 * (1.0 - x[0] * x[0]) * x[1] - x[0];
  return 0;
}

OdeSystem make_system(int n, decltype(OdeSystem::rhs) rhs, void* ctx = nullptr) {
  OdeSystem s;
  s.n_states = n;
  s.rhs = rhs;
  s.context = ctx;
  return s;
}

// A ball in free fall (x, v) with its height as the root function, at rtol 1e-10.
OdeIntegrator falling_ball() {
  OdeSystem sys = make_system(2, ball_rhs);
  sys.n_roots = 1;
  sys.roots = ball_roots;
  OdeOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  return OdeIntegrator(sys, opt);
}

// x' = -λx from x(0) = 1.
OdeIntegrator decay_from_one(double* lambda, const OdeOptions& opt) {
  OdeIntegrator ode(make_system(1, decay_rhs, lambda), opt);
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  return ode;
}
// The same at rtol with atol 1e-14, which keeps the error relative all the way down.
OdeIntegrator decay_from_one(double* lambda, double rtol) {
  OdeOptions opt;
  opt.rtol = rtol;
  opt.atol = 1e-14;
  return decay_from_one(lambda, opt);
}

}  // namespace

TEST_CASE("ode: exponential decay matches exp(-lambda t) to 10 rtol per unit of lambda t",
          "[ode]") {
  // CVODE controls the local error; the global relative error of a decay grows ~linearly with
  // lambda t (measured: 3 rtol per unit at rtol 1e-6, 5 at 1e-8), hence 10 rtol max(1, lambda t).
  double lambda = 2.0;
  for (double rtol : {1e-6, 1e-8}) {
    OdeOptions opt;
    opt.rtol = rtol;
    opt.atol = 1e-14;  // keep the test relative all the way down to exp(-10)
    OdeIntegrator ode(make_system(1, decay_rhs, &lambda), opt);
    const double x0 = 1.0;
    ode.reset(0.0, &x0);
    for (int k = 1; k <= 10; ++k) {
      const double t = 0.5 * k;
      const AdvanceResult r = ode.advance(t);
      REQUIRE(r.status == AdvanceStatus::Reached);
      REQUIRE(r.t == t);
      REQUIRE(ode.statistics().current_time <= t);  // the stop time: never integrates past t_out
      const double exact = std::exp(-lambda * t);
      CHECK(std::abs(ode.state()[0] - exact) <= 10 * rtol * std::max(1.0, lambda * t) * exact);
    }
  }
}

TEST_CASE("ode: harmonic oscillator conserves energy over 10 periods (BDF and Adams)", "[ode]") {
  double w = 2 * kPi;
  for (OdeMethod method : {OdeMethod::Bdf, OdeMethod::Adams}) {
    OdeOptions opt;
    opt.method = method;
    opt.rtol = 1e-10;
    opt.atol = 1e-12;
    OdeIntegrator ode(make_system(2, oscillator_rhs, &w), opt);
    const double x0[2] = {1.0, 0.0};
    ode.reset(0.0, x0);
    REQUIRE(ode.advance(10.0).status == AdvanceStatus::Reached);
    const double* x = ode.state();
    const double e0 = 0.5 * w * w, e = 0.5 * (x[1] * x[1] + w * w * x[0] * x[0]);
    INFO((method == OdeMethod::Bdf ? "BDF" : "Adams")
         << " steps " << ode.statistics().steps << " relative energy error " << (e - e0) / e0);
    // Global error grows ~linearly with the number of steps: 1e4 rtol over ~1e3-1e4 steps.
    CHECK(std::abs(e - e0) <= 1e-6 * e0);
    CHECK(std::abs(x[0] - 1.0) <= 1e-6);
  }
}

TEST_CASE("ode: bouncing ball touchdowns are located and reported as falling", "[ode]") {
  OdeIntegrator ode = falling_ball();
  const double h0 = 10.0, restitution = 0.8;
  const double x0[2] = {h0, 0.0};
  ode.reset(0.0, x0);

  const double t1 = std::sqrt(2 * h0 / kGravity);
  AdvanceResult r = ode.advance(10.0);
  REQUIRE(r.status == AdvanceStatus::Root);
  CHECK(std::abs(r.t - t1) <= 1e-9);
  CHECK(ode.time() == r.t);
  REQUIRE(ode.root_directions().size() == 1);
  CHECK(ode.root_directions()[0] == -1);

  // Bounce: height exactly 0 (the interpolated value may be -1e-15, which would be an immediate
  // spurious rising root), velocity reversed and damped.
  const double v1 = -ode.state()[1];
  const double x1[2] = {0.0, restitution * v1};
  ode.reinit(r.t, x1);
  const double t2 = r.t + 2 * restitution * v1 / kGravity;
  r = ode.advance(10.0);
  REQUIRE(r.status == AdvanceStatus::Root);
  CHECK(std::abs(r.t - t2) <= 1e-9);
  CHECK(ode.root_directions()[0] == -1);
  CHECK(ode.statistics().reinits == 1);

  // Without a further bounce the ball falls through the floor and reaches t_out.
  r = ode.advance(t2 + 0.1);
  CHECK(r.status == AdvanceStatus::Reached);
  CHECK(ode.root_directions()[0] == 0);
}

TEST_CASE("ode: stiff linear system is cheap with BDF, expensive with Adams", "[ode]") {
  long steps[2] = {0, 0};
  for (OdeMethod method : {OdeMethod::Bdf, OdeMethod::Adams}) {
    OdeOptions opt;
    opt.method = method;
    opt.rtol = 1e-6;
    opt.atol = 1e-10;
    opt.max_steps_per_output = 10000000;
    OdeIntegrator ode(make_system(2, stiff_rhs), opt);
    const double x0[2] = {2.0, 0.0};  // excites both modes
    ode.reset(0.0, x0);
    REQUIRE(ode.advance(10.0).status == AdvanceStatus::Reached);
    steps[method == OdeMethod::Bdf ? 0 : 1] = ode.statistics().steps;
    CHECK(ode.state()[0] == Approx(std::exp(-10.0)).epsilon(1e-4));
  }
  WARN("stiff system to t = 10: BDF " << steps[0] << " steps, Adams " << steps[1] << " steps");
  CHECK(steps[0] < 1000);
}

TEST_CASE("ode: unrecoverable RHS failure gives Failed with a reason", "[ode]") {
  OdeIntegrator ode(make_system(1, failing_rhs), OdeOptions{});
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  const AdvanceResult r = ode.advance(5.0);
  REQUIRE(r.status == AdvanceStatus::Failed);
  INFO(r.reason);
  CHECK_THAT(r.reason, Catch::Contains("right-hand side"));
  CHECK(r.t <= 1.0 + 1e-12);
  CHECK(ode.time() == r.t);
}

TEST_CASE("ode: a tiny step budget gives Failed with too much work", "[ode]") {
  double lambda = 1.0;
  OdeOptions opt;
  opt.max_steps_per_output = 5;
  OdeIntegrator ode = decay_from_one(&lambda, opt);
  const AdvanceResult r = ode.advance(100.0);
  REQUIRE(r.status == AdvanceStatus::Failed);
  INFO(r.reason);
  CHECK_THAT(r.reason, Catch::Contains("CV_TOO_MUCH_WORK") && Catch::Contains("5 steps"));
  CHECK(ode.statistics().steps == 5);
}

TEST_CASE("ode: a NaN right-hand side gives Failed mentioning non-finite", "[ode]") {
  OdeIntegrator ode(make_system(1, nan_rhs), OdeOptions{});
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  REQUIRE(ode.advance(0.5).status == AdvanceStatus::Reached);
  const AdvanceResult r = ode.advance(5.0);
  REQUIRE(r.status == AdvanceStatus::Failed);
  INFO(r.reason << " after " << ode.statistics().steps << " steps");
  CHECK_THAT(r.reason, Catch::Contains("non-finite"));
  CHECK(std::isfinite(ode.state()[0]));  // the state is the last good one
}

TEST_CASE("ode: a NaN from an overshooting step is recovered by a smaller step", "[ode]") {
  OdeOptions opt;
  opt.initial_step = 5.0;  // the BDF predictor x0 + h f(x0) = -4 evaluates the RHS at x < 0
  OdeIntegrator ode(make_system(1, nan_if_negative_rhs), opt);
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  const AdvanceResult r = ode.advance(3.0);
  INFO(r.reason);
  REQUIRE(r.status == AdvanceStatus::Reached);
  CHECK(ode.state()[0] == Approx(std::exp(-3.0)).epsilon(1e-4));
  CHECK(ode.statistics().nonlinear_convergence_failures > 0);
}

TEST_CASE("ode: statistics accumulate across reinit and reset clears them", "[ode]") {
  double lambda = 1.0;
  OdeIntegrator ode(make_system(1, decay_rhs, &lambda), OdeOptions{});
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  REQUIRE(ode.advance(1.0).status == AdvanceStatus::Reached);
  const OdeStatistics first = ode.statistics();
  CHECK(first.steps > 0);
  CHECK(first.rhs_evals > 0);

  const double x1 = 2.0 * ode.state()[0];  // a jump
  ode.reinit(1.0, &x1);
  REQUIRE(ode.advance(2.0).status == AdvanceStatus::Reached);
  const OdeStatistics both = ode.statistics();
  CHECK(both.steps > first.steps);
  CHECK(both.rhs_evals > first.rhs_evals);
  CHECK(both.linear_setups >= first.linear_setups);
  CHECK(both.reinits == 1);
  CHECK(both.current_time >= 2.0);

  ode.reset(0.0, &x0);
  CHECK(ode.statistics().steps == 0);
  CHECK(ode.statistics().reinits == 0);
}

TEST_CASE("ode: reset then advance is bit-identical to a fresh integrator", "[ode]") {
  auto run = [](OdeIntegrator& ode, double x0a) {
    const double x0[2] = {x0a, 0.0};
    ode.reset(0.0, x0);
    std::vector<double> out;
    for (int k = 1; k <= 20; ++k) {
      REQUIRE(ode.advance(1.0 * k).status == AdvanceStatus::Reached);
      out.insert(out.end(), ode.state(), ode.state() + 2);
    }
    return out;
  };
  OdeIntegrator reused(make_system(2, vdp_rhs), OdeOptions{});
  const std::vector<double> first = run(reused, 2.0);
  run(reused, -1.5);  // dirty the internal state (history, Jacobian, step size)
  const std::vector<double> again = run(reused, 2.0);
  const long steps_again = reused.statistics().steps;

  OdeIntegrator fresh(make_system(2, vdp_rhs), OdeOptions{});
  const std::vector<double> reference = run(fresh, 2.0);
  CHECK(again == reference);  // exact comparison on purpose
  CHECK(first == reference);
  CHECK(steps_again == fresh.statistics().steps);

  OdeIntegrator moved(std::move(fresh));  // user_data lives on the heap: moves are safe
  CHECK(run(moved, 2.0) == reference);
}

TEST_CASE("ode: one step at a time, read anywhere inside the step, stopped exactly at t_stop",
          "[ode]") {
  double lambda = 2.0;
  const double rtol = 1e-8;
  OdeIntegrator ode = decay_from_one(&lambda, rtol);
  double t_prev = 0;
  int steps = 0;
  for (;;) {
    const AdvanceResult r = ode.step(0.1, 2.0);
    REQUIRE(r.status != AdvanceStatus::Failed);
    REQUIRE(r.t > t_prev);
    REQUIRE(r.t <= 2.0);
    ++steps;
    // Inside the step, x and ẋ come from one polynomial: x ≈ e^{-λt} and ẋ ≈ −λx.
    for (double f : {0.25, 0.5, 1.0}) {
      const double t = t_prev + f * (r.t - t_prev);
      double x = 0, xdot = 0;
      REQUIRE(ode.interpolate(t, &x, &xdot));
      const double exact = std::exp(-lambda * t);
      CHECK(std::abs(x - exact) <= 10 * rtol * std::max(1.0, lambda * t) * exact);
      CHECK(std::abs(xdot + lambda * exact) <= 1e-4 * lambda * exact);
    }
    t_prev = r.t;
    if (r.status == AdvanceStatus::Stopped) break;
    REQUIRE(r.status == AdvanceStatus::Reached);
  }
  CHECK(t_prev == 2.0);  // the stop time itself, not one rounded near it
  CHECK(ode.state()[0] == Approx(std::exp(-lambda * 2.0)).epsilon(1e-6));
  CHECK(ode.statistics().steps == steps);
  CHECK(ode.statistics().current_time == 2.0);  // never past t_stop
  // Outside the last step the polynomial is not defined: refused, not extrapolated.
  double x = 0;
  CHECK_FALSE(ode.interpolate(0.5 * t_prev, &x, nullptr));
  CHECK(std::isnan(x));
}

TEST_CASE("ode: step reports the first root inside a step, as advance does", "[ode]") {
  OdeIntegrator ode = falling_ball();
  const double x0[2] = {10.0, 0.0};
  ode.reset(0.0, x0);
  AdvanceResult r;
  do {
    r = ode.step(10.0, 10.0);
  } while (r.status == AdvanceStatus::Reached);
  REQUIRE(r.status == AdvanceStatus::Root);
  CHECK(std::abs(r.t - std::sqrt(2 * 10.0 / kGravity)) <= 1e-9);
  CHECK(ode.root_directions()[0] == -1);
  CHECK(std::abs(ode.state()[0]) <= 1e-9);
}

TEST_CASE("ode: step fails as too much work after max_steps_per_output towards one output",
          "[ode]") {
  double lambda = 1.0;
  OdeOptions opt;
  opt.max_steps_per_output = 5;
  OdeIntegrator ode = decay_from_one(&lambda, opt);
  for (int i = 0; i < 5; ++i) REQUIRE(ode.step(100.0, 1000.0).status == AdvanceStatus::Reached);
  const AdvanceResult r = ode.step(100.0, 1000.0);
  REQUIRE(r.status == AdvanceStatus::Failed);
  CHECK(r.kind == "too_much_work");
  CHECK_THAT(r.reason, Catch::Contains("more than 5 steps before t = 100"));
  // A new pending output starts a new count.
  CHECK(ode.step(200.0, 1000.0).status == AdvanceStatus::Reached);
}

TEST_CASE("ode: a restart continues from the given state with a fresh history, counted apart",
          "[ode]") {
  double lambda = 2.0;
  const double rtol = 1e-8;
  OdeIntegrator ode = decay_from_one(&lambda, rtol);
  REQUIRE(ode.advance(0.5).status == AdvanceStatus::Reached);
  const double x_half = ode.state()[0];
  ode.restart(0.5, &x_half);
  CHECK(ode.statistics().restarts == 1);
  CHECK(ode.statistics().reinits == 0);
  REQUIRE(ode.advance(1.0).status == AdvanceStatus::Reached);
  CHECK(std::abs(ode.state()[0] - std::exp(-lambda)) <= 20 * rtol * std::exp(-lambda));
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  CHECK(ode.statistics().restarts == 0);
}

TEST_CASE("ode: declared kinematic rows are eliminated and give the same solution", "[ode]") {
  // Van der Pol as (x, v) with x' = v: the Newton matrix's first row is [1, −γ] under CVODE's
  // difference quotient too (x' depends on v alone), so every setup takes the elimination.
  OdeOptions opt;
  opt.rtol = 1e-8;
  opt.atol = 1e-10;
  OdeSystem declared = make_system(2, vdp_rhs);
  declared.kinematic_rows = 1;
  OdeIntegrator eliminating(declared, opt), whole(make_system(2, vdp_rhs), opt);
  const double x0[2] = {2.0, 0.0};
  eliminating.reset(0.0, x0);
  whole.reset(0.0, x0);
  REQUIRE(eliminating.advance(20.0).status == AdvanceStatus::Reached);
  REQUIRE(whole.advance(20.0).status == AdvanceStatus::Reached);
  const OdeStatistics& s = eliminating.statistics();
  CHECK(s.linear_setups > 10);
  CHECK(s.linear_setups_eliminated == s.linear_setups);
  CHECK(whole.statistics().linear_setups_eliminated == 0);
  // Both solve the same Newton systems to rounding: the trajectories agree to the tolerance.
  for (int i = 0; i < 2; ++i)
    CHECK(std::abs(eliminating.state()[i] - whole.state()[i]) <=
          1e-5 * (1.0 + std::abs(whole.state()[i])));
  // reset() starts the count afresh.
  eliminating.reset(0.0, x0);
  CHECK(eliminating.statistics().linear_setups_eliminated == 0);
}

TEST_CASE("ode: kinematic rows must lie in [0, n/2]", "[ode]") {
  for (int k : {-1, 2}) {
    OdeSystem sys = make_system(3, vdp_rhs);
    sys.kinematic_rows = k;
    CHECK_THROWS_AS(OdeIntegrator(sys, OdeOptions{}), std::invalid_argument);
  }
}

namespace {
// Two decoupled decays, rates 1 and 3.
int two_decays_rhs(double, const double* x, double* xdot, void*) {
  xdot[0] = -x[0];
  xdot[1] = -3 * x[1];
  return 0;
}
}  // namespace

TEST_CASE("ode: last_step_details names the state whose error test is the tighter", "[ode]") {
  // An atol of 1 makes a state's error weight ~1 and its weighted error negligible: the other
  // state, held to 1e-12, then sets every step.
  for (int tight : {0, 1}) {
    OdeOptions opt;
    opt.rtol = 1e-3;
    opt.atol_per_state = {tight == 0 ? 1e-12 : 1.0, tight == 1 ? 1e-12 : 1.0};
    OdeIntegrator ode(make_system(2, two_decays_rhs, nullptr), opt);
    const double x0[2] = {1.0, 1.0};
    ode.reset(0.0, x0);
    double t_before = 0;
    int highest_order = 0;
    for (int k = 0; k < 40; ++k) {
      const AdvanceResult r = ode.step(10.0, 10.0);
      REQUIRE(r.status == AdvanceStatus::Reached);
      const StepDetails d = ode.last_step_details();
      INFO("tight state " << tight << ", step " << k);
      CHECK(d.limiting_state == tight);
      CHECK(d.limiting_weighted_error > 0);
      CHECK(d.limiting_weighted_error <= std::sqrt(2.0) * (1 + 1e-12));
      CHECK(d.step == Approx(r.t - t_before).epsilon(1e-12));  // the step just taken
      highest_order = std::max(highest_order, d.order);
      t_before = r.t;
    }
    CHECK(highest_order > 1);
  }
}

TEST_CASE("ode: interpolation sums CVODE's polynomial itself with CVodeGetDky's bits", "[ode]") {
  // Two systems, each under BDF and Adams, read at five points of every step (one of them
  // without ẋ): Van der Pol (orders up to 5 under BDF) across a stop and a reinit, and an
  // oscillator with a root at each zero crossing, reinitialised there as rpbc's driver does (a
  // root step's samples are read before the reinit). With every read compared against
  // CVodeGetDky none differs, and an integrator that compares only each order's first read
  // returns the same bits from its own sums.
  double w = 2 * kPi;
  OdeSystem vdp = make_system(2, vdp_rhs), oscillator = make_system(2, oscillator_rhs, &w);
  oscillator.n_roots = 1;
  oscillator.roots = ball_roots;  // g = x[0]
  for (const OdeSystem* sys : {&vdp, &oscillator}) {
    for (OdeMethod method : {OdeMethod::Bdf, OdeMethod::Adams}) {
      OdeOptions opt;
      opt.method = method;
      opt.rtol = 1e-8;
      opt.atol = 1e-10;
      OdeIntegrator checked(*sys, opt), fast(*sys, opt);
      checked.compare_every_interpolation(true);
      std::vector<double> read_checked, read_fast;
      int max_order = 0, roots = 0;
      for (OdeIntegrator* ode : {&checked, &fast}) {
        std::vector<double>& out = ode == &checked ? read_checked : read_fast;
        const double x0[2] = {sys == &vdp ? 2.0 : 1.0, 0.0};
        ode->reset(0.0, x0);
        double t_prev = 0;
        bool stopped_once = false;
        roots = 0;
        for (;;) {
          const AdvanceResult r = ode->step(3.0, stopped_once ? 3.0 : 1.5);
          REQUIRE(r.status != AdvanceStatus::Failed);
          max_order = std::max(max_order, ode->last_step_details().order);
          for (double f : {0.1, 0.4, 0.7, 0.95, 1.0}) {
            double x[2], xdot[2];
            REQUIRE(ode->interpolate(t_prev + f * (r.t - t_prev), x, xdot));
            out.insert(out.end(), {x[0], x[1], xdot[0], xdot[1]});
          }
          double x[2];
          REQUIRE(ode->interpolate(t_prev + 0.5 * (r.t - t_prev), x, nullptr));
          out.insert(out.end(), {x[0], x[1]});
          t_prev = r.t;
          if (r.status == AdvanceStatus::Reached) continue;
          if (r.status == AdvanceStatus::Stopped && stopped_once) break;
          stopped_once = stopped_once || r.status == AdvanceStatus::Stopped;
          roots += r.status == AdvanceStatus::Root;
          const std::vector<double> state(ode->state(), ode->state() + 2);
          ode->reinit(r.t, state.data());
        }
      }
      INFO((sys == &vdp ? "Van der Pol, " : "oscillator, ")
           << (method == OdeMethod::Bdf ? "BDF" : "Adams") << ", highest order " << max_order
           << ", " << roots << " roots");
      CHECK(max_order >= 4);
      CHECK(roots == (sys == &vdp ? 0 : 6));  // zeros at t = 0.25, 0.75, …, 2.75
      const auto& c = checked.interpolation_counts();
      const auto& f = fast.interpolation_counts();
      CHECK(c.mismatches == 0);
      CHECK(c.own == 0);
      CHECK(c.compared == c.cvode);  // each CVodeGetDky read shows the vectors its sum needs
      CHECK(f.mismatches == 0);
      CHECK(f.cvode <= max_order);  // the first read at each order
      CHECK(f.own + f.cvode == c.cvode);
      REQUIRE(read_fast.size() == read_checked.size());
      CHECK(std::memcmp(read_fast.data(), read_checked.data(),
                        sizeof(double) * read_fast.size()) == 0);  // bit for bit
    }
  }
}

TEST_CASE("ode: after a failed step, interpolation goes through CVodeGetDky", "[ode]") {
  // A failed call may leave CVODE's history rescaled to a step it did not take, so the own sum
  // (which reads the last step's order and size) must not serve it.
  OdeIntegrator ode(make_system(1, failing_rhs), OdeOptions{});
  const double x0 = 1.0;
  ode.reset(0.0, &x0);
  double t_prev = 0;
  AdvanceResult r;
  for (;;) {
    r = ode.step(2.0, 2.0);
    if (r.status == AdvanceStatus::Failed) break;
    REQUIRE(r.status == AdvanceStatus::Reached);
    double x = 0, xdot = 0;
    REQUIRE(ode.interpolate(0.5 * (t_prev + r.t), &x, &xdot));
    t_prev = r.t;
  }
  const auto before = ode.interpolation_counts();
  REQUIRE(before.own > 0);
  double x = 0, xdot = 0;
  ode.interpolate(t_prev, &x, &xdot);  // CVODE decides what it can read
  CHECK(ode.interpolation_counts().own == before.own);
  CHECK(ode.interpolation_counts().cvode == before.cvode + 1);
}
