// `rpbc sweep` end to end: every row is what a separate `rpbc simulate` (or `rpbc montecarlo`)
// with the same --set gives, the same bytes for any thread count, user errors before any
// work, --dry-run, the spec's checks per point, and --resume.
#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "campaign/samples_file.hpp"
#include "cli_support.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {

const std::string kPlanar = source_path("experiments/planar_2link_sinusoid.json").string();
const std::string kPaper = source_path("experiments/paper_low_impedance.json").string();

// The small two-link task, shortened: a run takes a few milliseconds.
const std::string kPlanarSets = " --set /duration_s=0.5";
const std::string kPlanarAxes =
    " --vary /controller/K/shoulder=40,60 --vary /controller/Lambda/elbow=15,25";

std::string sweep_planar(const std::string& extra) {
  return "sweep " + shell_quote(kPlanar) + kPlanarSets + kPlanarAxes + " --progress none" + extra;
}

std::string out_arg(const fs::path& dir) {
  return " --out " + shell_quote(dir.string());
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    REQUIRE(it != header.end());
    return static_cast<std::size_t>(it - header.begin());
  }
};

Table read_table(const fs::path& csv) {
  std::istringstream in(read_all(csv));
  Table t;
  std::string line;
  REQUIRE(std::getline(in, line));
  t.header = rpbc::campaign::split_csv_line(line);
  while (std::getline(in, line)) {
    t.rows.push_back(rpbc::campaign::split_csv_line(line));
    REQUIRE(t.rows.back().size() == t.header.size());
  }
  return t;
}

// A cell compared exactly with a summary value: empty is null.
void require_same_value(const std::string& cell, const nlohmann::json& value,
                        const std::string& what) {
  INFO(what << " = \"" << cell << "\" vs " << value.dump());
  if (cell.empty()) {
    CHECK(value.is_null());
    return;
  }
  double x = 0;
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  REQUIRE(r.ec == std::errc());
  REQUIRE(value.is_number());
  CHECK(x == value.get<double>());
}

nlohmann::json summary_without_timing(const fs::path& dir) {
  auto s = nlohmann::json::parse(read_all(dir / "summary.json"));
  s.erase("timing");
  return s;
}

}  // namespace

TEST_CASE("sweep: every row equals a separate rpbc simulate with the same --set", "[cli][sweep]") {
  const fs::path base = cli_temp_dir() / "sweep_simulate";
  fs::remove_all(base);
  const Run sweep = run_rpbc(sweep_planar(" --threads 2" + out_arg(base / "sweep")));
  INFO(sweep.err);
  REQUIRE((sweep.exit_code == 0 || sweep.exit_code == 3));
  const Table t = read_table(base / "sweep" / "sweep.csv");
  REQUIRE(t.rows.size() == 4);
  REQUIRE(t.header.size() > 6);
  CHECK(std::vector<std::string>(t.header.begin(), t.header.begin() + 5) ==
        std::vector<std::string>{"point", "/controller/K/shoulder", "/controller/Lambda/elbow",
                                 "status", "reason"});
  const std::vector<std::pair<std::string, std::string>> grid = {
      {"40", "15"}, {"40", "25"}, {"60", "15"}, {"60", "25"}};
  bool any_failed = false;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& row = t.rows[i];
    CHECK(row[0] == std::to_string(i));
    CHECK(row[1] == grid[i].first);
    CHECK(row[2] == grid[i].second);
    const fs::path dir = base / ("simulate" + std::to_string(i));
    const Run sim =
        run_rpbc("simulate " + shell_quote(kPlanar) + kPlanarSets +
                 " --set /controller/K/shoulder=" + grid[i].first +
                 " --set /controller/Lambda/elbow=" + grid[i].second + " --quiet" + out_arg(dir));
    REQUIRE((sim.exit_code == 0 || sim.exit_code == 3));
    CHECK((row[3] == "ok") == (sim.exit_code == 0));
    any_failed = any_failed || sim.exit_code != 0;
    // The point's summary is simulate's, byte for byte; the row holds its metrics exactly.
    const std::string text = read_all(dir / "summary.json");
    CHECK(read_all(base / "sweep" / "points" / std::to_string(i) / "summary.json") == text);
    const auto summary = nlohmann::json::parse(text);
    for (std::size_t c = 5; c < t.header.size(); ++c)
      require_same_value(row[c], summary.at(nlohmann::json::json_pointer("/" + t.header[c])),
                         t.header[c]);
  }
  CHECK(sweep.exit_code == (any_failed ? 3 : 0));
  const auto m = nlohmann::json::parse(read_all(base / "sweep" / "manifest.json"));
  CHECK(m["kind"] == "sweep");
  CHECK(m["point_count"] == 4);
  CHECK(m["axes"][0]["pointer"] == "/controller/K/shoulder");
  CHECK(m["axes"][0]["values"] == nlohmann::json::array({40, 60}));
  CHECK(m["points"][3]["vary"][1]["value"] == 25);
  CHECK(m["resolved_base_spec"]["duration_s"] == 0.5);
  CHECK(m["provenance"].contains("git_commit"));
  CHECK(m["files"]["sweep.csv"]["sha256"].get<std::string>().size() == 64);
}

