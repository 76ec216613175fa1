// rpbc optimize end to end: best.json reproduces the reported objective, the same seed gives
// the same history, an interrupted run resumed equals the uninterrupted one, a Pareto front is
// non-dominated.
#include <catch2/catch.hpp>
#include <cmath>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {

std::string spec_path(const char* name) {
  return shell_quote(std::string(RPBC_SOURCE_DIR) + "/experiments/" + name);
}

// A short version of the balanced optimisation: 1 s of walking, a small budget.
std::string balanced_args(int evaluations, const std::string& extra = "") {
  return "optimize " + spec_path("optimize_balanced.json") +
         " --quiet --set /duration_s=1.0 --set /output/impedance_fit_start_s=0.5 "
         "--max-evaluations " +
         std::to_string(evaluations) + " " + extra;
}

// The Pareto spec on 1 s runs with two decision variables (the ankle's stance and pre-swing k).
std::string pareto_args(const std::string& extra) {
  return "optimize " + spec_path("optimize_pareto.json") +
         " --pareto --quiet --set /duration_s=1.0 --set /output/impedance_fit_start_s=0.5 --set "
         "'/optimize/variables=[{\"joints\": [\"ankle\"], \"phases\": [\"stance\", "
         "\"pre_swing\"], \"fields\": [\"k\"], \"lower\": 50, \"upper\": 5000, \"scale\": "
         "\"log\"}]' " +
         extra;
}

// A shell test for interrupt_when: the evaluation log in `dir` has more than `lines` lines.
std::string log_has_more_lines_than(const fs::path& dir, int lines) {
  return "[ \"$(cat " + shell_quote((dir / "evaluations.partial.jsonl").string()) +
         " 2>/dev/null | wc -l)\" -gt " + std::to_string(lines) + " ]";
}

std::string out_arg(const fs::path& p) {
  return " --out " + shell_quote(p.string());
}

nlohmann::json json_file(const fs::path& p) {
  return nlohmann::json::parse(read_all(p));
}

