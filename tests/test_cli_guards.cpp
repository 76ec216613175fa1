// Guards against mistakes that used to cost results: a report path that would overwrite an
// input or an existing file, or that fails only after the run; an OUT that is one of its own
// shards; a resume into another command's directory or past an edited row; flags with
// impossible values; and machine-readable stderr under --progress jsonl.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "io/sha256.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {
const std::string kShort = " --set /duration_s=0.1 --set /output/impedance_fit_start_s=0.05";

std::string paper_low() {
  return shell_quote(source_path("experiments/paper_low_impedance.json").string());
}
std::string campaign(int samples, const fs::path& out) {
  return "montecarlo " + paper_low() + " --samples " + std::to_string(samples) + " --seed 5" +
         kShort + " --progress none --quiet --out " + shell_quote(out.string());
}
std::string q(const fs::path& p) {
  return shell_quote(p.string());
}
}  // namespace

TEST_CASE(
    "a JUnit report path is checked before the run: never an input, an existing file or a lost run",
    "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_junit";
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path spec = base / "spec.json";
  fs::copy_file(source_path("experiments/paper_low_impedance.json"), spec);
  // The copy reads the shipped model and gait data.
  std::string text = read_all(spec);
  for (const std::string dir : {"models/", "data/"}) {
    std::string quoted(1, '"'), absolute(1, '"');
    quoted.append(dir);
    absolute.append(source_path("experiments").string()).append("/").append(dir);
    text.replace(text.find(quoted), quoted.size(), absolute);
  }
  std::ofstream(spec, std::ios::trunc) << text;
  const std::string original = read_all(spec);
  const std::string simulate = "simulate " + q(spec) + kShort + " --quiet --out ";

  struct Case {
    std::string junit, expect;
  } cases[] = {
      {q(spec), "is an input of this run"},
      {q(base / "existing.xml"), "already exists"},
      {q(base / "no" / "such" / "dir" / "j.xml"), "does not exist"},
      {q(base), "is a directory"},
      {"''", "the file name is empty"},
  };
  std::ofstream(base / "existing.xml") << "keep";
  for (const auto& c : cases) {
    const fs::path out = base / "out";
    const Run r = run_rpbc(simulate + q(out) + " --junit " + c.junit);
    INFO(c.junit << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("--junit") && Catch::Contains(c.expect));
    CHECK_FALSE(fs::exists(out));  // refused before any work
  }
  CHECK(read_all(spec) == original);
  CHECK(read_all(base / "existing.xml") == "keep");
  // Inside (or above) the --out the run creates, and over an existing file with --force: fine.
  CHECK(
      run_rpbc(simulate + q(base / "a" / "b") + " --junit " + q(base / "a" / "j.xml")).exit_code ==
      0);
  CHECK(fs::exists(base / "a" / "j.xml"));
  CHECK(run_rpbc(simulate + q(base / "c") + " --force --junit " + q(base / "existing.xml"))
            .exit_code == 0);
  CHECK_THAT(read_all(base / "existing.xml"), Catch::Contains("<testsuites"));
}

