// `rpbc simulate` end to end: reports, checks and exit codes, JUnit, refusing to overwrite.
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {
std::string paper_low() {
  return shell_quote(source_path("experiments/paper_low_impedance.json").string());
}
}  // namespace

TEST_CASE("simulate writes summary, manifest and timeseries, and checks set the exit code",
          "[cli]") {
  const fs::path out = cli_temp_dir() / "sim_ok";
  fs::remove_all(out);
  const Run ok = run_rpbc("simulate " + paper_low() + " --out " + shell_quote(out.string()) +
                          " --set /duration_s=0.5 --set '/checks=[{\"metric\": "
                          "\"/contacts/toe/peak_normal_force_N\", \"max\": 2500}]'" +
                          " --junit " + shell_quote((out / "junit.xml").string()));
  INFO(ok.err);
  REQUIRE(ok.exit_code == 0);
  for (const char* f : {"summary.json", "manifest.json", "timeseries.csv", "junit.xml"})
    CHECK(fs::exists(out / f));
  const auto summary = nlohmann::json::parse(read_all(out / "summary.json"));
  CHECK(summary["status"] == "ok");
  CHECK(summary["joints"]["ankle"]["mode"] == "IC");
  CHECK(summary["checks"][0]["passed"] == true);
  const auto manifest = nlohmann::json::parse(read_all(out / "manifest.json"));
  CHECK(manifest["resolved_spec"]["duration_s"] == 0.5);
  CHECK(manifest["files"]["summary.json"]["sha256"].get<std::string>().size() == 64);
  CHECK(read_all(out / "junit.xml").find("failures=\"0\"") != std::string::npos);

  // Existing results are not overwritten silently.
  const Run again = run_rpbc("simulate " + paper_low() + " --out " + shell_quote(out.string()) +
                             " --set /duration_s=0.5");
  CHECK(again.exit_code == 2);
  CHECK(again.err.find("--force") != std::string::npos);

  // A failing check: exit 3, the verdict in the summary and the JUnit report.
  const Run failing = run_rpbc("simulate " + paper_low() + " --out " + shell_quote(out.string()) +
                               " --force --set /duration_s=0.5 --set '/checks=[{\"metric\": "
                               "\"/contacts/toe/peak_normal_force_N\", \"max\": 1}]'" +
                               " --junit " + shell_quote((out / "junit.xml").string()));
  CHECK(failing.exit_code == 3);
  const auto failed_summary = nlohmann::json::parse(read_all(out / "summary.json"));
  CHECK(failed_summary["checks"][0]["passed"] == false);
  CHECK(read_all(out / "junit.xml").find("failures=\"1\"") != std::string::npos);
}

TEST_CASE("simulate rejects bad specs with file, pointer and exit 2 before any work", "[cli]") {
  const fs::path out = cli_temp_dir() / "sim_bad";
  fs::remove_all(out);
  struct Case {
    const char* set;
    const char* pointer;
  } cases[] = {
      {"/controller/impedance/ankel={\"I\":1,\"b\":1,\"k\":1}", "/controller/impedance/ankel"},
      {"/controller/K/knee=-5", "/controller/K/knee"},
      {"/controller/robust/law=\"fuzzy\"", "/controller/robust/law"},
      {"/checks=[{\"metric\": \"/joints/ankle/nope\", \"max\": 1}]", "/checks/0/metric"},
      {"/environment/contact_points=[\"hell\"]", "/environment/contact_points/0"},
      {"/environment/contact_points=[\"heel\",\"heel\"]", "/environment/contact_points/1"},
      {"/reference/joints/knee/column=\"knee_dg\"", "/reference/joints/knee/column"},
      {"/reference/harmonics=40", "/reference/harmonics"},
      {"/controller/robust={\"law\":\"switching\",\"switching_hold_s\":1e-12}",
       "/controller/robust/switching_hold_s"},
  };
  for (const auto& c : cases) {
    const Run r = run_rpbc("simulate " + paper_low() + " --out " + shell_quote(out.string()) +
                           " --set " + shell_quote(c.set));
    INFO(c.set << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.pointer) != std::string::npos);
    CHECK(r.err.find("paper_low_impedance.json") != std::string::npos);
    CHECK_FALSE(fs::exists(out / "summary.json"));
  }
}