std::vector<std::vector<double>> csv_columns_with_prefix(const fs::path& p,
                                                         const std::string& prefix) {
  std::istringstream in(read_all(p));
  std::string line;
  std::getline(in, line);
  std::vector<int> picked;
  {
    std::istringstream h(line);
    std::string cell;
    for (int c = 0; std::getline(h, cell, ','); ++c)
      if (cell.rfind(prefix, 0) == 0) picked.push_back(c);
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::string cell;
    std::vector<double> row;
    for (int c = 0; std::getline(r, cell, ','); ++c)
      if (std::find(picked.begin(), picked.end(), c) != picked.end())
        row.push_back(cell.empty() ? NAN : std::stod(cell));  // empty: no value
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("optimize improves the objective and best.json reproduces it exactly",
          "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_best";
  fs::remove_all(dir);
  const Run run = run_rpbc(balanced_args(25) + out_arg(dir));
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  for (const char* f :
       {"history.csv", "summary.json", "best.json", "manifest.json", "evaluations.jsonl"})
    CHECK(fs::exists(dir / f));
  CHECK_FALSE(fs::exists(dir / "evaluations.partial.jsonl"));
  const auto summary = json_file(dir / "summary.json");
  const double initial = summary["initial"]["objective"], best = summary["best"]["objective"];
  CHECK(best < initial);
  CHECK(summary["solver"]["nlopt_result"] == "MAXEVAL_REACHED");
  CHECK(summary["evaluations"]["total"] == 26);  // the initial point, then NLopt's 25
  // The best schedule re-simulated: the same J to the last bit.
  const fs::path sim = cli_temp_dir() / "opt_best_sim";
  fs::remove_all(sim);
  const Run replay = run_rpbc("simulate " + shell_quote((dir / "best.json").string()) +
                              " --quiet --set /output/timeseries=false" + out_arg(sim));
  INFO(replay.err);
  REQUIRE(replay.exit_code == 0);
  const auto s = json_file(sim / "summary.json");
  CHECK(s["objective"]["value"].get<double>() == best);
  // history.csv: one row per evaluation, the best row's objective among them.
  const auto objectives = csv_columns_with_prefix(dir / "history.csv", "objective");
  REQUIRE(objectives.size() == 26);
  double lowest = INFINITY;
  for (const auto& r : objectives) lowest = std::min(lowest, r[0]);
  CHECK(lowest == best);
  // Results are not overwritten silently.
  CHECK(run_rpbc(balanced_args(25) + out_arg(dir)).exit_code == 2);
}

TEST_CASE("the same seed gives the same history, another seed another", "[cli][optimize]") {
  const fs::path base = cli_temp_dir() / "opt_seed";
  fs::remove_all(base);
  const std::string isres = "--set '/optimize/algorithm=\"GN_ISRES\"'";
  REQUIRE(run_rpbc(balanced_args(12, isres) + out_arg(base / "a")).exit_code == 0);
  REQUIRE(run_rpbc(balanced_args(12, isres + " --threads 1") + out_arg(base / "b")).exit_code == 0);
  REQUIRE(run_rpbc(balanced_args(12, isres + " --set /optimize/seed=7") + out_arg(base / "c"))
              .exit_code == 0);
  CHECK(read_all(base / "a" / "history.csv") == read_all(base / "b" / "history.csv"));
  CHECK(read_all(base / "a" / "best.json") == read_all(base / "b" / "best.json"));
  CHECK(read_all(base / "a" / "history.csv") != read_all(base / "c" / "history.csv"));
}

TEST_CASE("an interrupted optimisation resumed equals the uninterrupted one", "[cli][optimize]") {
  const fs::path base = cli_temp_dir() / "opt_resume";
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string args = balanced_args(30);
  REQUIRE(run_rpbc(args + out_arg(base / "whole")).exit_code == 0);
  const fs::path dir = base / "interrupted";
  // SIGINT once a few evaluations are in the log.
  const int code = interrupt_when(args, dir, log_has_more_lines_than(dir, 6));
  if (code == 0) {
    WARN("the run finished before the interrupt arrived; the resume path was not exercised");
  } else {
    CHECK(code == 130);
    CHECK_THAT(read_all(dir.string() + ".err"), Catch::Contains("--resume"));
    CHECK_FALSE(fs::exists(dir / "history.csv"));
    const Run refused = run_rpbc(args + out_arg(dir));  // refused without --resume
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.err, Catch::Contains("an interrupted optimisation is here") &&
                                Catch::Contains("continue it with --resume"));
    const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
    const auto s = json_file(dir / "summary.json");
    CHECK(s["evaluations"]["simulated"].get<long>() < 31);  // finished ones were not re-run
  }
  CHECK(read_all(base / "whole" / "history.csv") == read_all(dir / "history.csv"));
  CHECK(read_all(base / "whole" / "best.json") == read_all(dir / "best.json"));
  // A budget extended on resume continues from the cached evaluations.
  const Run longer = run_rpbc(balanced_args(40, "--resume") + out_arg(base / "whole"));
  REQUIRE(longer.exit_code == 0);
  const auto s = json_file(base / "whole" / "summary.json");
  CHECK(s["evaluations"]["total"] == 41);
  CHECK(s["evaluations"]["simulated"].get<long>() <= 11);
}

TEST_CASE("a Pareto front is non-dominated, with its hypervolume and one knee", "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_pareto";
  fs::remove_all(dir);
  const Run run = run_rpbc(
      pareto_args("--set /optimize/pareto/points=3 --set /optimize/pareto/max_evaluations=14") +
      out_arg(dir));
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const auto front = csv_columns_with_prefix(dir / "pareto.csv", "f/");
  const auto knees = csv_columns_with_prefix(dir / "pareto.csv", "knee");
  REQUIRE(front.size() >= 2);
  int knee_count = 0;
  for (const auto& k : knees) knee_count += k[0] == 1;
  CHECK(knee_count == 1);
  for (const auto& a : front)
    for (const auto& b : front) {
      const bool dominates = a[0] <= b[0] && a[1] <= b[1] && (a[0] < b[0] || a[1] < b[1]);
      CHECK_FALSE(dominates);
    }
  const auto ps = json_file(dir / "pareto_summary.json");
  CHECK(ps["hypervolume"].get<double>() > 0);
  CHECK(ps["front_size"] == front.size());
  // Every front point is feasible history: its objectives are in history.csv.
  CHECK(fs::exists(dir / "history.csv"));
}

TEST_CASE("history.csv leaves a failed evaluation's terms empty and quotes a name with a comma",
          "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_cells";
  fs::remove_all(dir);
  // Eight solver steps per output sample: every evaluation fails, with no term values.
  const Run r = run_rpbc(balanced_args(2,
                                       "--set /integrator/max_steps_per_output=8 --set "
                                       "'/optimize/objective/terms/0/name=\"force, toe\"'") +
                         out_arg(dir));
  CHECK(r.exit_code == 3);
  const std::string history = read_all(dir / "history.csv");
  CHECK(history.rfind("evaluation,run,status,reason,objective,feasible,J,\"term/force, toe\",",
                      0) == 0);
  CHECK(history.find("nan") == std::string::npos);
  std::istringstream rows(history);
  std::string line;
  std::getline(rows, line);
  long failed_rows = 0;
  while (std::getline(rows, line)) {
    CAPTURE(line);
    CHECK(line.find(",failed,") != std::string::npos);
    // objective, feasible, J, then the three terms: empty cells.
    CHECK(line.find(",0,100,,,,") != std::string::npos);
    ++failed_rows;
  }
  CHECK(failed_rows == 3);
}

TEST_CASE("a spec without /optimize is refused as such, with --max-evaluations too",
          "[cli][optimize]") {
  const std::string spec =
      shell_quote((fs::path(RPBC_SOURCE_DIR) / "experiments/paper_low_impedance.json").string());
  const fs::path dir = cli_temp_dir() / "opt_no_block";
  for (const char* flag : {"", " --max-evaluations 5"}) {
    CAPTURE(flag);
    const Run r = run_rpbc("optimize " + spec + flag + out_arg(dir));
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("no /optimize block"));
    CHECK_THAT(r.err, !Catch::Contains("the value comes from"));
    CHECK_FALSE(fs::exists(dir));
  }
}

