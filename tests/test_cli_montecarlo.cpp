// `rpbc montecarlo` and `rpbc merge` end to end: the same bytes for any thread count, any
// sharding and after an interruption; replayed samples; failures and checks in exit codes.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "campaign/samples_file.hpp"
#include "cli_support.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {

// The paper's low-impedance task, shortened so that a campaign takes a second or two.
std::string campaign_args(int samples) {
  return "montecarlo " + shell_quote(source_path("experiments/paper_low_impedance.json").string()) +
         " --samples " + std::to_string(samples) +
         " --seed 11 --set /duration_s=0.4 --set /output/impedance_fit_start_s=0.2 --progress none";
}

// Physical parameters ×(1 + 0.5 ξ), ξ normal, no redraws: some draws have a negative mass
// or second moment, which the physical model rejects (non_physical_plant).
constexpr const char* kSomeDrawsNonPhysical =
    " --set /campaign/perturbation/model=physical"
    " --set /campaign/perturbation/distribution=gaussian"
    " --set /campaign/perturbation/relative=0.5"
    " --set /campaign/perturbation/max_redraws=0";

std::string out_arg(const fs::path& dir) {
  return " --out " + shell_quote(dir.string());
}

nlohmann::json summary_without_timing(const fs::path& dir) {
  auto s = nlohmann::json::parse(read_all(dir / "summary.json"));
  s.erase("timing");
  return s;
}

void require_same_results(const fs::path& a, const fs::path& b) {
  CHECK(read_all(a / "samples.csv") == read_all(b / "samples.csv"));
  CHECK(read_all(a / "sensitivity.csv") == read_all(b / "sensitivity.csv"));
  CHECK(summary_without_timing(a) == summary_without_timing(b));
}

// Runs a campaign in the background and sends `signal` once `rows` samples are on disk.
int run_and_signal(const std::string& args, const fs::path& dir, int rows, const char* signal) {
  const fs::path rc = dir.string() + ".rc";
  const std::string script =
      shell_quote(RPBC_BINARY) + " " + args + " >/dev/null 2>" +
      shell_quote(dir.string() + ".err") + " & pid=$!; for i in $(seq 1 2000); do n=$(cat " +
      shell_quote((dir / "samples.csv.partial").string()) + " 2>/dev/null | wc -l); [ \"$n\" -gt " +
      std::to_string(rows) + " ] && break; sleep 0.01; done; kill -" + signal +
      " $pid; wait $pid; echo $? > " + shell_quote(rc.string());
  // bash reports the killed job on its stderr; that is expected here.
  REQUIRE(std::system(("bash -c " + shell_quote(script) + " 2>/dev/null").c_str()) == 0);
  return std::stoi(read_all(rc));
}

}  // namespace

TEST_CASE("montecarlo gives byte-identical results for 1 and 2 threads", "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_threads";
  fs::remove_all(base);
  const Run one = run_rpbc(campaign_args(12) + " --threads 1" + out_arg(base / "t1"));
  INFO(one.err);
  REQUIRE(one.exit_code == 0);
  const Run two = run_rpbc(campaign_args(12) + " --threads 2" + out_arg(base / "t2"));
  REQUIRE(two.exit_code == 0);
  require_same_results(base / "t1", base / "t2");
  for (const char* f : {"samples.csv", "summary.json", "sensitivity.csv", "manifest.json"})
    CHECK(fs::exists(base / "t1" / f));
  CHECK_FALSE(fs::exists(base / "t1" / "samples.csv.partial"));

  const auto s = nlohmann::json::parse(read_all(base / "t2" / "summary.json"));
  CHECK(s["completed"] == 12);
  CHECK(s["failed"] == 0);
  CHECK(s["plants"]["within_rho"] == 12);
  const auto& toe = s["metrics"]["contacts"]["toe"]["peak_normal_force_N"];
  CHECK(toe["count"] == 12);
  CHECK(toe["min"].get<double>() <= toe["p5"].get<double>());
  CHECK(toe["p95"].get<double>() <= toe["cvar95"].get<double>());
  CHECK(toe["cvar95"].get<double>() <= toe["max"].get<double>());
  CHECK(s["timing"]["threads"] == 2);
  const auto m = nlohmann::json::parse(read_all(base / "t2" / "manifest.json"));
  CHECK(m["campaign"]["seed"] == 11);
  CHECK(m["resolved_spec"]["campaign"]["samples"] == 12);
  CHECK(m["files"]["samples.csv"]["sha256"].get<std::string>().size() == 64);

  // Existing results are not overwritten silently.
  const Run again = run_rpbc(campaign_args(12) + out_arg(base / "t1"));
  CHECK(again.exit_code == 2);
  CHECK_THAT(again.err, Catch::Contains("--force"));
}