TEST_CASE("merge refuses an OUT that is one of its shards, and rows whose seed is not theirs",
          "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_merge";
  fs::remove_all(base);
  for (const std::string k : {"1", "2"}) {
    std::string shard = " --shard ";
    shard.append(k).append("/2");
    REQUIRE(run_rpbc(campaign(4, base / ("s" + k)) + shard).exit_code == 0);
  }
  const std::string shard1 = read_all(base / "s1" / "samples.csv");
  // A shard of another seed: the message names the field where the campaigns part.
  std::string other = campaign(4, base / "seed9") + " --shard 2/2";
  other.replace(other.find("--seed 5"), 8, "--seed 9");
  REQUIRE(run_rpbc(other).exit_code == 0);
  const Run mixed =
      run_rpbc("merge " + q(base / "mixed") + " " + q(base / "s1") + " " + q(base / "seed9"));
  CHECK(mixed.exit_code == 2);
  CHECK_THAT(mixed.err, Catch::Contains("their resolved specs differ at /campaign/seed"));
  const Run onto =
      run_rpbc("merge --force " + q(base / "s1") + " " + q(base / "s1") + " " + q(base / "s2"));
  CHECK(onto.exit_code == 2);
  CHECK_THAT(onto.err, Catch::Contains("OUT is shard 1"));
  CHECK(read_all(base / "s1" / "samples.csv") == shard1);

  // Shard 2's first row with another seed, its manifest's hash updated to match: a forgery
  // that only the seed rule (sample i's seed follows from the master seed and i) catches.
  const fs::path forged = base / "forged";
  fs::copy(base / "s2", forged);
  std::string rows = read_all(forged / "samples.csv");
  const std::size_t row = rows.find('\n') + 1, seed = rows.find(',', row) + 1;
  rows.replace(seed, rows.find(',', seed) - seed, "12345");
  std::ofstream(forged / "samples.csv", std::ios::trunc | std::ios::binary) << rows;
  auto manifest = nlohmann::json::parse(read_all(forged / "manifest.json"));
  manifest["files"]["samples.csv"]["sha256"] = rpbc::io::sha256_file_hex(forged / "samples.csv");
  std::ofstream(forged / "manifest.json", std::ios::trunc) << manifest.dump();
  const Run r = run_rpbc("merge " + q(base / "m") + " " + q(base / "s1") + " " + q(forged));
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("its seed 12345 is not sample 2's"));
  CHECK_FALSE(fs::exists(base / "m" / "samples.csv"));

  // A hand-edited manifest: the field is named by file and pointer, and a fractional shard
  // index is not truncated into a valid one.
  struct Edit {
    const char* pointer;
    nlohmann::json value;  // null: removed
    const char* expected;
  } edits[] = {
      {"/campaign/shard/index", "2", "manifest.json: /campaign/shard/index: must be an integer"},
      {"/campaign/shard/index", 2.7, "manifest.json: /campaign/shard/index: must be an integer"},
      {"/files/samples.csv/sha256", nullptr, "manifest.json: /files/samples.csv/sha256: missing"},
  };
  int i = 0;
  for (const auto& e : edits) {
    const fs::path edited = base / ("edited" + std::to_string(i++));
    fs::copy(base / "s2", edited);
    auto m = nlohmann::json::parse(read_all(edited / "manifest.json"));
    const nlohmann::json::json_pointer ptr(e.pointer);
    if (e.value.is_null())
      m.at(ptr.parent_pointer()).erase(ptr.back());
    else
      m[ptr] = e.value;
    std::ofstream(edited / "manifest.json", std::ios::trunc) << m.dump();
    const Run bad = run_rpbc("merge " + q(base / ("out" + std::to_string(i))) + " " +
                             q(base / "s1") + " " + q(edited));
    INFO(e.pointer << " = " << e.value.dump() << "\n" << bad.err);
    CHECK(bad.exit_code == 2);
    CHECK_THAT(bad.err, Catch::Contains(e.expected));
  }
}

TEST_CASE("optimize --resume continues only an optimisation, and not with --evaluate",
          "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_optimize";
  fs::remove_all(base);
  REQUIRE(run_rpbc(campaign(2, base / "mc")).exit_code == 0);
  const std::string before = read_all(base / "mc" / "summary.json");
  const std::string optimize =
      "optimize " + shell_quote(source_path("experiments/optimize_balanced.json").string()) +
      kShort + " --max-evaluations 2 --quiet";
  const Run into = run_rpbc(optimize + " --resume --out " + q(base / "mc"));
  CHECK(into.exit_code == 2);
  CHECK_THAT(into.err, Catch::Contains("not an optimisation directory"));
  CHECK(read_all(base / "mc" / "summary.json") == before);
  CHECK(run_rpbc(optimize + " --evaluate --resume --out " + q(base / "opt")).exit_code == 2);
  CHECK_FALSE(fs::exists(base / "opt"));
  // And a campaign continues only a campaign.
  REQUIRE(run_rpbc("simulate " + paper_low() + kShort + " --quiet --out " + q(base / "sim"))
              .exit_code == 0);
  const Run mc_into = run_rpbc(campaign(2, base / "sim") + " --resume");
  CHECK(mc_into.exit_code == 2);
  CHECK_THAT(mc_into.err, Catch::Contains("not a campaign"));
}

TEST_CASE("flags with impossible values are refused naming the flag", "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_flags";
  fs::remove_all(base);
  struct Case {
    std::string args, expect;
  } cases[] = {
      {campaign(2, base / "t") + " --threads 50000", "--threads: must be 0"},
      {campaign(2, base / "t") + " --seed abc", "--seed: expected an integer"},
      {campaign(2, base / "t") + " --seed 18446744073709551616", "--seed: expected an integer"},
      {campaign(2, base / "t") + " --seed 9007199254740992", "--seed: expected an integer"},
      {"simulate " + paper_low() + " --sample -1", "--sample: expected a sample index"},
      {"simulate " + paper_low() + " --bogus", "rpbc: error: "},
      {"sweep " + paper_low() + " --dry-run", "--vary is required"},
      {"sweep " + paper_low() + " --dry-run --set /duration_s=0.2 --vary /duration_s=0.1,0.3",
       "also varied by --vary"},
  };
  for (const auto& c : cases) {
    const Run r = run_rpbc(c.args);
    INFO(c.args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expect));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one message
  }
  CHECK_FALSE(fs::exists(base / "t"));
}