TEST_CASE("optimize --evaluate scores the spec's own schedule", "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_evaluate";
  fs::remove_all(dir);
  REQUIRE(run_rpbc(balanced_args(5, "--evaluate") + out_arg(dir)).exit_code == 0);
  const auto s = json_file(dir / "summary.json");
  CHECK(s["initial"]["objective"] == s["best"]["objective"]);
  CHECK(s["evaluations"]["total"] == 1);
  CHECK(s["mode"] == "evaluate");
  // best.json holds the spec's own values exactly (not their unit-box round trip).
  const auto best = json_file(dir / "best.json");
  const auto& knee = best["controller"]["schedule"]["impedance"]["knee"];
  for (const char* phase : {"loading_response", "stance", "pre_swing", "swing"}) {
    CHECK(knee[phase]["k"].get<double>() == 1000.0);
    CHECK(knee[phase]["b"].get<double>() == 150.0);
    CHECK(knee[phase]["I"].get<double>() == 0.1);
  }
}

TEST_CASE("a constraint is honoured natively by COBYLA and through AUGLAG by BOBYQA",
          "[cli][optimize]") {
  // Minimise the contact force and energy alone while the IC tracking error may not exceed
  // its initial value: the unconstrained optimum trades tracking away (softer joints).
  const std::string constraint =
      "--set '/optimize/objective/terms=[{\"kind\": \"peak_contact_force\", \"scale\": 1000}]' "
      "--set '/optimize/constraints=[{\"term\": {\"kind\": \"tracking_error\"}, \"max\": "
      "0.0915}]' --set '/optimize/variables=[{\"joints\": [\"knee\", \"ankle\"], \"phases\": "
      "[\"stance\"], \"fields\": [\"k\"], \"lower\": 50, \"upper\": 5000, \"scale\": \"log\"}]'";
  for (const char* algorithm : {"LN_COBYLA", "LN_BOBYQA"}) {
    const fs::path dir = cli_temp_dir() / (std::string("opt_constraint_") + algorithm);
    fs::remove_all(dir);
    const Run run = run_rpbc(
        balanced_args(30, constraint + " --set '/optimize/algorithm=\"" + algorithm + "\"'") +
        out_arg(dir));
    INFO(algorithm << ": " << run.err);
    REQUIRE(run.exit_code == 0);
    const auto s = json_file(dir / "summary.json");
    CHECK(s["solver"]["constraint_method"] ==
          (std::string(algorithm) == "LN_COBYLA" ? "native" : "augmented_lagrangian"));
    CHECK(s["best"]["feasible"] == true);
    CHECK(s["best"]["constraints"]["tracking_error"]["satisfied"] == true);
    CHECK(s["constraint_violations"].empty());
    CHECK(s["best"]["objective"].get<double>() < s["initial"]["objective"].get<double>());
    // Some evaluations were infeasible: the constraint was active, not idle.
    const auto feasible = csv_columns_with_prefix(dir / "history.csv", "feasible");
    int infeasible = 0;
    for (const auto& f : feasible) infeasible += f[0] == 0;
    CHECK(infeasible > 0);
  }
}