TEST_CASE("two shards merged equal the single run, and merge refuses foreign shards",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_shards";
  fs::remove_all(base);
  REQUIRE(run_rpbc(campaign_args(9) + out_arg(base / "single")).exit_code == 0);
  REQUIRE(run_rpbc(campaign_args(9) + " --shard 1/2" + out_arg(base / "s1")).exit_code == 0);
  REQUIRE(
      run_rpbc(campaign_args(9) + " --shard 2/2 --threads 1" + out_arg(base / "s2")).exit_code ==
      0);
  const auto s1 = nlohmann::json::parse(read_all(base / "s1" / "summary.json"));
  CHECK(s1["range"]["end"] == 4);  // [0, 4) and [4, 9)
  const Run merged =
      run_rpbc("merge " + shell_quote((base / "merged").string()) + " " +
               shell_quote((base / "s2").string()) + " " + shell_quote((base / "s1").string()));
  INFO(merged.err);
  REQUIRE(merged.exit_code == 0);
  require_same_results(base / "single", base / "merged");
  CHECK_THAT(merged.out, Catch::Contains("merged 2 shards: 9 samples"));
  // The shards' common --set list is the merged campaign's.
  const auto merged_manifest = nlohmann::json::parse(read_all(base / "merged" / "manifest.json"));
  const auto s1_manifest = nlohmann::json::parse(read_all(base / "s1" / "manifest.json"));
  CHECK(s1_manifest["set"].size() == 4);  // --samples, --seed and the two --set
  CHECK(merged_manifest["set"] == s1_manifest["set"]);
  CHECK_FALSE(merged_manifest.contains("shard_sets"));
  // The same resolved spec from another --set list: each shard's list, in shard order.
  REQUIRE(run_rpbc(campaign_args(9) + " --shard 2/2 --set /duration_s=0.40" + out_arg(base / "s2b"))
              .exit_code == 0);
  REQUIRE(run_rpbc("merge " + shell_quote((base / "mixed").string()) + " " +
                   shell_quote((base / "s1").string()) + " " + shell_quote((base / "s2b").string()))
              .exit_code == 0);
  require_same_results(base / "single", base / "mixed");
  const auto mixed_manifest = nlohmann::json::parse(read_all(base / "mixed" / "manifest.json"));
  CHECK_FALSE(mixed_manifest.contains("set"));
  REQUIRE(mixed_manifest["shard_sets"].size() == 2);
  CHECK(mixed_manifest["shard_sets"][0] == s1_manifest["set"]);
  CHECK(mixed_manifest["shard_sets"][1].size() == 5);
  REQUIRE(run_rpbc(campaign_args(3) + " --shard 1/1" + out_arg(base / "only")).exit_code == 0);
  const Run one = run_rpbc("merge " + shell_quote((base / "one").string()) + " " +
                           shell_quote((base / "only").string()));
  CHECK(one.exit_code == 0);
  CHECK_THAT(one.out, Catch::Contains("merged 1 shard: 3 samples"));

  // Shards of another seed, a missing shard, a duplicate: refused with exit 2.
  REQUIRE(
      run_rpbc(campaign_args(9) + " --seed 12 --shard 2/2" + out_arg(base / "other")).exit_code ==
      0);
  const Run foreign =
      run_rpbc("merge " + shell_quote((base / "m2").string()) + " " +
               shell_quote((base / "s1").string()) + " " + shell_quote((base / "other").string()));
  CHECK(foreign.exit_code == 2);
  CHECK_THAT(foreign.err, Catch::Contains("different campaign"));
  const Run missing = run_rpbc("merge " + shell_quote((base / "m3").string()) + " " +
                               shell_quote((base / "s1").string()));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Catch::Contains("missing shard(s) 2 of 2"));
  const Run twice =
      run_rpbc("merge " + shell_quote((base / "m4").string()) + " " +
               shell_quote((base / "s1").string()) + " " + shell_quote((base / "s1").string()));
  CHECK(twice.exit_code == 2);
  CHECK_THAT(twice.err, Catch::Contains("given twice"));
  // A shard whose rows changed after it finished is refused.
  fs::copy(base / "s2", base / "s2_edited", fs::copy_options::recursive);
  std::ofstream(base / "s2_edited" / "samples.csv", std::ios::app) << "\n";
  const Run edited = run_rpbc("merge " + shell_quote((base / "m5").string()) + " " +
                              shell_quote((base / "s1").string()) + " " +
                              shell_quote((base / "s2_edited").string()));
  CHECK(edited.exit_code == 2);
  CHECK_THAT(edited.err, Catch::Contains("SHA-256"));
  CHECK_FALSE(fs::exists(base / "m5" / "samples.csv"));
  CHECK(run_rpbc(campaign_args(9) + " --shard 3/2" + out_arg(base / "bad")).exit_code == 2);
}