TEST_CASE("an unstable setting exits 3 with the reason and still writes its reports", "[cli]") {
  const fs::path out = cli_temp_dir() / "sim_unstable";
  fs::remove_all(out);
  const Run r = run_rpbc("simulate " + paper_low() + " --out " + shell_quote(out.string()) +
                         " --set /controller/impedance/ankle/k=-20000");
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("run failed") != std::string::npos);
  const auto summary = nlohmann::json::parse(read_all(out / "summary.json"));
  CHECK(summary["status"] == "failed");
  CHECK_FALSE(summary["reason"].get<std::string>().empty());
}

TEST_CASE("rpbc model prints the dynamics terms of a state", "[cli]") {
  const Run r = run_rpbc("model " + shell_quote(model_path("planar_2link").string()) +
                         " --q 0.3,-0.2 --qd 1,2");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["model"]["dof"] == 2);
  CHECK(j["model"]["planar"] == true);
  CHECK(j["M"].size() == 2);
  CHECK(j["base_parameters"].size() > 0);
  CHECK(j["contact_points"][0]["name"] == "tip");
  const Run bad =
      run_rpbc("model " + shell_quote(model_path("planar_2link").string()) + " --q 0.3");
  CHECK(bad.exit_code == 2);
  // The state from a file, the same numbers; with a flag beside it, refused (never mixed).
  const fs::path state = cli_temp_dir() / "model_state.json";
  std::ofstream(state) << R"({"q": [0.3, -0.2], "qd": [1, 2]})";
  const Run from_file = run_rpbc("model " + shell_quote(model_path("planar_2link").string()) +
                                 " --state " + shell_quote(state.string()));
  REQUIRE(from_file.exit_code == 0);
  CHECK(nlohmann::json::parse(from_file.out)["M"] == j["M"]);
  const Run mixed = run_rpbc("model " + shell_quote(model_path("planar_2link").string()) +
                             " --state " + shell_quote(state.string()) + " --q 1,2");
  CHECK(mixed.exit_code == 2);
  CHECK_THAT(mixed.err, Catch::Contains("--state") && Catch::Contains("--q"));
}

TEST_CASE("a digital controller reports its control steps and the law's cost per step", "[cli]") {
  const fs::path out = cli_temp_dir() / "sim_digital";
  fs::remove_all(out);
  const std::string spec =
      shell_quote((fs::path(RPBC_SOURCE_DIR) / "experiments/planar_2link_sinusoid.json").string());
  const Run run = run_rpbc(
      "simulate " + spec + " --out " + shell_quote(out.string()) +
      " --set /duration_s=0.5 --set '/checks=[]' --set '/controller/type=\"computed_torque\"'" +
      " --set '/controller/digital={\"enabled\": true, \"sample_rate_hz\": 2000}'");
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const auto summary = nlohmann::json::parse(read_all(out / "summary.json"));
  CHECK(summary["controller"]["type"] == "computed_torque");
  CHECK(summary["controller"]["digital"] == true);
  CHECK(summary["controller"]["control_steps"] == 1000);
  // The cost per step is a wall time: only in the manifest, so summary.json stays deterministic.
  CHECK(!summary.contains("control_law_ns_per_step"));
  const auto manifest = nlohmann::json::parse(read_all(out / "manifest.json"));
  CHECK(manifest["control_law_ns_per_step"].get<double>() > 0);
  CHECK(manifest["resolved_spec"]["controller"]["digital"]["sample_rate_hz"] == 2000);
}