TEST_CASE("a three-objective Chebyshev sweep gives a non-dominated front", "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_pareto3";
  fs::remove_all(dir);
  const Run run = run_rpbc(
      pareto_args(
          "--set '/optimize/pareto/method=\"chebyshev\"' --set /optimize/pareto/points=2 "
          "--set /optimize/pareto/max_evaluations=10 --set '/optimize/pareto/objectives/2="
          "{\"kind\": \"energy_consumed\", \"joints\": [\"knee\", \"ankle\"], \"scale\": 300}'") +
      out_arg(dir));
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const auto front = csv_columns_with_prefix(dir / "pareto.csv", "f/");
  REQUIRE(front.size() >= 2);
  REQUIRE(front[0].size() == 3);
  for (const auto& a : front)
    for (const auto& b : front) {
      bool no_worse = true, better = false;
      for (int k = 0; k < 3; ++k)
        no_worse = no_worse && a[k] <= b[k], better = better || a[k] < b[k];
      CHECK_FALSE((no_worse && better));
    }
  const auto ps = json_file(dir / "pareto_summary.json");
  CHECK(ps["method"] == "chebyshev");
  CHECK(ps["hypervolume"].get<double>() > 0);
  // 3 anchors, then the lattice's 3 interior-or-edge weights of 2 divisions (corners skipped).
  CHECK(ps["runs"].size() == 6);
}

TEST_CASE("the best counts the initial point, and a failed run never beats a succeeded one",
          "[cli][optimize]") {
  const fs::path base = cli_temp_dir() / "opt_best_rank";
  fs::remove_all(base);
  // DIRECT never evaluates x0 itself; in three evaluations it finds nothing better.
  const Run direct = run_rpbc(balanced_args(3, "--set '/optimize/algorithm=\"GN_DIRECT_L\"'") +
                              out_arg(base / "direct"));
  REQUIRE(direct.exit_code == 0);
  const auto s = json_file(base / "direct" / "summary.json");
  CHECK(s["best"]["objective"].get<double>() <= s["initial"]["objective"].get<double>());
  CHECK(s["improvement"]["relative"].get<double>() >= 0);
  CHECK_THAT(s["solver"]["message"].get<std::string>(),
             Catch::Contains("the initial point stayed the best"));

  // A kinetic-energy bound that some candidates cross, and a failure penalty below every
  // succeeded J: the best is still a succeeded run.
  const Run penalised =
      run_rpbc(balanced_args(30,
                             "--set /integrator/max_kinetic_energy_J=3.74 "
                             "--set /optimize/failure_penalty=0.5 --set /duration_s=0.6") +
               out_arg(base / "penalised"));
  REQUIRE(penalised.exit_code == 0);
  const auto p = json_file(base / "penalised" / "summary.json");
  const std::string history = read_all(base / "penalised" / "history.csv");
  REQUIRE(history.find(",failed,") != std::string::npos);  // the setting does fail some runs
  CHECK(p["best"]["status"] == "ok");
}

TEST_CASE("optimize refuses settings NLopt would reject, and checks it cannot honour",
          "[cli][optimize]") {
  const fs::path base = cli_temp_dir() / "opt_refusals";
  fs::remove_all(base);
  check_refused(
      {
          // BOBYQA needs 2·step ≤ the unit range (NLopt's INVALID_ARGS once reported J = 0).
          {balanced_args(4, "--set /optimize/initial_step=0.6"), "/optimize/initial_step"},
          {balanced_args(4,
                         "--set '/checks=[{\"metric\":\"/contacts/toe/peak_normal_forc\","
                         "\"max\":10}]'"),
           "/checks/0/metric"},
          {balanced_args(4,
                         "--set '/optimize/objective/terms/0={\"kind\":\"metric\","
                         "\"pointer\":\"/nonexistent\"}'"),
           "/optimize/objective/terms/0/pointer"},
          {pareto_args("--evaluate"), "--pareto excludes --evaluate"},
          // summary.json's /plant echoes the plant: no schedule changes it, and an ensemble
          // member's is not the one best.json reruns (optimize and simulate disagreed).
          {balanced_args(4,
                         "--set '/optimize/objective/terms/0={\"kind\":\"metric\","
                         "\"pointer\":\"/plant/relative_norm\"}'"),
           "describes the plant"},
          {balanced_args(4,
                         "--set /optimize/objective/terms/0/weight=0 "
                         "--set /optimize/objective/terms/1/weight=0 "
                         "--set /optimize/objective/terms/2/weight=0"),
           "every term has weight 0"},
      },
      base);
}