TEST_CASE("sweep: a point of a spec with an /optimize block reports simulate's objective",
          "[cli][sweep]") {
  // The point keeps has_objective, not its document: its summary is still simulate's.
  const fs::path base = cli_temp_dir() / "sweep_objective";
  fs::remove_all(base);
  const std::string spec = shell_quote(source_path("experiments/optimize_balanced.json").string());
  const Run sweep = run_rpbc("sweep " + spec +
                             " --set /duration_s=0.1 --vary /controller/K/hip=255,260 --quiet "
                             "--progress none" +
                             out_arg(base / "sweep"));
  INFO(sweep.err);
  REQUIRE(sweep.exit_code == 0);
  const Run sim =
      run_rpbc("simulate " + spec + " --set /duration_s=0.1 --set /controller/K/hip=260 --quiet" +
               out_arg(base / "simulate"));
  REQUIRE(sim.exit_code == 0);
  const std::string text = read_all(base / "simulate" / "summary.json");
  CHECK(nlohmann::json::parse(text).contains("objective"));
  CHECK(read_all(base / "sweep" / "points" / "1" / "summary.json") == text);
}

TEST_CASE("sweep: sweep.csv is byte-identical for 1 and 2 threads, and --force", "[cli][sweep]") {
  const fs::path base = cli_temp_dir() / "sweep_threads";
  fs::remove_all(base);
  const Run one = run_rpbc(sweep_planar(" --threads 1 --quiet" + out_arg(base / "t1")));
  INFO(one.err);
  REQUIRE((one.exit_code == 0 || one.exit_code == 3));
  const Run two = run_rpbc(sweep_planar(" --threads 2 --quiet" + out_arg(base / "t2")));
  REQUIRE(two.exit_code == one.exit_code);
  CHECK(read_all(base / "t1" / "sweep.csv") == read_all(base / "t2" / "sweep.csv"));
  for (int i = 0; i < 4; ++i) {
    const fs::path p = fs::path("points") / std::to_string(i) / "summary.json";
    CHECK(read_all(base / "t1" / p) == read_all(base / "t2" / p));
  }
  // An existing sweep is kept unless --force; a forced smaller sweep leaves no stale points.
  const Run again = run_rpbc(sweep_planar(" --quiet" + out_arg(base / "t1")));
  CHECK(again.exit_code == 2);
  CHECK(again.err.find("already holds results") != std::string::npos);
  const Run forced = run_rpbc("sweep " + shell_quote(kPlanar) + kPlanarSets +
                              " --vary /controller/K/shoulder=40 --progress none --quiet --force" +
                              out_arg(base / "t1"));
  CHECK((forced.exit_code == 0 || forced.exit_code == 3));
  CHECK(fs::exists(base / "t1" / "points" / "0" / "summary.json"));
  CHECK_FALSE(fs::exists(base / "t1" / "points" / "1"));
  CHECK(read_table(base / "t1" / "sweep.csv").rows.size() == 1);
}