TEST_CASE("a campaign killed part-way and resumed equals the uninterrupted one",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_resume";
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string args = campaign_args(150) + " --threads 1";
  REQUIRE(run_rpbc(args + out_arg(base / "whole")).exit_code == 0);

  SECTION("SIGKILL, with a half-written last line") {
    const fs::path dir = base / "killed";
    run_and_signal(args + out_arg(dir), dir, 5, "KILL");
    REQUIRE_FALSE(fs::exists(dir / "samples.csv"));  // killed before the end
    REQUIRE(fs::exists(dir / "samples.csv.partial"));
    // A complete, well-formed row that is not this campaign's next sample (the previous
    // row with the next index: its seed is wrong) cannot come from a kill: --resume refuses it,
    // naming the line, rather than dropping it and every row after it.
    const std::string killed_rows = read_all(dir / "samples.csv.partial");
    {
      std::istringstream partial(killed_rows);
      std::string line, last;
      long rows = -1;
      while (std::getline(partial, line))
        if (!line.empty()) last = line, ++rows;
      const std::string forged = std::to_string(rows) + last.substr(last.find(','));
      std::ofstream(dir / "samples.csv.partial", std::ios::app) << forged << "\n";
      const Run refused = run_rpbc(args + " --resume" + out_arg(dir));
      CHECK(refused.exit_code == 2);
      CHECK_THAT(refused.err, Catch::Contains("line " + std::to_string(rows + 2)));
    }
    // The kill's own damage, a half-written last line, is dropped.
    std::ofstream(dir / "samples.csv.partial", std::ios::trunc | std::ios::binary)
        << killed_rows << "77,123,ok,,";
    // Without --resume the directory is refused; with it the campaign continues.
    CHECK(run_rpbc(args + out_arg(dir)).exit_code == 2);
    const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
    CHECK_THAT(resumed.err, Catch::Contains("resuming at sample"));
    require_same_results(base / "whole", dir);
    // Resuming a finished campaign does nothing and succeeds.
    CHECK(run_rpbc(args + " --resume" + out_arg(dir)).exit_code == 0);
  }
  SECTION("SIGINT stops cleanly with exit 130") {
    const fs::path dir = base / "interrupted";
    CHECK(run_and_signal(args + out_arg(dir), dir, 5, "INT") == 130);
    CHECK_THAT(read_all(dir.string() + ".err"), Catch::Contains("--resume"));
    REQUIRE_FALSE(fs::exists(dir / "samples.csv"));
    REQUIRE(run_rpbc(args + " --resume --threads 2" + out_arg(dir)).exit_code == 0);
    require_same_results(base / "whole", dir);
  }
  SECTION("killed between samples.csv and the reports") {
    const fs::path dir = base / "late";
    fs::copy(base / "whole", dir);
    const auto manifest = nlohmann::json::parse(read_all(dir / "manifest.json"));
    for (const char* f : {"manifest.json", "summary.json", "sensitivity.csv"}) fs::remove(dir / f);
    std::ofstream(dir / "campaign.partial.json") << manifest["campaign"].dump();
    CHECK(run_rpbc(args + out_arg(dir)).exit_code == 2);  // refused without --resume
    REQUIRE(run_rpbc(args + " --resume" + out_arg(dir)).exit_code == 0);
    require_same_results(base / "whole", dir);
    CHECK(fs::exists(dir / "manifest.json"));
  }
  SECTION("killed between creating samples.csv.partial and writing its header") {
    const fs::path dir = base / "empty";
    fs::create_directories(dir);
    const auto manifest = nlohmann::json::parse(read_all(base / "whole" / "manifest.json"));
    std::ofstream(dir / "campaign.partial.json") << manifest["campaign"].dump();
    std::ofstream(dir / "samples.csv.partial");  // empty: it holds no rows
    REQUIRE(run_rpbc(args + " --resume" + out_arg(dir)).exit_code == 0);
    require_same_results(base / "whole", dir);
  }
  SECTION("a different campaign is not resumed") {
    const fs::path dir = base / "other";
    run_and_signal(args + out_arg(dir), dir, 3, "KILL");
    const Run wrong = run_rpbc(args + " --seed 5 --resume" + out_arg(dir));
    CHECK(wrong.exit_code == 2);
    CHECK_THAT(wrong.err, Catch::Contains("different one"));
  }
}