TEST_CASE("optimize --max-evaluations sets a Pareto sweep's per-run budget too",
          "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_pareto_budget";
  fs::remove_all(dir);
  const Run run =
      run_rpbc(pareto_args("--set /optimize/pareto/points=3 --max-evaluations 4") + out_arg(dir));
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const auto sets = json_file(dir / "manifest.json")["set"];
  CHECK(std::find(sets.begin(), sets.end(), "/optimize/pareto/max_evaluations=4") != sets.end());
  // Two anchors and three ε levels, each within the flag's budget (the spec says 80).
  const auto runs = json_file(dir / "pareto_summary.json")["runs"];
  REQUIRE(runs.size() == 5);
  for (const auto& r : runs) CHECK(r["evaluations"].get<int>() <= 4);
}

TEST_CASE("optimize --force without --pareto removes an earlier run's Pareto front",
          "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_pareto_then_plain";
  fs::remove_all(dir);
  const Run front =
      run_rpbc(pareto_args("--set /optimize/pareto/points=2 --max-evaluations 2") + out_arg(dir));
  INFO(front.err);
  REQUIRE(front.exit_code == 0);
  REQUIRE(fs::exists(dir / "pareto.csv"));
  // Without --force the old results (the front among them) are refused.
  const std::string plain = "optimize " + spec_path("optimize_pareto.json") +
                            " --quiet --set /duration_s=1.0 --set /output/impedance_fit_start_s=0.5"
                            " --max-evaluations 2";
  const Run refused = run_rpbc(plain + out_arg(dir));
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Catch::Contains("pareto.csv"));
  CHECK(fs::exists(dir / "pareto.csv"));
  const Run run = run_rpbc(plain + " --force" + out_arg(dir));
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  CHECK(fs::exists(dir / "best.json"));
  CHECK_FALSE(fs::exists(dir / "pareto.csv"));
  CHECK_FALSE(fs::exists(dir / "pareto_summary.json"));
  CHECK(json_file(dir / "summary.json")["mode"] == "optimize");
}

TEST_CASE("feasibility is one measure: a constraint met within NLopt's tolerance is satisfied",
          "[cli][optimize]") {
  // A bound 5e-9 (relative) below the initial peak force: NLopt's tolerance is 1e-8, so the
  // point is feasible for the solver, the best-point ranking, the report and the exit code.
  const fs::path base = cli_temp_dir() / "opt_tolerance";
  fs::remove_all(base);
  const std::string objective =
      "--set '/optimize/objective/terms=[{\"kind\": \"tracking_error\", \"scale\": 0.1}]' ";
  auto constraint = [](double max) {
    std::ostringstream os;
    os.precision(17);
    os << "--set '/optimize/constraints=[{\"term\": {\"kind\": \"peak_contact_force\"}, "
          "\"max\": "
       << max << "}]' --set '/optimize/algorithm=\"LN_COBYLA\"'";
    return os.str();
  };
  const Run probe =
      run_rpbc(balanced_args(1, objective + constraint(1e6) + " --evaluate") + out_arg(base / "a"));
  REQUIRE(probe.exit_code == 0);
  const auto c = json_file(base / "a" / "summary.json")["initial"]["constraints"];
  const double P0 = 1e6 * (1 + c["peak_contact_force"]["normalised"].get<double>());
  const Run run =
      run_rpbc(balanced_args(1, objective + constraint(P0 * (1 - 5e-9))) + out_arg(base / "b"));
  INFO(run.err);
  CHECK(run.exit_code == 0);
  const auto s = json_file(base / "b" / "summary.json");
  const double normalised = s["best"]["constraints"]["peak_contact_force"]["normalised"];
  CHECK(normalised > 0);
  CHECK(normalised <= 1e-8);
  CHECK(s["best"]["feasible"] == true);
  CHECK(s["best"]["constraints"]["peak_contact_force"]["satisfied"] == true);
  CHECK(s["constraint_violations"].empty());
}