TEST_CASE("sweep: a campaign point's row equals the montecarlo summary of that point",
          "[cli][sweep]") {
  const fs::path base = cli_temp_dir() / "sweep_campaign";
  fs::remove_all(base);
  const std::string sets = " --set /duration_s=0.4 --set /output/impedance_fit_start_s=0.2";
  const Run sweep =
      run_rpbc("sweep " + shell_quote(kPaper) + sets +
               " --vary /controller/robust/epsilon=50,100 --samples 4 --seed 11 --threads 2"
               " --progress none --quiet" +
               out_arg(base / "sweep"));
  INFO(sweep.err);
  REQUIRE(sweep.exit_code == 0);
  const Table t = read_table(base / "sweep" / "sweep.csv");
  REQUIRE(t.rows.size() == 2);
  CHECK(std::vector<std::string>(t.header.begin(), t.header.begin() + 6) ==
        std::vector<std::string>{"point", "/controller/robust/epsilon", "status", "reason",
                                 "samples_ok", "samples_failed"});
  const std::string eps[] = {"50", "100"};
  for (std::size_t i = 0; i < 2; ++i) {
    const fs::path dir = base / ("mc" + std::to_string(i));
    const Run mc = run_rpbc(
        "montecarlo " + shell_quote(kPaper) + sets + " --set /controller/robust/epsilon=" + eps[i] +
        " --samples 4 --seed 11 --threads 1 --progress none --quiet" + out_arg(dir));
    REQUIRE(mc.exit_code == 0);
    const fs::path point = base / "sweep" / "points" / std::to_string(i);
    CHECK(read_all(point / "samples.csv") == read_all(dir / "samples.csv"));
    CHECK(read_all(point / "sensitivity.csv") == read_all(dir / "sensitivity.csv"));
    const auto summary = summary_without_timing(dir);
    CHECK(summary_without_timing(point) == summary);
    const auto& row = t.rows[i];
    CHECK(row[1] == eps[i]);
    CHECK(row[2] == "ok");
    CHECK(row[4] == summary["succeeded"].dump());
    CHECK(row[5] == summary["failed"].dump());
    std::size_t stats = 0;
    for (std::size_t c = 6; c < t.header.size(); ++c) {
      const std::string& h = t.header[c];
      const std::size_t dot = h.rfind('.');
      REQUIRE(dot != std::string::npos);
      std::string metric = "/";  // not "/" + …: GCC 12 warns (-Wrestrict) falsely on that
      metric.append(h, 0, dot);
      const auto ptr = nlohmann::json::json_pointer(metric);
      require_same_value(row[c], summary["metrics"].at(ptr).at(h.substr(dot + 1)), h);
      ++stats;
    }
    CHECK(stats > 9);
  }
}

TEST_CASE("sweep: a bad value or pointer at one point is exit 2 and writes nothing",
          "[cli][sweep]") {
  const fs::path out = cli_temp_dir() / "sweep_errors";
  fs::remove_all(out);
  // The value of the second point is wrong: the message names file, pointer and value.
  Run r = run_rpbc("sweep " + shell_quote(kPlanar) +
                   " --vary /duration_s=0.2 --vary /controller/K/elbow=30,abc" + out_arg(out));
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(kPlanar + ": /controller/K/elbow: ") != std::string::npos);
  CHECK(r.err.find("--vary /controller/K/elbow=abc (sweep point 1 of 2)") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // A misspelt key is rejected by the schema, at the pointer the --vary created.
  r = run_rpbc("sweep " + shell_quote(kPlanar) + " --vary /controller/Kp=1,2" + out_arg(out));
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/controller/Kp") != std::string::npos);
  CHECK(r.err.find("--vary /controller/Kp=1 (sweep point 0 of 2)") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // A pointer through a number cannot be set at all.
  r = run_rpbc("sweep " + shell_quote(kPlanar) + " --vary /duration_s/x=1" + out_arg(out));
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(kPlanar + ": /duration_s/x: cannot set") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // Malformed axes, and --seed without --samples.
  for (const char* bad : {" --vary /duration_s", " --vary duration_s=1", " --vary /duration_s=1,",
                          " --vary /duration_s=1 --vary /duration_s=2", " --seed 3"}) {
    r = run_rpbc("sweep " + shell_quote(kPlanar) + bad + out_arg(out));
    INFO(bad);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("rpbc: error: ") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("sweep: --dry-run prints the grid and runs nothing", "[cli][sweep]") {
  const fs::path out = cli_temp_dir() / "sweep_dry_run";
  fs::remove_all(out);
  const Run r = run_rpbc(sweep_planar(" --dry-run" + out_arg(out)));
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("planar_2link_sinusoid: 4 points, one run each\n") != std::string::npos);
  CHECK(r.out.find("  0: /controller/K/shoulder=40 /controller/Lambda/elbow=15\n") !=
        std::string::npos);
  CHECK(r.out.find("  3: /controller/K/shoulder=60 /controller/Lambda/elbow=25\n") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // The grid is validated even so.
  const Run bad = run_rpbc("sweep " + shell_quote(kPlanar) +
                           " --vary /duration_s=0.5,-1 --dry-run" + out_arg(out));
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("/duration_s") != std::string::npos);
}

TEST_CASE("sweep: the spec's checks apply at each point, and a failed one is exit 3",
          "[cli][sweep]") {
  const fs::path out = cli_temp_dir() / "sweep_checks";
  fs::remove_all(out);
  const Run r = run_rpbc("sweep " + shell_quote(kPlanar) + kPlanarSets +
                         " --set /checks/1/max=1 --vary /checks/0/max=1,1e-30 --progress none" +
                         out_arg(out));
  INFO(r.err);
  CHECK(r.exit_code == 3);
  const Table t = read_table(out / "sweep.csv");
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0][t.column("status")] == "ok");
  CHECK(t.rows[1][t.column("status")] == "check_failed");
  CHECK(t.rows[1][t.column("reason")].find("failed") != std::string::npos);
  CHECK(t.rows[0][t.column("/checks/0/max")] == "1");
  const auto s = nlohmann::json::parse(read_all(out / "points" / "1" / "summary.json"));
  CHECK(s["checks"][0]["passed"] == false);
  CHECK(r.out.find("point 1: check_failed") != std::string::npos);
}

