// User mistakes found by black-box reviews, end to end: each is refused with exit 2 and a
// message that names what is wrong, before any result is written; a stopped run leaves
// nothing half-written.
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {

std::string paper_low() {
  return shell_quote(source_path("experiments/paper_low_impedance.json").string());
}

std::string out_arg(const fs::path& dir) {
  return " --out " + shell_quote(dir.string());
}

bool empty_dir(const fs::path& d) {
  return !fs::exists(d) || fs::is_empty(d);
}

}  // namespace

TEST_CASE("simulate: SIGINT stops the run and leaves nothing half-written", "[cli][simulate]") {
  const fs::path base = cli_temp_dir() / "mistakes_sigint";
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path dir = base / "run";
  // 10 minutes of walking: the signal comes once the time series is being written.
  const std::string args = "simulate " + paper_low() + " --set /duration_s=600";
  const int rc = interrupt_when(
      args, dir, "ls " + shell_quote(dir.string()) + "/timeseries.csv.tmp.* >/dev/null 2>&1");
  CHECK(rc == 130);
  CHECK_THAT(read_all(dir.string() + ".err"), Catch::Contains("interrupted: nothing written"));
  CHECK(empty_dir(dir));  // neither the temporary time series nor any report
}

TEST_CASE("simulate: a repeated SIGTERM is one stop request", "[cli][simulate]") {
  // coreutils timeout signals the process and then its process group: two SIGTERMs at once.
  const fs::path base = cli_temp_dir() / "mistakes_sigterm";
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path dir = base / "run";
  const std::string args = "simulate " + paper_low() + " --set /duration_s=600";
  const int rc = interrupt_when(
      args, dir, "ls " + shell_quote(dir.string()) + "/timeseries.csv.tmp.* >/dev/null 2>&1",
      "kill -TERM $pid; kill -TERM $pid; kill -TERM $pid");
  CHECK(rc == 143);
  CHECK_THAT(read_all(dir.string() + ".err"), Catch::Contains("interrupted: nothing written"));
  CHECK(empty_dir(dir));
}

TEST_CASE("simulate: command-line values are checked as strictly as the spec's",
          "[cli][simulate]") {
  const fs::path base = cli_temp_dir() / "mistakes_cli";
  fs::remove_all(base);
  struct Case {
    std::string args, expected;
  } cases[] = {
      // Text meant as JSON that is not: said, not read as a string.
      {"--set /duration_s=1e400", "number overflow"},
      {"--set /duration_s=05", "leading zeros"},
      // Every seed is bounded where a double still holds it exactly.
      {"--set /controller/digital/noise/seed=18446744073709551615",
       "/controller/digital/noise/seed: value 18446744073709551615 is above the maximum "
       "9007199254740991"},
      // Bytes that are not UTF-8 cannot go into the reports.
      {"--set \"$(printf '/description=\\377\\376')\"", "not valid UTF-8"},
      // An empty --out (an unset $OUT) is not the default directory.
      {"--out ''", "the path is empty"},
      // An input that is a directory is named by its pointer.
      {"--set " + shell_quote("/model=\"" + source_path("experiments/models").string() + "\""),
       "/model: " + source_path("experiments/models").string() + " is a directory"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const fs::path out = base / std::to_string(i++);
    const bool has_out = c.args.find("--out") != std::string::npos;
    const Run r = run_rpbc("simulate " + paper_low() + " " + c.args +
                           (has_out ? std::string() : out_arg(out)));
    INFO(c.args << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expected));
    CHECK(empty_dir(out));
  }
  // One --set takes one assignment: the spec path after it is the spec.
  const Run ordered = run_rpbc("simulate --set /duration_s=0.2 " + paper_low() + " --quiet" +
                               out_arg(base / "ordered"));
  INFO(ordered.err);
  CHECK(ordered.exit_code == 0);
  // --seed is a decimal integer, leading zeros allowed: 07 replays sample 1 of seed 7.
  for (const char* seed : {"7", "07"}) {
    const Run r =
        run_rpbc("simulate " + shell_quote(source_path("experiments/campaign_low_impedance.json")) +
                 " --sample 1 --seed " + seed + " --set /duration_s=0.2 --quiet" +
                 out_arg(base / (std::string("seed_") + seed)));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
  }
  CHECK(read_all(base / "seed_7" / "summary.json") == read_all(base / "seed_07" / "summary.json"));
}