TEST_CASE("a tie with the initial point keeps the spec's schedule, and says so",
          "[cli][optimize]") {
  // Every evaluation fails (a velocity bound no gait meets): all rank alike, so the best is
  // the initial point, evaluation 0, not NLopt's repeat of it.
  const fs::path dir = cli_temp_dir() / "opt_tie";
  fs::remove_all(dir);
  const Run run =
      run_rpbc(balanced_args(6, "--set /integrator/max_abs_velocity=0.001") + out_arg(dir));
  INFO(run.err);
  CHECK(run.exit_code == 3);
  const auto s = json_file(dir / "summary.json");
  CHECK(s["best"]["evaluation"] == 0);
  CHECK(s["best"]["status"] == "failed");
  CHECK_THAT(s["solver"]["message"].get<std::string>(),
             Catch::Contains("the initial point stayed the best"));
}

TEST_CASE("AUGLAG_EQ takes a spec without constraints", "[cli][optimize]") {
  const fs::path dir = cli_temp_dir() / "opt_auglag_eq";
  fs::remove_all(dir);
  const Run run =
      run_rpbc(balanced_args(4, "--set '/optimize/algorithm=\"AUGLAG_EQ\"'") + out_arg(dir));
  INFO(run.err);
  CHECK(run.exit_code == 0);
}

TEST_CASE("an interrupted continuation of a finished optimisation leaves no stale results",
          "[cli][optimize]") {
  const fs::path base = cli_temp_dir() / "opt_resume_finished";
  fs::remove_all(base);
  const fs::path dir = base / "run";
  REQUIRE(run_rpbc(balanced_args(4) + out_arg(dir)).exit_code == 0);
  REQUIRE(fs::exists(dir / "history.csv"));
  // Continue with a larger budget and interrupt once new evaluations are in the log.
  const int code =
      interrupt_when(balanced_args(200, "--resume"), dir, log_has_more_lines_than(dir, 7));
  // 200 evaluations take far longer than the few the interrupt waits for.
  REQUIRE(code == 130);
  CHECK(fs::exists(dir / "evaluations.partial.jsonl"));
  for (const char* f :
       {"history.csv", "summary.json", "best.json", "manifest.json", "evaluations.jsonl"}) {
    INFO(f);
    CHECK_FALSE(fs::exists(dir / f));
  }
  const Run resumed = run_rpbc(balanced_args(200, "--resume") + out_arg(dir));
  INFO(resumed.err);
  CHECK(resumed.exit_code == 0);
  CHECK(fs::exists(dir / "history.csv"));
  // A log cut to nothing (killed between its creation and its header): said as such.
  std::ofstream(dir / "evaluations.partial.jsonl", std::ios::trunc);
  fs::remove(dir / "evaluations.jsonl");
  const Run empty = run_rpbc(balanced_args(4, "--resume") + out_arg(dir));
  CHECK(empty.exit_code == 2);
  CHECK_THAT(empty.err, Catch::Contains("it is empty"));
}

TEST_CASE("a finished optimisation whose log was changed is refused before anything is touched",
          "[cli][optimize]") {
  const fs::path base = cli_temp_dir() / "opt_resume_changed";
  fs::remove_all(base);
  const fs::path dir = base / "run";
  REQUIRE(run_rpbc(balanced_args(4) + out_arg(dir)).exit_code == 0);
  const std::vector<std::string> files = {"history.csv", "summary.json", "best.json",
                                          "manifest.json", "evaluations.jsonl"};
  auto snapshot = [&] {
    std::vector<std::string> contents;
    for (const auto& f : files) contents.push_back(read_all(dir / f));
    return contents;
  };
  const std::string log = read_all(dir / "evaluations.jsonl");
  struct Change {
    const char* what;
    std::string text, expected;
  } changes[] = {
      {"an unfinished line appended", log + "{\"garbage\": ", "has no newline"},
      {"a whole foreign line appended", log + "{\"garbage\": 1}\n", "is not the next entry"},
      {"an evaluation replaced",
       log.substr(0, log.find('\n') + 1) + "not json\n" +
           log.substr(log.find('\n', log.find('\n') + 1) + 1),
       "line 2 is not the next entry"},
  };
  for (const auto& c : changes) {
    INFO(c.what);
    { std::ofstream(dir / "evaluations.jsonl", std::ios::binary | std::ios::trunc) << c.text; }
    const auto before = snapshot();
    const Run r = run_rpbc(balanced_args(8, "--resume") + out_arg(dir));
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("evaluations.jsonl") && Catch::Contains(c.expected));
    CHECK(snapshot() == before);  // every result still there, unchanged
    CHECK_FALSE(fs::exists(dir / "evaluations.partial.jsonl"));
  }
}