TEST_CASE("spec mistakes made through --set or a missing file name the spec, pointer and cause",
          "[cli][guards]") {
  const fs::path out = cli_temp_dir() / "guards_spec";
  fs::remove_all(out);
  struct Case {
    std::string set, expect;
  } cases[] = {
      {"/duration_s=abc", "/duration_s: expected number, got string"},
      {"/controller/impedance/kne/b=1", "/controller/impedance/kne: no joint named \"kne\""},
      // A misspelt joint whose block also fails the schema: the joint is named, not the key.
      {R"(/controller/impedance/knew={"b": 1})",
       "/controller/impedance/knew: no joint named \"knew\""},
      {R"(/reference/joints/ankel={"kind": "constant"})", "/reference/joints/ankel: no joint"},
      {"/model=models/nope.json", "/model: no such file"},
      {"/reference/gait_csv=data/nope.csv", "/reference/gait_csv: no such file"},
      {"/name=\"../../escape\"", "/name"},
      {"/name=\"a\\nb\"", "/name"},
      {R"(/checks=[{"metric": "/contacts/toe/peak_normal_force_N", "min": 10, "max": 1}])",
       "/checks/0: min 10 is above max 1"},
  };
  for (const auto& c : cases) {
    const Run r =
        run_rpbc("simulate " + paper_low() + " --out " + q(out) + " --set " + shell_quote(c.set));
    INFO(c.set << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("paper_low_impedance.json: " + c.expect));
    CHECK_THAT(r.err, Catch::Contains("the value comes from --set"));
    CHECK_FALSE(fs::exists(out));
    // validate says what a run would say, word for word, and a sweep the same with its point.
    const Run v = run_rpbc("validate " + paper_low() + " --set " + shell_quote(c.set));
    CHECK(v.exit_code == 2);
    CHECK(v.err == r.err);
    const Run s =
        run_rpbc("sweep " + paper_low() + " --dry-run --vary /output/rate_hz=1000,500 --set " +
                 shell_quote(c.set));
    CHECK(s.exit_code == 2);
    CHECK_THAT(s.err, Catch::StartsWith(r.err.substr(0, r.err.find(" (hint: "))) &&
                          Catch::Contains("(sweep point 0 of 2)"));
  }
  // A belt 20 m up: the preload is out of the slide's reach, said with the gap, not blamed on
  // the joint.
  const Run far = run_rpbc("simulate " + paper_low() + " --out " + q(out) +
                           " --set /environment/surface_height_m=20");
  INFO(far.err);
  CHECK(far.exit_code == 2);
  CHECK_THAT(far.err, Catch::Contains("/reference/joints/hip/offset/preload_m: no offset of joint "
                                      "\"hip\" within ±10 m gives this preload") &&
                          Catch::Contains("check the units") && !Catch::Contains("does not raise"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("a replay's manifest names its sample, and every manifest the input files' hashes",
          "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_manifest";
  fs::remove_all(base);
  const Run r = run_rpbc("simulate " + paper_low() + " --sample 3 --seed 7" + kShort +
                         " --quiet --out " + q(base / "replay"));
  REQUIRE(r.exit_code == 0);
  const auto m = nlohmann::json::parse(read_all(base / "replay" / "manifest.json"));
  CHECK(m["sample"]["index"] == 3);
  CHECK(m["sample"]["master_seed"] == 7);
  const auto s = nlohmann::json::parse(read_all(base / "replay" / "summary.json"));
  CHECK(m["sample"] == s["sample"]);
  CHECK(m["inputs_sha256"]["model"] ==
        rpbc::io::sha256_file_hex(source_path("experiments/models/prosthesis_test_robot.json")));
  CHECK(m["inputs_sha256"]["gait_csv"] ==
        rpbc::io::sha256_file_hex(source_path("experiments/data/winter_stride.csv")));
}

TEST_CASE(
    "progress as JSON lines keeps every stderr line JSON, warnings and interruptions included",
    "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_jsonl";
  fs::remove_all(base);
  // impedance_fit_start_s at the end of the run: a warning before the first sample.
  std::string args = campaign(3, base / "mc") + " --set /output/impedance_fit_start_s=0.1";
  args.replace(args.find("--progress none"), 15, "--progress jsonl");
  const Run r = run_rpbc(args);
  REQUIRE(r.exit_code == 0);
  std::istringstream lines(r.err);
  std::string line;
  int warnings = 0, progress = 0;
  while (std::getline(lines, line)) {
    INFO(line);
    const auto j = nlohmann::json::parse(line);  // throws on a line that is not JSON
    warnings += j["event"] == "warning" ? 1 : 0;
    progress += j["event"] == "progress" ? 1 : 0;
  }
  CHECK(warnings == 2);  // the fit window, and the default perturbation
  CHECK(progress == 3);
}

TEST_CASE("two runs never write one directory, and an interrupted campaign is pointed to --resume",
          "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_lock";
  fs::remove_all(base);
  fs::create_directories(base / "busy");
  // Another process's run holds the directory (flock, as rpbc's own runs do).
  const int fd = ::open((base / "busy").c_str(), O_RDONLY | O_DIRECTORY);
  REQUIRE(fd >= 0);
  REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
  const Run busy = run_rpbc(campaign(2, base / "busy"));
  CHECK(busy.exit_code == 2);
  CHECK_THAT(busy.err, Catch::Contains("another rpbc run is writing into this directory"));
  const Run sim =
      run_rpbc("simulate " + paper_low() + kShort + " --quiet --out " + q(base / "busy"));
  CHECK(sim.exit_code == 2);
  CHECK(fs::is_empty(base / "busy"));
  ::close(fd);
  CHECK(run_rpbc(campaign(2, base / "busy")).exit_code == 0);  // free again

  // What an interrupted campaign leaves: without --resume, the hint says how to continue.
  fs::create_directories(base / "interrupted");
  std::ofstream(base / "interrupted" / "samples.csv.partial") << "index\n";
  const Run again = run_rpbc(campaign(2, base / "interrupted"));
  CHECK(again.exit_code == 2);
  CHECK_THAT(again.err,
             Catch::Contains("an interrupted campaign is here") && Catch::Contains("--resume"));
}

TEST_CASE("an experiment spec given as a model file is called what it is", "[cli][guards]") {
  const Run model = run_rpbc("model " + paper_low());
  CHECK(model.exit_code == 2);
  CHECK_THAT(model.err, Catch::Contains("this is an experiment spec, not a model file"));
  const Run as_model =
      run_rpbc("simulate " + paper_low() + " --set /model=paper_low_impedance.json --out " +
               q(cli_temp_dir() / "guards_model"));
  CHECK(as_model.exit_code == 2);
  CHECK_THAT(as_model.err, Catch::Contains("/model: ") && Catch::Contains("is an experiment spec"));
}

TEST_CASE("an input file that cannot be read says where the spec names it", "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_inputs";
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path not_json = base / "notes.txt", too_large = base / "stride.csv";
  std::ofstream(not_json) << "root:x:0:0\n";
  std::ofstream(too_large) << "t,x\n";
  fs::resize_file(too_large, 17u * 1024 * 1024);  // past the gait table's size limit (sparse)
  auto simulate = [&](const std::string& set, const char* out) {
    return run_rpbc("simulate " + paper_low() + " --set " + set + " --out " + q(base / out));
  };
  // A model that is not JSON: the file's own error, and the spec's pointer that named it.
  const Run model = simulate("/model=" + q(not_json), "a");
  CHECK(model.exit_code == 2);
  CHECK_THAT(model.err, Catch::Contains(not_json.string() + ": invalid JSON") &&
                            Catch::Contains("the file /model names (") &&
                            Catch::Contains("after any --set)"));
  // The same for a gait table too large to be one, and for one that is not a CSV (its errors
  // name a line of the file, and still the pointer).
  for (const fs::path& gait : {too_large, not_json}) {
    const Run r = simulate("/reference/gait_csv=" + q(gait), "b");
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(gait.string() + ": ") &&
                          Catch::Contains("the file /reference/gait_csv names ("));
  }
  // An unreadable gait table says why (when this user cannot read it: root can).
  std::ofstream(too_large, std::ios::trunc) << "t,x\n0,1\n";
  fs::permissions(too_large, fs::perms::none);
  if (!std::ifstream(too_large)) {
    const Run denied = simulate("/reference/gait_csv=" + q(too_large), "c");
    CHECK(denied.exit_code == 2);
    CHECK_THAT(denied.err, Catch::Contains("cannot open file: Permission denied"));
  }
  fs::permissions(too_large, fs::perms::owner_all);
  for (const char* out : {"a", "b", "c"}) CHECK(!fs::exists(base / out));
}

TEST_CASE("a campaign of a spec that does not say how to perturb says that the default applies",
          "[cli][guards]") {
  const fs::path base = cli_temp_dir() / "guards_defaults";
  fs::remove_all(base);
  const Run r = run_rpbc(campaign(2, base / "mc"));
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains("no /campaign/perturbation: the default applies"));
  const Run replay = run_rpbc("simulate " + paper_low() + " --sample 1" + kShort +
                              " --quiet --out " + q(base / "replay"));
  CHECK(replay.exit_code == 0);
  CHECK_THAT(replay.err, Catch::Contains("no /campaign/perturbation"));
  const Run with_block = run_rpbc(
      "montecarlo " + shell_quote(source_path("experiments/campaign_low_impedance.json").string()) +
      " --samples 2" + kShort + " --progress none --quiet --out " + q(base / "with"));
  CHECK(with_block.exit_code == 0);
  CHECK_THAT(with_block.err, !Catch::Contains("/campaign/perturbation"));
}