TEST_CASE("integer options are decimal and one --vary takes one axis", "[cli]") {
  const fs::path base = cli_temp_dir() / "mistakes_integers";
  fs::remove_all(base);
  const std::string campaign =
      shell_quote(source_path("experiments/campaign_low_impedance.json").string());
  // CLI11 alone reads "010" as octal eight: here it is ten samples, as --seed 010 is ten.
  const Run mc = run_rpbc("montecarlo " + campaign +
                          " --samples 010 --threads 01 --set /duration_s=0.05 --progress none"
                          " --quiet" +
                          out_arg(base / "mc"));
  INFO(mc.err);
  REQUIRE(mc.exit_code == 0);
  const auto summary = nlohmann::json::parse(read_all(base / "mc" / "summary.json"));
  CHECK(summary["samples"] == 10);
  CHECK(summary["completed"] == 10);
  // --sample 010 replays sample 10.
  for (const char* index : {"10", "010"}) {
    const Run r =
        run_rpbc("simulate " + campaign + " --sample " + index + " --set /duration_s=0.05 --quiet" +
                 out_arg(base / (std::string("sample_") + index)));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
  }
  CHECK(read_all(base / "sample_10" / "summary.json") ==
        read_all(base / "sample_010" / "summary.json"));
  check_refused(
      {
          {"montecarlo " + campaign + " --samples 0x10",
           "expected a decimal integer, got \"0x10\""},
          {"montecarlo " + campaign + " --threads +1", "expected a decimal integer"},
          {"montecarlo " + campaign + " --samples 4 --shard ' 1/2'", "is not K/N"},
          {"montecarlo " + campaign + " --samples 4 --shard +1/2", "is not K/N"},
          {"montecarlo " + campaign + " --samples 4 --shard '1/ 2'", "is not K/N"},
          // Two axes behind one --vary: the second is read as the spec.
          {"sweep --vary /duration_s=0.1,0.2 /controller/K/hip=200 " + paper_low() + " --dry-run",
           "each --vary takes one axis: write --vary before /controller/K/hip=200"},
          {"optimize " + shell_quote(source_path("experiments/optimize_balanced.json").string()) +
               " --max-evaluations 1e3",
           "expected a decimal integer"},
      },
      base / "refused");
  // A spec path after --vary is the spec, not a second value of the axis.
  const Run sweep = run_rpbc("sweep --vary /controller/K/hip=200,255 " + paper_low() +
                             " --dry-run" + out_arg(base / "sweep"));
  INFO(sweep.err);
  CHECK(sweep.exit_code == 0);
}

TEST_CASE("validate accepts only what simulate and montecarlo accept", "[cli][validate]") {
  const std::string campaign =
      shell_quote(source_path("experiments/campaign_low_impedance.json").string());
  struct Case {
    std::string args, expected;
  } cases[] = {
      {paper_low() + " --set '/checks=[{\"metric\":\"/x\",\"max\":1}]'", "/checks/0/metric"},
      {paper_low() + " --set '/checks=[{\"metric\":\"/status\",\"max\":1}]'", "not a number"},
      {campaign + " --set '/campaign/checks=[{\"metric\":\"/nonsense\",\"max\":1}]'",
       "/campaign/checks/0"},
  };
  for (const auto& c : cases) {
    const Run r = run_rpbc("validate " + c.args);
    INFO(c.args << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expected));
  }
  CHECK(run_rpbc("validate " + paper_low() + " " + campaign).exit_code == 0);
  // A simulate spec's checks may bound any number of its summary, not only a campaign's columns,
  // also with a campaign block (as best.json has).
  CHECK(run_rpbc("validate " + paper_low() +
                 " --set '/checks=[{\"metric\":\"/plant/relative_norm\",\"max\":1}]'")
            .exit_code == 0);
  CHECK(run_rpbc("validate " + campaign +
                 " --set '/checks=[{\"metric\":\"/plant/relative_norm\",\"max\":1}]'")
            .exit_code == 0);
}

