// The solver trace (sim::SolverTraceSink, rpbc simulate --solver-trace): one row per accepted
// step, consistent with the run's own statistics and CVODE's error test, and no effect on the run.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "io/solver_trace_csv.hpp"
#include "sim/simulate.hpp"
#include "sim_support.hpp"

using namespace rpbc;
using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {
struct Collect : sim::SolverTraceSink {
  std::vector<std::string> names;
  std::vector<sim::SolverStep> steps;
  void header(const std::vector<std::string>& state_names) override { names = state_names; }
  void step(const sim::SolverStep& s) override { steps.push_back(s); }
};
}  // namespace

TEST_CASE("a solver trace has every accepted step and leaves the run unchanged", "[sim]") {
  // 1.3 s: the first stride's touchdowns and lift-offs, the heel strike of the second.
  const auto spec = paper("low", {"/duration_s=1.3"});
  const sim::Experiment& e = spec.experiment;
  Collect trace;
  const sim::RunResult traced = sim::simulate(e, nullptr, nullptr, &trace);
  const sim::RunResult plain = sim::simulate(e);
  REQUIRE(traced.ok);
  // Tracing only reads the solver: the same steps and the same metrics, bit for bit.
  CHECK(traced.solver.steps == plain.solver.steps);
  CHECK(traced.solver.rhs_evals == plain.solver.rhs_evals);
  for (std::size_t j = 0; j < plain.joints.size(); ++j) {
    CHECK(traced.joints[j].peak_square_error == plain.joints[j].peak_square_error);
    CHECK(traced.joints[j].max_abs_torque == plain.joints[j].max_abs_torque);
  }
  CHECK(traced.energy_consumed_J == plain.energy_consumed_J);

  CHECK(trace.names == std::vector<std::string>{"q_hip", "q_thigh", "q_knee", "q_ankle", "dq_hip",
                                                "dq_thigh", "dq_knee", "dq_ankle", "z_knee",
                                                "z_ankle"});
  REQUIRE(static_cast<long>(trace.steps.size()) == traced.solver.steps);
  const int n = e.n_states();
  long roots = 0;
  for (std::size_t i = 0; i < trace.steps.size(); ++i) {
    const sim::SolverStep& s = trace.steps[i];
    INFO("step " << i << " at t = " << s.t);
    CHECK(s.details.step > 0);
    CHECK(s.details.order >= 1);
    CHECK(s.details.order <= 5);
    REQUIRE(s.details.limiting_state >= 0);
    REQUIRE(s.details.limiting_state < n);
    // CVODE accepts a step when the weighted RMS of its local error estimate is at most 1, so
    // no one state's weighted error exceeds √n.
    CHECK(s.details.limiting_weighted_error <= std::sqrt(static_cast<double>(n)) * (1 + 1e-12));
    roots += s.root ? 1 : 0;
    // No hold, schedule or digital controller here: the run's end is the only stop.
    CHECK(s.stop == (i + 1 == trace.steps.size()));
    if (i == 0) continue;
    const sim::SolverStep& before = trace.steps[i - 1];
    CHECK(s.t > before.t);
    CHECK(s.error_test_failures >= before.error_test_failures);
    CHECK(s.nonlinear_convergence_failures >= before.nonlinear_convergence_failures);
    // Every step starts where the one before ended (the driver reinitialises at each root and
    // stop there), so its size is the time between rows; one that found a root ends at the root.
    const double gap = s.t - before.t;
    if (s.root) {
      CHECK(gap <= s.details.step * (1 + 1e-9));
    } else {
      CHECK(gap == Approx(s.details.step).epsilon(1e-9));
    }
  }
  CHECK(trace.steps.back().t == traced.end_time_s);
  CHECK(trace.steps.back().error_test_failures == traced.solver.error_test_failures);
  CHECK(trace.steps.back().nonlinear_convergence_failures ==
        traced.solver.nonlinear_convergence_failures);
  long events = 0;
  for (const auto& c : traced.contacts) events += c.touchdowns + c.liftoffs;
  CHECK(events > 0);
  CHECK(roots == events);  // one root per step here: no two points cross in one step
  // The ankle's velocity, the loop's stiffest state (docs/integrator.md), limits the most steps.
  std::vector<long> limited(n, 0);
  for (const auto& s : trace.steps) ++limited[s.details.limiting_state];
  CHECK(std::max_element(limited.begin(), limited.end()) - limited.begin() == 7);  // dq_ankle
}

TEST_CASE("the solver trace CSV names the limiting state and leaves an unknown one empty", "[io]") {
  std::ostringstream out;
  io::SolverTraceCsv csv(out);
  csv.header({"q_hip", "dq_hip"});
  sim::SolverStep s;
  s.t = 0.25, s.details = {1e-3, 4, 1, 0.5}, s.error_test_failures = 3, s.root = true;
  csv.step(s);
  s.details.limiting_state = -1;  // CVODE gave no estimate
  s.root = false, s.stop = true;
  csv.step(s);
  CHECK(out.str() ==
        "t_s,step_s,order,limiting_state,limiting_weighted_error,error_test_failures,"
        "nonlinear_convergence_failures,root,stop\n"
        "0.25,0.001,4,dq_hip,0.5,3,0,1,0\n"
        "0.25,0.001,4,,,3,0,0,1\n");
}

TEST_CASE("simulate --solver-trace writes solver_trace.csv and a run without it removes it",
          "[cli]") {
  const fs::path out = cli_temp_dir() / "sim_trace";
  fs::remove_all(out);
  const std::string run =
      "simulate " + shell_quote(source_path("experiments/paper_low_impedance.json").string()) +
      " --quiet --set /duration_s=0.3 --set /output/timeseries=false --out " +
      shell_quote(out.string());
  const Run traced = run_rpbc(run + " --solver-trace");
  INFO(traced.err);
  REQUIRE(traced.exit_code == 0);
  const auto summary = nlohmann::json::parse(read_all(out / "summary.json"));
  const auto manifest = nlohmann::json::parse(read_all(out / "manifest.json"));
  CHECK(manifest["files"].contains("solver_trace.csv"));
  std::istringstream lines(read_all(out / "solver_trace.csv"));
  std::string line;
  std::getline(lines, line);
  CHECK(line.rfind("t_s,step_s,order,limiting_state,", 0) == 0);
  long rows = 0;
  while (std::getline(lines, line)) ++rows;
  const long steps = summary["solver"]["steps"].get<long>();
  CHECK(rows == steps);
  // scripts/solver_trace_summary.py reads it back: every step counted once, by its limiting state.
  const fs::path report = out.string() + ".summary.json";
  const std::string script =
      "/usr/bin/python3 " + shell_quote(source_path("scripts/solver_trace_summary.py").string()) +
      " " + shell_quote(out.string()) + " --json > " + shell_quote(report.string());
  REQUIRE(std::system(script.c_str()) == 0);
  const auto digest = nlohmann::json::parse(read_all(report));
  CHECK(digest["steps"] == steps);
  CHECK(digest["error_test_failures"] == summary["solver"]["error_test_failures"]);
  long by_state = 0;
  for (const auto& [name, n] : digest["steps_by_limiting_state"].items()) by_state += n.get<long>();
  CHECK(by_state == steps);
  // Forced again without the flag: the older trace is not left beside the new summary.
  REQUIRE(run_rpbc(run + " --force").exit_code == 0);
  CHECK_FALSE(fs::exists(out / "solver_trace.csv"));
  CHECK_FALSE(
      nlohmann::json::parse(read_all(out / "manifest.json"))["files"].contains("solver_trace.csv"));
}