TEST_CASE("simulate --sample replays a campaign sample exactly", "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_replay";
  fs::remove_all(base);
  const std::string physical =
      " --set /campaign/perturbation/model=physical "
      "--set /campaign/environment/stiffness_relative=0.2";
  REQUIRE(run_rpbc(campaign_args(6) + physical + out_arg(base / "mc")).exit_code == 0);
  const std::string replay =
      "simulate " + shell_quote(source_path("experiments/paper_low_impedance.json").string()) +
      " --sample 4 --seed 11 --set /duration_s=0.4 --set /output/impedance_fit_start_s=0.2" +
      physical + out_arg(base / "replay");
  const Run r = run_rpbc(replay);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::exists(base / "replay" / "timeseries.csv"));
  const auto summary = nlohmann::json::parse(read_all(base / "replay" / "summary.json"));
  CHECK(summary["sample"]["index"] == 4);

  std::istringstream csv(read_all(base / "mc" / "samples.csv"));
  std::string header, line;
  std::getline(csv, header);
  const auto layout = rpbc::campaign::parse_samples_header(header);
  for (int i = 0; i <= 4; ++i) std::getline(csv, line);
  rpbc::campaign::SampleRecord row;
  REQUIRE(rpbc::campaign::parse_sample_row(line, layout, row) == "");
  REQUIRE(row.index == 4);
  CHECK(summary["sample"]["seed"] == row.seed);
  // The manifest's top-level seed is the replayed plant's, as in the summary.
  CHECK(nlohmann::json::parse(read_all(base / "replay" / "manifest.json"))["seed"] == row.seed);
  int compared = 0;
  for (std::size_t k = 0; k < layout.metrics.size(); ++k) {
    const auto& v = summary.at(nlohmann::json::json_pointer(layout.metrics[k]));
    if (!v.is_number()) continue;
    INFO(layout.metrics[k]);
    CHECK(v.get<double>() == row.metrics[k]);  // bit for bit
    ++compared;
  }
  CHECK(compared > 50);
  // Sample i depends on (seed, i) only: it replays beyond /campaign/samples too.
  CHECK(run_rpbc("simulate " +
                 shell_quote(source_path("experiments/paper_low_impedance.json").string()) +
                 " --sample 100 --set /campaign/samples=10 --set /duration_s=0.1 --quiet" +
                 out_arg(base / "beyond"))
            .exit_code == 0);
}

TEST_CASE("failed samples are counted by reason while the others complete, exit 3",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_failures";
  fs::remove_all(base);
  const Run r = run_rpbc(campaign_args(12) + kSomeDrawsNonPhysical + out_arg(base / "mc") +
                         " --junit " + shell_quote((base / "junit.xml").string()));
  CHECK(r.exit_code == 3);
  const auto s = nlohmann::json::parse(read_all(base / "mc" / "summary.json"));
  const long failed = s["failed"];
  CHECK(failed > 0);
  CHECK(failed < 12);
  CHECK(s["failures"]["non_physical_plant"]["count"] == failed);
  CHECK(s["succeeded"] == 12 - failed);
  CHECK(s["metrics"]["contacts"]["toe"]["peak_normal_force_N"]["count"] == 12 - failed);
  CHECK_THAT(read_all(base / "junit.xml"), Catch::Contains("all samples succeeded"));
  CHECK_THAT(read_all(base / "junit.xml"), Catch::Contains("<failure"));
  // A plant that was never drawn has no distance to ρ: its within_rho cell is empty.
  std::istringstream rows(read_all(base / "mc" / "samples.csv"));
  std::string line;
  long non_physical = 0;
  while (std::getline(rows, line)) {
    if (line.find(",non_physical_plant,") == std::string::npos) continue;
    ++non_physical;
    CAPTURE(line);
    std::vector<std::string> cells;
    std::string cell;
    for (std::istringstream in(line); std::getline(in, cell, ',');) cells.push_back(cell);
    REQUIRE(cells.size() > 7);
    CHECK(cells[6].empty());  // plant_relative_norm
    CHECK(cells[7].empty());  // within_rho
  }
  CHECK(non_physical == failed);
  // Replayed, such a sample fails the same way and has no distance to ρ either.
  long index = -1;
  {
    std::istringstream again(read_all(base / "mc" / "samples.csv"));
    while (index < 0 && std::getline(again, line))
      if (line.find(",non_physical_plant,") != std::string::npos)
        index = std::stol(line.substr(0, line.find(',')));
  }
  REQUIRE(index >= 0);
  const std::string spec =
      shell_quote(source_path("experiments/paper_low_impedance.json").string());
  const Run replay = run_rpbc("simulate " + spec + " --sample " + std::to_string(index) +
                              " --seed 11 --set /duration_s=0.4 --quiet" + kSomeDrawsNonPhysical +
                              out_arg(base / "replay"));
  CHECK(replay.exit_code == 3);
  const auto rs = nlohmann::json::parse(read_all(base / "replay" / "summary.json"));
  CHECK(rs["failure"] == "non_physical_plant");
  CHECK(rs["sample"]["within_rho"].is_null());
  CHECK(rs["plant"]["relative_norm"].is_null());
}