TEST_CASE("a model of unphysical magnitudes is refused at the field that has them",
          "[cli][model]") {
  const auto base_model =
      nlohmann::json::parse(read_all(source_path("experiments/models/prosthesis_test_robot.json")));
  struct Case {
    const char* pointer;
    nlohmann::json value;
    std::string expected;
  } cases[] = {
      {"/joints/2/geometry/mdh/a", 1e308, "/joints/2/geometry/mdh/a: value"},
      {"/joints/3/link/inertia/Izz", 1e300, "/joints/3/link/inertia/Izz: value"},
      {"/joints/1/link/com", {1e200, 0, 0}, "/joints/1/link/com/0: value"},
      {"/contact_points/0/position", {0, 0, 1e300}, "/contact_points/0/position/2: value"},
  };
  int i = 0;
  for (const auto& c : cases) {
    auto model = base_model;
    model[nlohmann::json::json_pointer(c.pointer)] = c.value;
    const fs::path file =
        write_temp_file("magnitude_" + std::to_string(i++) + ".json", model.dump());
    const Run r = run_rpbc("model " + shell_quote(file.string()));
    INFO(c.pointer << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(file.string() + ": " + c.expected) &&
                          !Catch::Contains("moves no mass"));
  }
  // Only an axis's direction counts: a huge one is the same joint.
  auto model = base_model;
  model["joints"][0]["geometry"] = {{"origin", {{"xyz", {0, 0, 0}}}}, {"axis", {0, 0, 1e300}}};
  const fs::path huge_axis = write_temp_file("magnitude_axis.json", model.dump());
  model["joints"][0]["geometry"]["axis"] = {0, 0, 1};
  const fs::path unit_axis = write_temp_file("magnitude_unit_axis.json", model.dump());
  const Run huge = run_rpbc("model " + shell_quote(huge_axis.string()));
  INFO(huge.err);
  CHECK(huge.exit_code == 0);
  CHECK(huge.out == run_rpbc("model " + shell_quote(unit_axis.string())).out);
}

TEST_CASE("a model whose numbers overflow double precision is refused, not a crash",
          "[cli][model]") {
  auto model =
      nlohmann::json::parse(read_all(source_path("experiments/models/prosthesis_test_robot.json")));
  model["gravity"] = {0, 0, -1e200};
  const fs::path file = write_temp_file("overflowing_model.json", model.dump(2));
  const Run shown = run_rpbc("model " + shell_quote(file.string()));
  CHECK(shown.exit_code == 2);
  CHECK_THAT(shown.err, Catch::Contains(file.string()) && Catch::Contains("overflow"));
  const fs::path out = cli_temp_dir() / "mistakes_overflow";
  fs::remove_all(out);
  const Run run = run_rpbc("simulate " + paper_low() + " --set /model=" +
                           shell_quote("\"" + file.string() + "\"") + out_arg(out));
  CHECK(run.exit_code == 2);
  CHECK_THAT(run.err, Catch::Contains(file.string()) && Catch::Contains("overflow"));
  CHECK(empty_dir(out));
  // A state whose dynamics overflow prints no nulls with exit 0.
  const Run state =
      run_rpbc("model " +
               shell_quote(source_path("experiments/models/prosthesis_test_robot.json").string()) +
               " --q 0,0.1,0.2,0.3 --qd 1e200,0,0,0");
  CHECK(state.exit_code == 2);
  CHECK_THAT(state.err,
             Catch::Contains("--q/--qd/--v/--a") && Catch::Contains("overflow double precision"));
  CHECK(state.out.empty());
  // The same state from a --state file names the file, not flags that were not given.
  const fs::path state_file = write_temp_file(
      "overflowing_state.json", R"({"q": [0, 0.1, 0.2, 0.3], "qd": [1e200, 0, 0, 0]})");
  const Run from_file =
      run_rpbc("model " +
               shell_quote(source_path("experiments/models/prosthesis_test_robot.json").string()) +
               " --state " + shell_quote(state_file.string()));
  CHECK(from_file.exit_code == 2);
  CHECK_THAT(from_file.err, Catch::Contains(state_file.string() + ": the dynamics at this state") &&
                                !Catch::Contains("--q/"));
  CHECK(from_file.out.empty());
}

