// What the reports say must be what happened: a JUnit report never replaces an input or an
// output of its run and fails when the run failed; a forced run leaves no older run's files; an
// impedance that was never fitted has no number; every manifest pins the files it read; and
// errors keep the promised format.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "cli_support.hpp"
#include "io/sha256.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {
const std::string kShort = " --set /duration_s=0.1 --set /output/impedance_fit_start_s=0.05";

std::string q(const fs::path& p) {
  return shell_quote(p.string());
}
std::string paper_low() {
  return q(source_path("experiments/paper_low_impedance.json"));
}

// A copy of the paper's spec with its own copies of the model and gait data beside it, so a
// guard that failed would damage the copies, not the repository's files.
fs::path spec_with_own_inputs(const fs::path& base) {
  fs::remove_all(base);
  fs::create_directories(base / "models");
  fs::create_directories(base / "data");
  fs::copy_file(source_path("experiments/paper_low_impedance.json"), base / "spec.json");
  fs::copy_file(source_path("experiments/models/prosthesis_test_robot.json"),
                base / "models" / "prosthesis_test_robot.json");
  fs::copy_file(source_path("experiments/data/winter_stride.csv"),
                base / "data" / "winter_stride.csv");
  return base / "spec.json";
}
}  // namespace

TEST_CASE("a JUnit report never replaces a file the run reads or writes, and fails before the run",
          "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_junit";
  const fs::path spec = spec_with_own_inputs(base);
  const fs::path model = base / "models" / "prosthesis_test_robot.json";
  const fs::path gait = base / "data" / "winter_stride.csv";
  const std::string model_text = read_all(model), gait_text = read_all(gait);
  const fs::path out = base / "out";
  struct Case {
    std::string command;
    fs::path junit;
    std::string expect;
  } cases[] = {
      {"simulate", model, "is an input of this run"},
      {"simulate", gait, "is an input of this run"},
      {"montecarlo", model, "is an input of this run"},
      {"simulate", out / "summary.json", "is summary.json, an output of this run"},
      {"simulate", out / "timeseries.csv", "is timeseries.csv, an output of this run"},
      {"simulate", out / "manifest.json", "is manifest.json, an output of this run"},
      {"montecarlo", out / "samples.csv", "is samples.csv, an output of this run"},
      {"simulate", out, "is the --out directory"},
      {"simulate", out.string() + "/", "is the --out directory"},
      {"simulate", out / "..." / ".." / "", "is the --out directory"},
      {"montecarlo", out.string() + "/.", "is the --out directory"},
  };
  for (const auto& c : cases) {
    const std::string extra = c.command == "montecarlo" ? " --samples 2 --progress none" : "";
    const Run r = run_rpbc(c.command + " " + q(spec) + kShort + extra + " --quiet --force --out " +
                           q(out) + " --junit " + q(c.junit));
    INFO(c.command << " --junit " << c.junit << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("--junit") && Catch::Contains(c.expect));
    CHECK_FALSE(fs::exists(out));  // refused before any work
  }
  CHECK(read_all(model) == model_text);
  CHECK(read_all(gait) == gait_text);
}