TEST_CASE("a resumed campaign's progress counts the failures already on disk",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_resume_failures";
  fs::remove_all(base);
  fs::create_directories(base);
  std::string args = campaign_args(150) + kSomeDrawsNonPhysical + " --threads 1";
  const fs::path dir = base / "mc";
  run_and_signal(args + out_arg(dir), dir, 20, "INT");
  REQUIRE(fs::exists(dir / "samples.csv.partial"));
  const std::string partial = read_all(dir / "samples.csv.partial");
  long failed_before = 0;
  for (std::size_t at = 0; (at = partial.find(",failed,", at)) != std::string::npos; ++at)
    ++failed_before;
  REQUIRE(failed_before > 0);  // the test is of failures on disk
  args.replace(args.find("--progress none"), 15, "--progress jsonl");
  const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
  REQUIRE(resumed.exit_code == 3);
  nlohmann::json last;
  std::istringstream lines(resumed.err);
  for (std::string line; std::getline(lines, line);) {
    const auto event = nlohmann::json::parse(line);  // every line is JSON
    if (event["event"] == "progress") last = event;
  }
  REQUIRE(last.is_object());
  const auto s = nlohmann::json::parse(read_all(dir / "summary.json"));
  CHECK(last["done"] == 150);
  CHECK(last["failed"] == s["failed"]);
  CHECK(s["failed"].get<long>() > failed_before);
}

TEST_CASE("campaign checks bound the aggregates and the spec's checks every sample",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_checks";
  fs::remove_all(base);
  const Run pass = run_rpbc(
      campaign_args(6) + out_arg(base / "pass") +
      " --set '/campaign/checks=[{\"metric\": \"/metrics/contacts/toe/peak_normal_force_N/p95\", "
      "\"max\": 2500}]' --set '/checks=[{\"metric\": \"/joints/hip/peak_square_error\", \"max\": "
      "1e-3}]'");
  INFO(pass.err);
  CHECK(pass.exit_code == 0);
  const auto s = nlohmann::json::parse(read_all(base / "pass" / "summary.json"));
  REQUIRE(s["checks"].size() == 3);
  CHECK(s["checks"][0]["metric"] == "/metrics/joints/hip/peak_square_error/max");
  const Run fail = run_rpbc(
      campaign_args(6) + out_arg(base / "fail") +
      " --set '/campaign/checks=[{\"metric\": \"/metrics/contacts/toe/peak_normal_force_N/p95\", "
      "\"max\": 1}]'");
  CHECK(fail.exit_code == 3);
  // A check on a metric that does not exist is an error before any work.
  const Run bad =
      run_rpbc(campaign_args(6) + out_arg(base / "bad") +
               " --set '/campaign/checks=[{\"metric\": \"/metrics/contacts/toe/peak_force/p95\", "
               "\"max\": 1}]'");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Contains("/campaign/checks/0/metric"));
  CHECK_FALSE(fs::exists(base / "bad" / "samples.csv.partial"));
}