TEST_CASE("no command writes into another command's results, even with --force",
          "[cli][simulate][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mistakes_foreign";
  fs::remove_all(base);
  const std::string campaign =
      shell_quote(source_path("experiments/campaign_low_impedance.json").string());
  const std::string short_run = " --set /duration_s=0.2 --quiet";
  REQUIRE(run_rpbc("montecarlo " + campaign + " --samples 2 --progress none" + short_run +
                   out_arg(base / "mc"))
              .exit_code == 0);
  REQUIRE(run_rpbc("simulate " + paper_low() + short_run + out_arg(base / "sim")).exit_code == 0);
  const Run sim_into_mc =
      run_rpbc("simulate " + paper_low() + short_run + " --force" + out_arg(base / "mc"));
  CHECK(sim_into_mc.exit_code == 2);
  CHECK_THAT(sim_into_mc.err, Catch::Contains("Monte Carlo campaign (samples.csv)"));
  const Run mc_into_sim = run_rpbc("montecarlo " + campaign + " --samples 2 --progress none" +
                                   short_run + " --force" + out_arg(base / "sim"));
  CHECK(mc_into_sim.exit_code == 2);
  CHECK_THAT(mc_into_sim.err, Catch::Contains("rpbc simulate run (timeseries.csv)"));
  CHECK(fs::exists(base / "sim" / "timeseries.csv"));
  CHECK_FALSE(fs::exists(base / "sim" / "samples.csv"));
  // Without a time series a simulate run is known by its manifest.
  REQUIRE(run_rpbc("simulate " + paper_low() + short_run + " --set /output/timeseries=false" +
                   out_arg(base / "sim_no_series"))
              .exit_code == 0);
  const Run mc_into_bare = run_rpbc("montecarlo " + campaign + " --samples 2 --progress none" +
                                    short_run + " --force" + out_arg(base / "sim_no_series"));
  CHECK(mc_into_bare.exit_code == 2);
  CHECK_THAT(mc_into_bare.err, Catch::Contains("the results of rpbc simulate (manifest.json)"));

  // A merge into an interrupted campaign would make it impossible to resume.
  fs::create_directories(base / "interrupted");
  std::ofstream(base / "interrupted" / "samples.csv.partial") << "index\n";
  const Run merge = run_rpbc("merge " + shell_quote((base / "interrupted").string()) + " " +
                             shell_quote((base / "mc").string()) + " --force");
  CHECK(merge.exit_code == 2);
  CHECK_THAT(merge.err, Catch::Contains("interrupted Monte Carlo campaign"));

  // --force must not overwrite the run's own input: a gait table named timeseries.csv in --out.
  auto spec = nlohmann::json::parse(read_all(source_path("experiments/paper_low_impedance.json")));
  spec["model"] = source_path("experiments/models/prosthesis_test_robot.json").string();
  fs::create_directories(base / "clobber");
  fs::copy_file(source_path("experiments/data/winter_stride.csv"),
                base / "clobber" / "timeseries.csv");
  spec["reference"]["gait_csv"] = "timeseries.csv";
  std::ofstream(base / "clobber" / "spec.json") << spec.dump(2);
  const std::string gait = read_all(base / "clobber" / "timeseries.csv");
  const Run clobber =
      run_rpbc("simulate " + shell_quote((base / "clobber" / "spec.json").string()) + short_run +
               " --force" + out_arg(base / "clobber"));
  CHECK(clobber.exit_code == 2);
  CHECK_THAT(clobber.err, Catch::Contains("is an input of this run"));
  CHECK(read_all(base / "clobber" / "timeseries.csv") == gait);
}