TEST_CASE("the JUnit report of a run that failed fails, with its reason", "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_failed_run";
  fs::remove_all(base);
  // The paper's gains sampled at 1 kHz diverge within milliseconds.
  const Run r = run_rpbc("simulate " + paper_low() +
                         " --set /duration_s=0.2 --set /controller/digital/enabled=true"
                         " --set /controller/digital/sample_rate_hz=1000 --quiet --out " +
                         q(base / "out") + " --junit " + q(base / "junit.xml"));
  REQUIRE(r.exit_code == 3);
  const std::string x = read_all(base / "junit.xml");
  CHECK_THAT(x, Catch::Contains("tests=\"1\" failures=\"1\""));
  // Nor does a check pass on the numbers of the stretch before the failure.
  const Run checked =
      run_rpbc("simulate " + paper_low() +
               " --set /duration_s=0.2 --set /controller/digital/enabled=true"
               " --set /controller/digital/sample_rate_hz=1000 --set '/checks=[{\"metric\": "
               "\"/contacts/toe/peak_normal_force_N\", \"max\": 1e9}]' --quiet --out " +
               q(base / "checked") + " --junit " + q(base / "checked.xml"));
  CHECK(checked.exit_code == 3);
  const auto cs = nlohmann::json::parse(read_all(base / "checked" / "summary.json"));
  CHECK(cs["checks"][0]["passed"] == false);
  CHECK(cs["checks"][0]["value"].is_number());
  CHECK_THAT(read_all(base / "checked.xml"),
             Catch::Contains("tests=\"2\" failures=\"2\"") &&
                 Catch::Contains("the run failed (diverged): the metric covers only t &lt;= "));
  CHECK_THAT(x, Catch::Contains("<testcase name=\"run completed\""));
  CHECK_THAT(x, Catch::Contains("status = failed: diverged"));
  // A run that completes passes that case.
  const Run ok = run_rpbc("simulate " + paper_low() + kShort + " --quiet --out " + q(base / "ok") +
                          " --junit " + q(base / "ok.xml"));
  REQUIRE(ok.exit_code == 0);
  CHECK_THAT(read_all(base / "ok.xml"), Catch::Contains("tests=\"1\" failures=\"0\""));
  CHECK_THAT(read_all(base / "ok.xml"), Catch::Contains("status = ok"));
}

TEST_CASE("a forced simulate leaves no file of an older run beside its own", "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_stale";
  fs::remove_all(base);
  const std::string run = "simulate " + paper_low() + kShort + " --quiet --out " + q(base);
  REQUIRE(run_rpbc(run).exit_code == 0);
  REQUIRE(fs::exists(base / "timeseries.csv"));
  // Without --force the older time series counts as results, also when not written again.
  const Run refused = run_rpbc(run + " --set /output/timeseries=false");
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Catch::Contains("timeseries.csv") && Catch::Contains("--force"));
  REQUIRE(run_rpbc(run + " --set /output/timeseries=false --force").exit_code == 0);
  CHECK_FALSE(fs::exists(base / "timeseries.csv"));
  const auto manifest = nlohmann::json::parse(read_all(base / "manifest.json"));
  CHECK_FALSE(manifest["files"].contains("timeseries.csv"));
}

TEST_CASE("an impedance that could not be fitted has no number, and a check on it fails",
          "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_fit";
  fs::remove_all(base);
  const std::string check =
      " --set '/checks=[{\"metric\": \"/impedance/knee/relative_error/I\", \"max\": 0.5}]'";
  // Computed torque has no target impedance; the paper's law with the window past the run's
  // end has no samples to fit.
  int run = 0;
  for (const std::string& set : {std::string(" --set /controller/type=computed_torque"),
                                 std::string(" --set /output/impedance_fit_start_s=0.2")}) {
    const fs::path out = base / std::to_string(run++);
    const Run r = run_rpbc("simulate " + paper_low() + " --set /duration_s=0.1" + set + check +
                           " --quiet --out " + q(out));
    INFO(set << ": " << r.err);
    CHECK(r.exit_code == 3);
    const auto s = nlohmann::json::parse(read_all(out / "summary.json"));
    const auto& knee = s["impedance"]["knee"];
    CHECK(knee["identifiable"] == false);
    for (const char* field : {"I", "b", "k"}) {
      CHECK(knee["attained"][field].is_null());
      CHECK(knee["relative_error"][field].is_null());
      CHECK(knee["target"][field].is_number());
    }
    CHECK(knee["fit_residual_rms"].is_null());
    CHECK(s["checks"][0]["passed"] == false);
  }
  // Fitted, it is a number the check compares.
  const Run fitted = run_rpbc("simulate " + paper_low() + " --set /duration_s=0.5" +
                              " --set /output/impedance_fit_start_s=0.1" + check +
                              " --quiet --out " + q(base / "fitted"));
  CHECK(fitted.exit_code == 0);
  const auto s = nlohmann::json::parse(read_all(base / "fitted" / "summary.json"));
  CHECK(s["impedance"]["knee"]["relative_error"]["I"].is_number());
}