TEST_CASE("the Slurm job-array and parallel scripts reproduce the single run",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_scripts";
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string spec = source_path("experiments/campaign_low_impedance.json").string();
  const std::string extra =
      "--samples 5 --set /duration_s=0.3 --set /output/impedance_fit_start_s=0.1";
  REQUIRE(run_rpbc("montecarlo " + shell_quote(spec) + " " + extra + " --progress none" +
                   out_arg(base / "single"))
              .exit_code == 0);
  const std::string env = "RPBC=" + shell_quote(RPBC_BINARY) + " ";
  // Two array tasks, as Slurm would start them.
  for (int k = 1; k <= 2; ++k) {
    const std::string cmd =
        env + "SPEC=" + shell_quote(spec) + " OUT=" + shell_quote((base / "slurm").string()) +
        " SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " SHARDS=2 RPBC_ARGS=" + shell_quote(extra) +
        " bash " + shell_quote(source_path("scripts/slurm_montecarlo.sbatch").string()) +
        " >/dev/null";
    REQUIRE(std::system(cmd.c_str()) == 0);
  }
  REQUIRE(run_rpbc("merge " + shell_quote((base / "slurm_merged").string()) + " " +
                   shell_quote((base / "slurm" / "shard_1").string()) + " " +
                   shell_quote((base / "slurm" / "shard_2").string()))
              .exit_code == 0);
  require_same_results(base / "single", base / "slurm_merged");

  const std::string par = env + "bash " +
                          shell_quote(source_path("scripts/parallel_montecarlo.sh").string()) +
                          " " + shell_quote(spec) + " " + shell_quote((base / "par").string()) +
                          " 3 2 -- " + extra + " >/dev/null";
  REQUIRE(std::system(par.c_str()) == 0);
  require_same_results(base / "single", base / "par" / "merged");

  // Without extra arguments (the spec says it all): the shards get none, not an empty one.
  auto doc = nlohmann::json::parse(read_all(spec));
  doc["model"] = source_path("experiments/models/prosthesis_test_robot.json").string();
  doc["reference"]["gait_csv"] = source_path("experiments/data/winter_stride.csv").string();
  doc["campaign"]["samples"] = 5;
  doc["duration_s"] = 0.3;
  doc["output"]["impedance_fit_start_s"] = 0.1;
  const fs::path own = base / "own_spec.json";
  std::ofstream(own) << doc.dump(2);
  const std::string bare =
      env + "bash " + shell_quote(source_path("scripts/parallel_montecarlo.sh").string()) + " " +
      shell_quote(own.string()) + " " + shell_quote((base / "bare").string()) + " 2 >/dev/null";
  REQUIRE(std::system(bare.c_str()) == 0);
  CHECK(read_all(base / "single" / "samples.csv") ==
        read_all(base / "bare" / "merged" / "samples.csv"));
  // Run again with another campaign: the shards refuse it, and the old shards are not merged
  // as if they were its result.
  const std::string other =
      env + "bash " + shell_quote(source_path("scripts/parallel_montecarlo.sh").string()) + " " +
      shell_quote(own.string()) + " " + shell_quote((base / "bare").string()) +
      " 2 -- --samples 6 >/dev/null 2>&1";
  const int status = std::system(other.c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
}

TEST_CASE("the shipped campaigns are the paper's specs plus a campaign block", "[montecarlo]") {
  for (const char* setting : {"low", "high"}) {
    auto paper = nlohmann::json::parse(
        read_all(source_path(std::string("experiments/paper_") + setting + "_impedance.json")));
    auto mc = nlohmann::json::parse(
        read_all(source_path(std::string("experiments/campaign_") + setting + "_impedance.json")));
    CHECK(mc["campaign"]["perturbation"]["relative"] == paper["plant"]["relative_norm"]);
    for (auto* doc : {&paper, &mc})
      for (const char* key : {"name", "description", "plant", "campaign"}) doc->erase(key);
    CHECK(paper == mc);
  }
}

TEST_CASE("montecarlo progress: jsonl reports every sample for machines, and CI gets no bar",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_progress";
  fs::remove_all(base);
  std::string args = campaign_args(4);
  args.replace(args.find("--progress none"), 15, "--progress jsonl");
  const Run r = run_rpbc(args + out_arg(base / "jsonl"));
  REQUIRE(r.exit_code == 0);
  std::istringstream lines(r.err);
  std::string line;
  long last_done = 0;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);  // every line, notes included
    if (j["event"] != "progress") continue;      // a warning
    CHECK(j["done"].get<long>() == last_done + 1);
    CHECK(j["total"] == 4);
    CHECK(j.contains("eta_s"));
    CHECK(j.contains("samples_per_second"));
    last_done = j["done"];
    ++n;
  }
  CHECK(n == 4);
  // stderr is not a terminal here: auto means no bar.
  std::string quiet = campaign_args(4);
  quiet.replace(quiet.find("--progress none"), 15, "--progress auto");
  const Run q = run_rpbc(quiet + out_arg(base / "auto"));
  REQUIRE(q.exit_code == 0);
  CHECK(q.err.find('\r') == std::string::npos);
  CHECK(run_rpbc(campaign_args(4) + " --progress fancy" + out_arg(base / "bad")).exit_code == 2);
  CHECK_FALSE(fs::exists(base / "bad"));  // refused before any work
}