namespace {

// The identity an interrupted sweep leaves in sweep.partial.json: the keys of its manifest that
// name the sweep (io::sweep_identity_of_manifest).
void leave_partial_identity(const fs::path& whole, const fs::path& dir) {
  const auto manifest = nlohmann::json::parse(read_all(whole / "manifest.json"));
  nlohmann::json id = nlohmann::json::object();
  for (const char* key : {"mode", "resolved_base_spec_sha256", "inputs_sha256", "axes",
                          "point_count", "samples", "seed"})
    if (manifest.contains(key)) id[key] = manifest[key];
  std::ofstream(dir / "sweep.partial.json") << id.dump();
}

// dir as a kill after every point finished leaves a copy of the finished sweep `whole`: its
// points, its identity, no sweep.csv or manifest.json.
void copy_as_interrupted(const fs::path& whole, const fs::path& dir) {
  fs::copy(whole, dir, fs::copy_options::recursive);
  for (const char* f : {"sweep.csv", "manifest.json"}) fs::remove(dir / f);
  leave_partial_identity(whole, dir);
}

}  // namespace

TEST_CASE("sweep: an interrupted sweep resumed equals the uninterrupted one", "[cli][sweep]") {
  const fs::path base = cli_temp_dir() / "sweep_resume";
  fs::remove_all(base);
  fs::create_directories(base);

  SECTION("single runs, SIGINT after the first point") {
    // Eight 5 s paper runs on one thread: the signal comes while the first points are done.
    const std::string args = "sweep " + shell_quote(kPaper) +
                             " --vary /controller/impedance/knee/b=1,2,3,4,5,6,7,8 --threads 1"
                             " --progress none";
    REQUIRE(run_rpbc(args + " --quiet" + out_arg(base / "whole")).exit_code == 0);
    const fs::path dir = base / "interrupted";
    const fs::path first = dir / "points" / "0" / "summary.json";
    REQUIRE(interrupt_when(args, dir, "[ -e " + shell_quote(first.string()) + " ]") == 130);
    CHECK_THAT(read_all(dir.string() + ".err"), Catch::Contains("--resume"));
    REQUIRE_FALSE(fs::exists(dir / "sweep.csv"));
    REQUIRE(fs::exists(dir / "sweep.partial.json"));
    // Without --resume the directory is refused; with it the sweep finishes.
    const Run refused = run_rpbc(args + out_arg(dir));
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.err, Catch::Contains("interrupted sweep"));
    const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
    CHECK_THAT(resumed.err,
               Catch::Contains("points already finished") && !Catch::Contains("resuming: 0 of"));
    CHECK(read_all(dir / "sweep.csv") == read_all(base / "whole" / "sweep.csv"));
    CHECK_FALSE(fs::exists(dir / "sweep.partial.json"));
    // Resuming a finished sweep runs nothing and succeeds.
    const Run again = run_rpbc(args + " --resume" + out_arg(dir));
    CHECK(again.exit_code == 0);
    CHECK_THAT(again.out, Catch::Contains("already complete"));
    // A manifest edited by hand into a shape rpbc never writes: exit 2 naming the field, not an
    // internal error; one that is no object at all is refused as it is read.
    const std::string manifest = read_all(dir / "manifest.json");
    auto edited = nlohmann::json::parse(manifest);
    edited["points"] = {{"0", "ok"}};
    std::ofstream(dir / "manifest.json", std::ios::trunc) << edited.dump();
    const Run hand_edited = run_rpbc(args + " --resume" + out_arg(dir));
    CHECK(hand_edited.exit_code == 2);
    CHECK_THAT(hand_edited.err, Catch::Contains("manifest.json") && Catch::Contains("/points"));
    std::ofstream(dir / "manifest.json", std::ios::trunc) << "[1, 2]";
    const Run not_object = run_rpbc(args + " --resume" + out_arg(dir));
    CHECK(not_object.exit_code == 2);
    CHECK_THAT(not_object.err,
               Catch::Contains("manifest.json: the top level must be a JSON object"));
    std::ofstream(dir / "manifest.json", std::ios::trunc) << manifest;
    // ... unless its files are no longer those it finished with: refused, nothing rewritten.
    const std::string point1 = read_all(dir / "points" / "1" / "summary.json");
    std::ofstream(dir / "points" / "1" / "summary.json", std::ios::app) << " ";
    const Run changed = run_rpbc(args + " --resume" + out_arg(dir));
    CHECK(changed.exit_code == 2);
    CHECK_THAT(changed.err, Catch::Contains("points/1/summary.json: changed since the sweep "
                                            "finished"));
    std::ofstream(dir / "points" / "1" / "summary.json", std::ios::trunc) << point1;
    fs::remove(dir / "sweep.csv");
    const Run missing = run_rpbc(args + " --resume" + out_arg(dir));
    CHECK(missing.exit_code == 2);
    CHECK_THAT(missing.err, Catch::Contains("sweep.csv: missing from the finished sweep"));
  }
  SECTION("campaigns: finished points are read back, an unfinished one continues") {
    const std::string args = sweep_planar(" --samples 5 --seed 3 --threads 2");
    const Run whole = run_rpbc(args + out_arg(base / "whole"));
    REQUIRE((whole.exit_code == 0 || whole.exit_code == 3));
    const fs::path dir = base / "killed";
    fs::copy(base / "whole", dir, fs::copy_options::recursive);
    // As kills leave it: no reports; point 1 has its samples.csv but was killed before its
    // reports (leaving a temporary file), point 2 has two samples and half a row in its
    // samples.csv.partial, point 3 never started.
    for (const char* f : {"sweep.csv", "manifest.json"}) fs::remove(dir / f);
    for (const char* f : {"manifest.json", "summary.json", "sensitivity.csv"})
      fs::remove(dir / "points" / "1" / f);
    std::ofstream(dir / "points" / "1" / "sensitivity.csv.tmp.1.0") << "partial";
    {
      std::istringstream rows(read_all(base / "whole" / "points" / "2" / "samples.csv"));
      std::string line, kept;
      for (int n = 0; n < 3 && std::getline(rows, line); ++n) kept += line + "\n";
      fs::remove_all(dir / "points" / "2");
      fs::create_directories(dir / "points" / "2");
      std::ofstream(dir / "points" / "2" / "samples.csv.partial", std::ios::binary)
          << kept << "2,123,ok,,";
    }
    fs::remove_all(dir / "points" / "3");
    // A running campaign point's identity, as it writes it: its manifest's "campaign".
    for (const char* i : {"1", "2"})
      std::ofstream(dir / "points" / i / "campaign.partial.json")
          << nlohmann::json::parse(read_all(base / "whole" / "points" / i / "manifest.json"))
                 .at("campaign")
                 .dump();
    leave_partial_identity(base / "whole", dir);
    const fs::path saved = base / "killed_saved";
    fs::copy(dir, saved, fs::copy_options::recursive);
    const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == whole.exit_code);
    CHECK_THAT(resumed.err, Catch::Contains("resuming: 1 of 4 points already finished"));
    CHECK_THAT(resumed.err, Catch::Contains("point 1: resuming at sample 5"));
    CHECK_THAT(resumed.err, Catch::Contains("point 2: resuming at sample 2"));
    CHECK(read_all(dir / "sweep.csv") == read_all(base / "whole" / "sweep.csv"));
    for (int i = 0; i < 4; ++i) {
      const fs::path p = fs::path("points") / std::to_string(i);
      CHECK(read_all(dir / p / "samples.csv") == read_all(base / "whole" / p / "samples.csv"));
      CHECK(read_all(dir / p / "sensitivity.csv") ==
            read_all(base / "whole" / p / "sensitivity.csv"));
      CHECK(summary_without_timing(dir / p) == summary_without_timing(base / "whole" / p));
      CHECK_FALSE(fs::exists(dir / p / "samples.csv.partial"));
    }
    CHECK_FALSE(fs::exists(dir / "points" / "1" / "sensitivity.csv.tmp.1.0"));
    CHECK_FALSE(fs::exists(dir / "points" / "2" / "campaign.partial.json"));

    // Samples of another campaign (a file that only a --vary names changed, say): the point
    // starts over, and says so.
    const auto again = [&](const std::string& name) {
      const fs::path d = base / name;
      fs::copy(saved, d, fs::copy_options::recursive);
      return d;
    };
    const fs::path other = again("other_identity");
    std::ofstream(other / "points" / "2" / "campaign.partial.json") << "{\"seed\": 0}";
    const Run restarted = run_rpbc(args + " --resume" + out_arg(other));
    REQUIRE(restarted.exit_code == whole.exit_code);
    CHECK_THAT(restarted.err, Catch::Contains("point 2: its samples so far are of another"));
    CHECK_THAT(restarted.err, !Catch::Contains("point 2: resuming at sample"));
    CHECK(read_all(other / "sweep.csv") == read_all(base / "whole" / "sweep.csv"));
    // An empty samples.csv.partial (killed before its header) holds no rows.
    const fs::path empty = again("empty_partial");
    std::ofstream(empty / "points" / "2" / "samples.csv.partial", std::ios::trunc);
    REQUIRE(run_rpbc(args + " --resume" + out_arg(empty)).exit_code == whole.exit_code);
    CHECK(read_all(empty / "sweep.csv") == read_all(base / "whole" / "sweep.csv"));
    // A complete samples.csv with a row that is not the next sample: exit 2 naming that file,
    // which stays as it was, with the remedy that keeps the other points.
    const fs::path bad = again("bad_row");
    std::string rows = read_all(bad / "points" / "1" / "samples.csv");
    const std::size_t third = rows.find("\n2,");
    REQUIRE(third != std::string::npos);
    rows.replace(third, 3, "\n9,");
    std::ofstream(bad / "points" / "1" / "samples.csv", std::ios::trunc | std::ios::binary) << rows;
    const Run refused = run_rpbc(args + " --resume" + out_arg(bad));
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.err, Catch::Contains((bad / "points" / "1" / "samples.csv").string() + ":"));
    CHECK_THAT(refused.err, Catch::Contains("to run this point again"));
    CHECK(read_all(bad / "points" / "1" / "samples.csv") == rows);
    CHECK_FALSE(fs::exists(bad / "points" / "1" / "samples.csv.partial"));
  }
  SECTION("campaigns, SIGINT inside a point") {
    // Two points of 30 paper-case samples on one thread: the signal comes inside point 0.
    const std::string args = "sweep " + shell_quote(kPaper) +
                             " --vary /controller/robust/epsilon=50,100 --samples 30 --seed 5"
                             " --threads 1 --progress none";
    REQUIRE(run_rpbc(args + " --quiet" + out_arg(base / "whole")).exit_code == 0);
    const fs::path dir = base / "interrupted";
    const fs::path partial = dir / "points" / "0" / "samples.csv.partial";
    const std::string rows = "$(cat " + shell_quote(partial.string()) + " 2>/dev/null | wc -l)";
    REQUIRE(interrupt_when(args, dir, "[ \"" + rows + "\" -gt 3 ]") == 130);
    REQUIRE(fs::exists(partial));
    const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
    CHECK_THAT(resumed.err, Catch::Contains("point 0: resuming at sample"));
    CHECK(read_all(dir / "sweep.csv") == read_all(base / "whole" / "sweep.csv"));
    for (int i = 0; i < 2; ++i) {
      const fs::path p = fs::path("points") / std::to_string(i);
      CHECK(read_all(dir / p / "samples.csv") == read_all(base / "whole" / p / "samples.csv"));
    }
  }
  SECTION("a finished point's summary that is not one is a user error on resume") {
    const Run whole = run_rpbc(sweep_planar(" --quiet" + out_arg(base / "whole")));
    REQUIRE((whole.exit_code == 0 || whole.exit_code == 3));
    const fs::path dir = base / "edited";
    copy_as_interrupted(base / "whole", dir);
    std::ofstream(dir / "points" / "0" / "summary.json", std::ios::trunc) << "{}";
    const Run r = run_rpbc(sweep_planar(" --resume" + out_arg(dir)));
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("points/0/summary.json"));
    CHECK_THAT(r.err, Catch::Contains("not a run summary of this point"));
  }
  SECTION("the progress of a resume counts the finished points' failures") {
    // Every point fails its check: the last progress line says 4 of 4 failed, resumed or not.
    const std::string args =
        "sweep " + shell_quote(kPlanar) + kPlanarSets + kPlanarAxes +
        " --set '/checks=[{\"metric\": \"/end_time_s\", \"max\": 0}]' --progress jsonl";
    const Run whole = run_rpbc(args + out_arg(base / "whole"));
    REQUIRE(whole.exit_code == 3);
    const std::string last = "\"done\":4,\"total\":4,\"failed\":4";
    CHECK_THAT(whole.err, Catch::Contains(last));
    const fs::path dir = base / "checks";
    copy_as_interrupted(base / "whole", dir);
    fs::remove_all(dir / "points" / "3");
    // A kill during a summary's write leaves its temporary file: it goes.
    std::ofstream(dir / "points" / "0" / "summary.json.tmp.1.0") << "{";
    const Run resumed = run_rpbc(args + " --resume" + out_arg(dir));
    REQUIRE(resumed.exit_code == 3);
    CHECK_THAT(resumed.err, Catch::Contains(last));
    CHECK(read_all(dir / "sweep.csv") == read_all(base / "whole" / "sweep.csv"));
    CHECK_FALSE(fs::exists(dir / "points" / "0" / "summary.json.tmp.1.0"));
    // A finished sweep resumed exits as it did.
    CHECK(run_rpbc(args + " --resume" + out_arg(dir)).exit_code == 3);
  }
  SECTION("a point's directory that cannot be made is an output error on any thread count") {
    const Run whole = run_rpbc(sweep_planar(" --quiet" + out_arg(base / "whole")));
    REQUIRE((whole.exit_code == 0 || whole.exit_code == 3));
    const fs::path dir = base / "blocked";
    fs::create_directories(dir);
    leave_partial_identity(base / "whole", dir);
    std::ofstream(dir / "points") << "a file where the points' directory goes";
    for (const char* threads : {" --threads 1", " --threads 2"}) {
      const Run r = run_rpbc(sweep_planar(threads + std::string(" --resume") + out_arg(dir)));
      INFO(r.err);
      CHECK(r.exit_code == 74);  // found once the work began: not a mistake in the input
      CHECK_THAT(r.err, Catch::Contains("cannot create the point's directory"));
    }
  }
  SECTION("another command's directory is not resumed into") {
    const fs::path dir = base / "campaign";
    fs::create_directories(dir);
    std::ofstream(dir / "campaign.partial.json") << "{}";
    const Run r = run_rpbc(sweep_planar(" --resume" + out_arg(dir)));
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("not a sweep directory"));
    CHECK_FALSE(fs::exists(dir / "sweep.partial.json"));
  }
  SECTION("a different sweep is not resumed") {
    const Run whole = run_rpbc(sweep_planar(" --quiet" + out_arg(base / "whole")));
    REQUIRE((whole.exit_code == 0 || whole.exit_code == 3));
    const fs::path dir = base / "other";
    copy_as_interrupted(base / "whole", dir);
    const std::string other = "sweep " + shell_quote(kPlanar) + kPlanarSets +
                              " --vary /controller/K/shoulder=40,61"
                              " --vary /controller/Lambda/elbow=15,25 --progress none --resume";
    const Run wrong = run_rpbc(other + out_arg(dir));
    CHECK(wrong.exit_code == 2);
    CHECK_THAT(wrong.err, Catch::Contains("different one"));
    // Nor is a finished one by another command line.
    const Run finished = run_rpbc(other + out_arg(base / "whole"));
    CHECK(finished.exit_code == 2);
    CHECK_THAT(finished.err, Catch::Contains("different sweep"));
    CHECK(run_rpbc(sweep_planar(" --resume --force" + out_arg(dir))).exit_code == 2);
  }
}