TEST_CASE("optimize and sweep manifests pin the resolved spec and the files it reads",
          "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_manifests";
  fs::remove_all(base);
  const std::string model_hash =
      rpbc::io::sha256_file_hex(source_path("experiments/models/prosthesis_test_robot.json"));
  const Run opt = run_rpbc("optimize " + q(source_path("experiments/optimize_balanced.json")) +
                           kShort + " --max-evaluations 3 --quiet --out " + q(base / "opt"));
  REQUIRE(opt.exit_code == 0);
  const auto om = nlohmann::json::parse(read_all(base / "opt" / "manifest.json"));
  CHECK(om["inputs_sha256"]["model"] == model_hash);
  CHECK(om["resolved_spec_sha256"].get<std::string>().size() == 64);
  CHECK(om["set"].size() == 3);  // the two of kShort and --max-evaluations
  // The evaluations add up: every row was simulated or read from the cache.
  const auto os = nlohmann::json::parse(read_all(base / "opt" / "summary.json"));
  const auto& ev = os["evaluations"];
  CHECK(ev["total"].get<long>() == ev["simulated"].get<long>() + ev["from_cache"].get<long>());

  const Run sweep = run_rpbc("sweep " + paper_low() + kShort +
                             " --vary /controller/K/knee=200,230 --progress none --quiet --out " +
                             q(base / "sweep"));
  REQUIRE(sweep.exit_code == 0);
  const auto sm = nlohmann::json::parse(read_all(base / "sweep" / "manifest.json"));
  CHECK(sm["inputs_sha256"]["model"] == model_hash);
  CHECK(sm["resolved_base_spec_sha256"].get<std::string>().size() == 64);

  const Run sim =
      run_rpbc("simulate " + paper_low() + kShort + " --quiet --out " + q(base / "sim"));
  REQUIRE(sim.exit_code == 0);
  const auto m = nlohmann::json::parse(read_all(base / "sim" / "manifest.json"));
  CHECK(m["set"] == nlohmann::json({"/duration_s=0.1", "/output/impedance_fit_start_s=0.05"}));
}

TEST_CASE("a sweep refuses a --set inside a block that --vary replaces", "[cli][reports]") {
  const Run r = run_rpbc("sweep " + paper_low() + kShort +
                         " --vary '/controller/robust={\"epsilon\":50},{\"epsilon\":60}'"
                         " --set /controller/robust/epsilon=10 --dry-run");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("/controller/robust/epsilon lies inside /controller/robust"));
}

TEST_CASE("errors keep their promised form: JSON under --progress jsonl, the unknown command",
          "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_errors";
  fs::remove_all(base);
  const Run bad =
      run_rpbc("montecarlo " + paper_low() +
               " --samples 2 --set /duration_s=-1 --progress jsonl --out " + q(base / "mc"));
  CHECK(bad.exit_code == 2);
  std::istringstream lines(bad.err);
  std::string line;
  int errors = 0;
  while (std::getline(lines, line)) {
    INFO(line);
    const auto j = nlohmann::json::parse(line);  // throws on a line that is not JSON
    if (j["event"] == "error") {
      ++errors;
      CHECK(j["exit_code"] == 2);
      CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("/duration_s"));
    }
  }
  CHECK(errors == 1);
  CHECK_FALSE(fs::exists(base / "mc"));

  // A file name that is not UTF-8 is still said in JSON.
  const Run bytes = run_rpbc("montecarlo \"$(printf '\\377').json\" --progress jsonl");
  CHECK(bytes.exit_code == 2);
  CHECK(nlohmann::json::parse(bytes.err)["event"] == "error");

  const Run unknown = run_rpbc("simulat " + paper_low());
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.err, Catch::Contains("unknown command \"simulat\"") &&
                              Catch::Contains("did you mean \"simulate\"?"));

  // A --set value obeys the files' rules; a pattern's violation says the rule in words.
  const Run dup = run_rpbc("validate " + paper_low() +
                           " --set '/controller/K={\"hip\":1,\"hip\":255,\"thigh\":155,"
                           "\"knee\":230,\"ankle\":300}'");
  CHECK(dup.exit_code == 2);
  CHECK_THAT(dup.err, Catch::Contains("/controller/K/hip: duplicate key \"hip\""));
  const Run name = run_rpbc("validate " + paper_low() + " --set '/name=\"a/b\"'");
  CHECK(name.exit_code == 2);
  CHECK_THAT(name.err, Catch::Contains("/name") && Catch::Contains("no / or \\"));

  const Run nan =
      run_rpbc("model " + q(source_path("experiments/models/prosthesis_test_robot.json")) +
               " --q 0,0,0,nan");
  CHECK(nan.exit_code == 2);
  CHECK_THAT(nan.err, Catch::Contains("/q/3") && Catch::Contains("not a finite number"));
}