TEST_CASE("campaign checks bound failure categories, 0 when none occurred", "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_failure_checks";
  fs::remove_all(base);
  // Every draw rejected: all samples end as non_physical_plant, none diverges.
  const std::string args =
      campaign_args(3) +
      " --set /campaign/perturbation/relative=5 --set /campaign/perturbation/max_redraws=0"
      " --set '/campaign/checks=[{\"metric\": \"/failures/diverged/count\", \"max\": 0}, "
      "{\"metric\": \"/failures/non_physical_plant/count\", \"max\": 0}]'";
  const Run r = run_rpbc(args + " --out " + shell_quote((base / "all_failed").string()));
  INFO(r.err);
  REQUIRE(r.exit_code == 3);
  const auto s = nlohmann::json::parse(read_all(base / "all_failed" / "summary.json"));
  REQUIRE(s["succeeded"] == 0);
  bool diverged_passed = false, non_physical_failed = false;
  for (const auto& c : s["checks"]) {
    if (c["metric"] == "/failures/diverged/count") diverged_passed = c["passed"] && c["value"] == 0;
    if (c["metric"] == "/failures/non_physical_plant/count")
      non_physical_failed = !c["passed"] && c["value"] == 3;
  }
  CHECK(diverged_passed);
  CHECK(non_physical_failed);
  CHECK_FALSE(s["failures"].contains("diverged"));  // the summary itself lists what occurred
  // The sensitivity table says why it is empty.
  CHECK_THAT(read_all(base / "all_failed" / "sensitivity.csv"),
             Catch::Contains("no sample succeeded") &&
                 !Catch::Contains("the metric is the same in every sample"));
  // Its replay reports what a run that never started has: no metric (null, never 0). Forced
  // into the directory of an earlier run, it leaves none of that run's time series or trace.
  const std::string paper =
      shell_quote(source_path("experiments/paper_low_impedance.json").string());
  REQUIRE(run_rpbc("simulate " + paper + " --set /duration_s=0.1 --solver-trace --quiet --out " +
                   shell_quote((base / "replay").string()))
              .exit_code == 0);
  REQUIRE(fs::exists(base / "replay" / "timeseries.csv"));
  const Run replay = run_rpbc("simulate " + paper +
                              " --sample 1 --seed 11 --set /campaign/perturbation/relative=5"
                              " --set /campaign/perturbation/max_redraws=0 --force --quiet --out " +
                              shell_quote((base / "replay").string()));
  CHECK(replay.exit_code == 3);
  CHECK_FALSE(fs::exists(base / "replay" / "timeseries.csv"));
  CHECK_FALSE(fs::exists(base / "replay" / "solver_trace.csv"));
  const auto rs = nlohmann::json::parse(read_all(base / "replay" / "summary.json"));
  CHECK(rs["failure"] == "non_physical_plant");
  for (const char* p : {"/end_time_s", "/energy_consumed_J", "/lyapunov/max",
                        "/min_mass_matrix_eigenvalue", "/joints/knee/peak_square_error",
                        "/contacts/toe/peak_normal_force_N", "/impedance/knee/attained/k"})
    CHECK(rs.at(nlohmann::json::json_pointer(p)).is_null());
  CHECK(rs["impedance"]["knee"]["target"]["k"].is_number());  // the spec's, known without a run
  // A category that does not exist is a user error, with the pointer and a hint.
  const Run bad = run_rpbc(campaign_args(2) +
                           " --set '/campaign/checks=[{\"metric\": \"/failures/nope/count\", "
                           "\"max\": 0}]' --out " +
                           shell_quote((base / "bad").string()));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Contains("/campaign/checks/0/metric"));
  // Only the count exists for a category that did not occur: a check on another field is
  // refused before the run, not an internal error after it.
  const Run first = run_rpbc(campaign_args(2) +
                             " --set '/campaign/checks=[{\"metric\": "
                             "\"/failures/diverged/first_sample\", \"max\": 0}]' --out " +
                             shell_quote((base / "first").string()));
  CHECK(first.exit_code == 2);
  CHECK_THAT(first.err, Catch::Contains("/campaign/checks/0/metric"));
}