TEST_CASE("an escaped key in a pointer is named escaped in the error", "[cli][sweep]") {
  // /controller/K/a~1b is the key "a/b": the error must name that pointer, not /controller/K/a/b,
  // so that the sweep can tell which axis caused it.
  const Run r = run_rpbc(
      "sweep " + shell_quote(source_path("experiments/planar_2link_sinusoid.json").string()) +
      " --vary '/controller/K/a~1b=1,2' --dry-run");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("/controller/K/a~1b"));
  CHECK_THAT(r.err, Catch::Contains("the value comes from --vary"));
}

namespace {

// The <testcase> elements of a JUnit document's testsuite `suite` (0-based, in order), each
// without its classname (the suite's name).
std::vector<std::string> junit_cases(const std::string& xml, int suite) {
  std::size_t at = 0;
  for (int s = 0; s <= suite; ++s) {
    at = xml.find("<testsuite ", at);
    REQUIRE(at != std::string::npos);
    ++at;
  }
  const std::size_t end = xml.find("</testsuite>", at);
  std::vector<std::string> cases;
  for (std::size_t b = xml.find("<testcase ", at); b < end; b = xml.find("<testcase ", b + 1)) {
    std::string c = xml.substr(b, xml.find("</testcase>", b) - b);
    const std::size_t cn = c.find(" classname=\"");
    REQUIRE(cn != std::string::npos);
    c.erase(cn, c.find('"', cn + 12) + 1 - cn);
    cases.push_back(c);
  }
  return cases;
}

}  // namespace