TEST_CASE(
    "a campaign check on an impedance no sample fitted says so, and a resume of the finished "
    "campaign still writes its report",
    "[cli][reports]") {
  const fs::path base = cli_temp_dir() / "reports_campaign";
  fs::remove_all(base);
  const std::string mc =
      "montecarlo " + paper_low() + kShort +
      " --samples 2 --progress none --quiet --set /controller/type=computed_torque"
      " --set '/checks=[{\"metric\": \"/impedance/knee/relative_error/I\", \"max\": 1}]' --out " +
      q(base / "mc");
  const Run r = run_rpbc(mc + " --junit " + q(base / "j.xml"));
  CHECK(r.exit_code == 3);
  const std::string x = read_all(base / "j.xml");
  CHECK_THAT(x, Catch::Contains("no sample has one"));
  CHECK_THAT(x, !Catch::Contains("the run failed"));
  fs::remove(base / "j.xml");
  const Run again = run_rpbc(mc + " --resume --junit " + q(base / "j.xml"));
  CHECK(again.exit_code == 3);
  CHECK(read_all(base / "j.xml") == x);
}

TEST_CASE("the two bounds of one check are JUnit test cases of distinct names", "[cli][reports]") {
  // JUnit readers merge or drop test cases of one name: a check with a min and a max must not
  // produce two "/joints/elbow/peak_square_error" cases, in a run or in a campaign.
  const fs::path dir = cli_temp_dir() / "junit_names";
  fs::remove_all(dir);
  const std::string spec = q(source_path("experiments/planar_2link_sinusoid.json"));
  const std::string check =
      R"( --set '/checks=[{"metric":"/joints/elbow/peak_square_error","min":0,"max":1}]')";
  for (const std::string cmd : {"simulate", "montecarlo --samples 2"}) {
    const fs::path out = dir / cmd.substr(0, cmd.find(' '));
    const Run r = run_rpbc(cmd + " " + spec + check + " --out " + q(out) + " --junit " +
                           q(out.string() + ".xml"));
    INFO(cmd << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const std::string xml = read_all(out.string() + ".xml");
    std::vector<std::string> names;
    for (std::size_t at = xml.find("<testcase name=\""); at != std::string::npos;
         at = xml.find("<testcase name=\"", at + 1)) {
      const std::size_t begin = at + 16;
      names.push_back(xml.substr(begin, xml.find('"', begin) - begin));
    }
    std::vector<std::string> sorted = names;
    std::sort(sorted.begin(), sorted.end());
    CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
    CHECK(std::count_if(names.begin(), names.end(), [](const std::string& n) {
            return n.find("(max") != std::string::npos;
          }) == 1);
    CHECK(std::count_if(names.begin(), names.end(), [](const std::string& n) {
            return n.find("(min") != std::string::npos;
          }) == 1);
    // summary.json lists the same names.
    const auto summary = nlohmann::json::parse(read_all(out / "summary.json"));
    for (const auto& c : summary["checks"])
      CHECK(std::find(names.begin(), names.end(), c["name"].get<std::string>()) != names.end());
  }
}

TEST_CASE("a forced run whose output fails part-way leaves the older run's files whole",
          "[cli][reports]") {
  // The time series fits under the size limit and the solver trace does not: the run's files
  // are all written before any replaces the older run's, so none of them is replaced.
  const fs::path dir = cli_temp_dir() / "output_error_partway";
  fs::remove_all(dir);
  const std::string older_run = " --set /duration_s=0.4 --set /output/rate_hz=10 --solver-trace";
  const Run first =
      run_rpbc("simulate " + paper_low() + older_run + " --out " + q(dir) + " --quiet");
  REQUIRE(first.exit_code == 0);
  const std::vector<std::string> files{"summary.json", "manifest.json", "timeseries.csv",
                                       "solver_trace.csv"};
  std::vector<std::string> before;
  for (const auto& f : files) before.push_back(read_all(dir / f));
  // The manifest's hashes are of the files as they were renamed into place.
  const auto manifest = nlohmann::json::parse(before[1]);
  for (const char* f : {"summary.json", "timeseries.csv", "solver_trace.csv"})
    CHECK(manifest["files"][f]["sha256"] == rpbc::io::sha256_hex(read_all(dir / f)));
  REQUIRE(before[3].size() > 30000);  // the trace: above the limit below
  REQUIRE(before[2].size() < 10000);  // the time series: under it
  const std::string cmd =
      "trap - XFSZ; ulimit -f 20; " + shell_quote(RPBC_BINARY) + " simulate " + paper_low() +
      " --set /duration_s=0.35 --set /output/rate_hz=20 --solver-trace --out " + q(dir) +
      " --force 2>" + q(dir.string() + ".err") + "; echo $? > " + q(dir.string() + ".rc");
  REQUIRE(std::system(("bash -c " + shell_quote(cmd)).c_str()) == 0);
  CHECK(std::stoi(read_all(dir.string() + ".rc")) == 74);
  CHECK_THAT(read_all(dir.string() + ".err"), Catch::Contains("solver_trace.csv"));
  for (std::size_t i = 0; i < files.size(); ++i) {
    INFO(files[i]);
    CHECK(read_all(dir / files[i]) == before[i]);
  }
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("an output that cannot be written once the run began is exit 74 and not a user error",
          "[cli][reports]") {
  // A file size limit (as a full disk would) stops the time series' write: one line naming
  // the file, no half-written file under its name, and not the exit code of a bad input.
  const fs::path dir = cli_temp_dir() / "output_error";
  fs::remove_all(dir);
  // (rpbc itself ignores SIGXFSZ: the limit's signal would kill it otherwise.)
  const std::string cmd = "trap - XFSZ; ulimit -f 40; " + shell_quote(RPBC_BINARY) + " simulate " +
                          paper_low() + kShort + " --set /duration_s=0.4 --out " + q(dir) + " 2>" +
                          q(dir.string() + ".err") + "; echo $? > " + q(dir.string() + ".rc");
  REQUIRE(std::system(("bash -c " + shell_quote(cmd)).c_str()) == 0);
  CHECK(std::stoi(read_all(dir.string() + ".rc")) == 74);
  const std::string err = read_all(dir.string() + ".err");
  CHECK_THAT(err, Catch::Contains("timeseries.csv"));
  CHECK_THAT(err, Catch::Contains("File too large"));
  CHECK_FALSE(fs::exists(dir / "timeseries.csv"));
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  // A report into a directory that cannot take files is the user's mistake, said before the
  // run (exit 2, nothing written), not an output error after it.
  const Run proc = run_rpbc("simulate " + paper_low() + kShort + " --out " + q(dir / "proc") +
                            " --junit /proc/rpbc_report.xml");
  CHECK(proc.exit_code == 2);
  CHECK_THAT(proc.err, Catch::Contains("not writable"));
  CHECK_FALSE(fs::exists(dir / "proc" / "summary.json"));
}