TEST_CASE("a resume checks a finished campaign's files and repairs what a kill left",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_finished_resume";
  fs::remove_all(base);
  const fs::path ref = base / "ref";
  REQUIRE(run_rpbc(campaign_args(4) + out_arg(ref)).exit_code == 0);
  auto copy = [&](const std::string& name) {
    fs::copy(ref, base / name, fs::copy_options::recursive);
    return base / name;
  };
  // Lost reports and a kill's leftovers (a temporary, the identity file): written again, the
  // leftovers removed, the same results.
  const fs::path lost = copy("lost");
  fs::remove(lost / "summary.json");
  std::ofstream(lost / "manifest.json.tmp.999999999.1") << "half";
  std::ofstream(lost / "campaign.partial.json") << "{}";
  const Run repaired = run_rpbc(campaign_args(4) + " --resume" + out_arg(lost));
  INFO(repaired.err);
  CHECK(repaired.exit_code == 0);
  require_same_results(ref, lost);
  const auto timing = nlohmann::json::parse(read_all(lost / "summary.json"))["timing"];
  CHECK(timing["samples_computed"] == 4);  // from the manifest: a merge sums it
  CHECK(timing["samples_per_second"].get<double>() > 0);
  CHECK_FALSE(fs::exists(lost / "manifest.json.tmp.999999999.1"));
  CHECK_FALSE(fs::exists(lost / "campaign.partial.json"));
  // Killed while writing the reports (samples.csv complete, the identity still there): a plain
  // rerun is pointed to --resume, not to --force, which would throw the samples away.
  const fs::path reports = copy("reports");
  for (const char* f : {"summary.json", "sensitivity.csv", "manifest.json"})
    fs::remove(reports / f);
  std::ofstream(reports / "campaign.partial.json") << "{}";
  const Run rerun = run_rpbc(campaign_args(4) + out_arg(reports));
  CHECK(rerun.exit_code == 2);
  CHECK_THAT(rerun.err, Catch::Contains("interrupted campaign"));
  CHECK_THAT(rerun.err, Catch::Contains("--resume"));
  // An edited samples.csv: refused, not trusted for the exit code.
  const fs::path edited = copy("edited");
  std::string rows = read_all(edited / "samples.csv");
  rows[rows.find_last_of("0123456789")] ^= 1;  // a digit of the last cell changed
  std::ofstream(edited / "samples.csv", std::ios::binary | std::ios::trunc) << rows;
  const Run refused = run_rpbc(campaign_args(4) + " --resume" + out_arg(edited));
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Catch::Contains("changed since the campaign finished"));
  // Rows of an interrupted campaign without its identity: refused, not silently discarded.
  const fs::path orphan = base / "orphan";
  fs::create_directories(orphan);
  fs::copy_file(ref / "samples.csv", orphan / "samples.csv.partial");
  const Run orphaned = run_rpbc(campaign_args(4) + " --resume" + out_arg(orphan));
  CHECK(orphaned.exit_code == 2);
  CHECK_THAT(orphaned.err, Catch::Contains("without its identity"));
  CHECK(read_all(orphan / "samples.csv.partial") == read_all(ref / "samples.csv"));
  // An empty --seed (an unset variable) is refused, not read as the spec's seed.
  for (const std::string& cmd :
       {campaign_args(2) + " --seed ''" + out_arg(base / "seed"),
        "simulate " + shell_quote(source_path("experiments/paper_low_impedance.json").string()) +
            " --sample 1 --seed ''" + out_arg(base / "seed")}) {
    const Run r = run_rpbc(cmd);
    INFO(cmd);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("--seed"));
  }
  CHECK_FALSE(fs::exists(base / "seed"));
}

TEST_CASE("merge refuses a shard whose summary or resolved spec changed after it finished",
          "[cli][montecarlo]") {
  const fs::path base = cli_temp_dir() / "mc_merge_tamper";
  fs::remove_all(base);
  for (const char* k : {"1", "2"})
    REQUIRE(
        run_rpbc(campaign_args(4) + " --shard " + k + "/2" + out_arg(base / (std::string("s") + k)))
            .exit_code == 0);
  auto tampered = [&](const std::string& name, const std::string& file, auto edit) {
    const fs::path dir = base / name;
    fs::copy(base / "s1", dir, fs::copy_options::recursive);
    auto doc = nlohmann::json::parse(read_all(dir / file));
    edit(doc);
    std::ofstream(dir / file, std::ios::trunc) << doc.dump(2);
    return dir;
  };
  const fs::path rho = tampered("rho", "summary.json", [](auto& s) { s["plants"]["rho"] = 123; });
  const fs::path spec =
      tampered("spec", "manifest.json", [](auto& m) { m["resolved_spec"]["duration_s"] = 0.3; });
  for (const auto& [dir, what] : {std::pair{rho, std::string("summary.json")},
                                  std::pair{spec, std::string("/resolved_spec")}}) {
    const Run r =
        run_rpbc("merge " + shell_quote((base / ("out_" + dir.filename().string())).string()) +
                 " " + shell_quote(dir.string()) + " " + shell_quote((base / "s2").string()));
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(what));
    CHECK_THAT(r.err, Catch::Contains("changed since its campaign finished"));
  }
}