TEST_CASE("sweep: --junit holds each point's checks and run as rpbc simulate reports them",
          "[cli][sweep]") {
  const fs::path base = cli_temp_dir() / "sweep_junit";
  fs::remove_all(base);
  fs::create_directories(base);
  // Point 2 fails a check, points 1 and 3 their runs (the solver may take one step per output).
  const std::string axes =
      " --vary /checks/0/max=1,1e-30 --vary /integrator/max_steps_per_output=500,1";
  const Run r =
      run_rpbc("sweep " + shell_quote(kPlanar) + kPlanarSets + axes + " --progress none --quiet" +
               out_arg(base / "out") + " --junit " + shell_quote((base / "sweep.xml").string()));
  INFO(r.err);
  REQUIRE(r.exit_code == 3);
  const std::string xml = read_all(base / "sweep.xml");
  CHECK(count_occurrences(xml, "<testsuite ") == 4);
  // Point 2 fails one check; points 1 and 3 fail both checks (their metrics cover only the start)
  // and their run.
  CHECK_THAT(xml, Catch::StartsWith("<?xml") && Catch::Contains("tests=\"12\" failures=\"7\""));
  CHECK_THAT(xml, Catch::Contains("planar_2link_sinusoid point 2: /checks/0/max=1e-30 "
                                  "/integrator/max_steps_per_output=500\" tests=\"3\" "
                                  "failures=\"1\""));
  const std::vector<std::pair<std::string, std::string>> points = {
      {"1", "500"}, {"1", "1"}, {"1e-30", "500"}, {"1e-30", "1"}};
  for (int p = 0; p < 4; ++p) {
    // The same point as one rpbc simulate: the same test cases, word for word.
    const fs::path xml_p = base / ("point" + std::to_string(p) + ".xml");
    const Run sim = run_rpbc("simulate " + shell_quote(kPlanar) + kPlanarSets +
                             " --set /checks/0/max=" + points[p].first +
                             " --set /integrator/max_steps_per_output=" + points[p].second +
                             " --quiet" + out_arg(base / ("sim" + std::to_string(p))) +
                             " --junit " + shell_quote(xml_p.string()));
    INFO("point " << p << ": " << sim.err);
    CHECK(sim.exit_code == (p == 0 ? 0 : 3));
    CHECK(junit_cases(xml, p) == junit_cases(read_all(xml_p), 0));
  }
  CHECK(count_occurrences(junit_cases(xml, 1).back(), "<failure") == 1);  // the run failed
  CHECK(count_occurrences(junit_cases(xml, 2)[0], "<failure") == 1);      // the check failed
  // A finished sweep asked again writes the same report from its files.
  const Run again = run_rpbc("sweep " + shell_quote(kPlanar) + kPlanarSets + axes +
                             " --progress none --quiet --resume" + out_arg(base / "out") +
                             " --junit " + shell_quote((base / "again.xml").string()));
  CHECK(again.exit_code == 3);
  CHECK(read_all(base / "again.xml") == xml);
  // The report is refused, before anything runs, where it would overwrite a file or an output of
  // the sweep (also one inside a point's directory), or be a directory the sweep creates.
  const std::string point_summary = read_all(base / "out" / "points" / "0" / "summary.json");
  // (--force allows overwriting an existing file, not the sweep's own outputs.)
  struct Refusal {
    fs::path out, report;
    std::string flags;
  };
  const std::vector<Refusal> refusals = {
      {base / "new", base / "sweep.xml", ""},
      {base / "new", base / "out" / "sweep.csv", ""},
      {base / "out", base / "out" / "points" / "0" / "summary.json", " --force"},
      {base / "out", base / "out" / "points" / "0" / "summary.json", " --resume"},
      {base / "out", base / "out" / "points" / "3" / "report.xml", " --force"},
      {base / "nest" / "out", base / "nest", ""}};
  for (const auto& [out, bad, flags] : refusals) {
    const Run refused =
        run_rpbc("sweep " + shell_quote(kPlanar) + kPlanarSets + axes + " --progress none" + flags +
                 out_arg(out) + " --junit " + shell_quote(bad.string()));
    INFO(bad << ": " << refused.err);
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.err, Catch::Contains("--junit"));
  }
  CHECK_FALSE(fs::exists(base / "new"));
  CHECK_FALSE(fs::exists(base / "nest"));
  CHECK(read_all(base / "out" / "points" / "0" / "summary.json") == point_summary);
  CHECK(fs::exists(base / "out" / "points" / "3" / "summary.json"));
}