TEST_CASE("a report that cannot be printed is an error, not exit 0", "[cli]") {
  if (!fs::exists("/dev/full")) return;
  const int status =
      std::system((shell_quote(RPBC_BINARY) + " schema spec > /dev/full 2>/dev/null").c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 2);
  // A run whose results are on disk keeps its exit code, with a warning.
  const fs::path out = cli_temp_dir() / "mistakes_full_stdout";
  fs::remove_all(out);
  const int run = std::system((shell_quote(RPBC_BINARY) + " simulate " + paper_low() +
                               " --set /duration_s=0.05 --out " + shell_quote(out.string()) +
                               " > /dev/full 2>/dev/null")
                                  .c_str());
  REQUIRE(WIFEXITED(run));
  CHECK(WEXITSTATUS(run) == 0);
  CHECK(fs::exists(out / "summary.json"));
}

TEST_CASE("a reference field the joint's kind does not read is named in a warning",
          "[cli][simulate]") {
  const fs::path out = cli_temp_dir() / "mistakes_unused_field";
  fs::remove_all(out);
  // Switching a gait joint to a constant with --set is legitimate; its column is left unread.
  const Run r = run_rpbc("simulate " + paper_low() +
                         " --set /duration_s=0.05 --set /reference/joints/knee/kind=constant"
                         " --quiet" +
                         out_arg(out));
  INFO(r.err);
  REQUIRE((r.exit_code == 0 || r.exit_code == 3));
  const std::string warning =
      "/reference/joints/knee/column has no effect: a constant reference does not read it";
  CHECK_THAT(r.err, Catch::Contains(warning));
  CHECK_THAT(read_all(out / "summary.json"), Catch::Contains(warning));
  // The plant's fields too: base parameters beside kind perturbed are not read.
  const Run plant =
      run_rpbc("simulate " + paper_low() +
               " --set /duration_s=0.05 --set '/plant/base_parameters={\"theta/hip.m\": 31}'"
               " --quiet" +
               out_arg(cli_temp_dir() / "mistakes_unused_plant_field"));
  INFO(plant.err);
  CHECK_THAT(plant.err, Catch::Contains("/plant/base_parameters has no effect: a perturbed plant "
                                        "does not read it"));
  // The shipped specs have no such field.
  const Run paper = run_rpbc("simulate " + paper_low() + " --set /duration_s=0.05 --quiet" +
                             out_arg(cli_temp_dir() / "mistakes_unused_field_none"));
  CHECK_THAT(paper.err, !Catch::Contains("has no effect"));
  // A resolved spec (every default written out, as in best.json or a manifest) warns of nothing.
  const auto manifest = nlohmann::json::parse(read_all(out / "manifest.json"));
  auto resolved = manifest["resolved_spec"];
  resolved["reference"]["joints"]["knee"]["kind"] = "gait";
  resolved["model"] = source_path("experiments/models/prosthesis_test_robot.json").string();
  resolved["reference"]["gait_csv"] = source_path("experiments/data/winter_stride.csv").string();
  const fs::path file = write_temp_file("resolved_spec.json", resolved.dump(2));
  const Run again = run_rpbc("simulate " + shell_quote(file.string()) + " --quiet --out " +
                             shell_quote((cli_temp_dir() / "mistakes_resolved").string()));
  CHECK_THAT(again.err, !Catch::Contains("has no effect"));
}
