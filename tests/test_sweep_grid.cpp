// The grid of `rpbc sweep`: axis parsing, order and size, value parsing shared with --set,
// points equal to the spec --set would load, and the table's columns.
#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "io/json_output.hpp"
#include "io/run_report.hpp"
#include "io/sha256.hpp"
#include "io/sweep_report.hpp"
#include "spec/error.hpp"
#include "spec/overrides.hpp"
#include "sweep/single_run.hpp"
#include "sweep/sweep_grid.hpp"
#include "sweep/sweep_points.hpp"
#include "test_support.hpp"

using namespace rpbc;
using sweep::parse_axes;

TEST_CASE("sweep grid: cartesian product with the first axis slowest", "[sweep]") {
  const auto axes = parse_axes({"/a=1,2,3", "/b/c=x,y"});
  REQUIRE(axes.size() == 2);
  CHECK(axes[0].pointer == "/a");
  CHECK(axes[1].values == std::vector<std::string>{"x", "y"});
  REQUIRE(sweep::grid_size(axes) == 6);
  const std::vector<std::vector<std::string>> expected = {{"/a=1", "/b/c=x"}, {"/a=1", "/b/c=y"},
                                                          {"/a=2", "/b/c=x"}, {"/a=2", "/b/c=y"},
                                                          {"/a=3", "/b/c=x"}, {"/a=3", "/b/c=y"}};
  for (long i = 0; i < 6; ++i) CHECK(sweep::point_assignments(axes, i) == expected[i]);
  CHECK(sweep::point_coordinates(axes, 5) == std::vector<std::size_t>{2, 1});
  // No axes: one point, the spec itself.
  CHECK(sweep::grid_size({}) == 1);
  CHECK(sweep::point_assignments({}, 0).empty());
  // Three axes: the middle one between the two.
  const auto three = parse_axes({"/a=1,2", "/b=1,2,3", "/c=1,2"});
  CHECK(sweep::grid_size(three) == 12);
  CHECK(sweep::point_assignments(three, 7) == std::vector<std::string>{"/a=2", "/b=1", "/c=2"});
}

TEST_CASE("sweep grid: values are parsed exactly as --set parses them", "[sweep]") {
  const auto axes = parse_axes({"/v=40,2.5e-3,true,null,\"7\",abc,2link"});
  const auto points = sweep::axes_json(axes).at(0).at("values");
  const nlohmann::json expected =
      nlohmann::json::array({40, 2.5e-3, true, nullptr, "7", "abc", "2link"});
  CHECK(points == expected);
  for (long i = 0; i < sweep::grid_size(axes); ++i) {
    nlohmann::json by_set = nlohmann::json::object();
    spec::apply_overrides(by_set, sweep::point_assignments(axes, i), "--set");
    CHECK(by_set.at("v") == sweep::point_overrides_json(axes, i).at(0).at("value"));
    CHECK(by_set.at("v") == expected[static_cast<std::size_t>(i)]);
  }
  CHECK(spec::parse_override_value("40").is_number_integer());
  CHECK(spec::parse_override_value("4e1").is_number_float());
  // Text meant as JSON that is not is a mistake, not a string: 1e400 overflows, 05 has a
  // leading zero, [1 2] lacks a comma; and the reports cannot hold bytes that are not UTF-8.
  for (const char* bad : {"1e400", "05", "[1 2]", "{\"a\":}", "\"a\"b\"", "ab\xff"})
    CHECK_THROWS_AS(spec::parse_override_value(bad), UserError);
  // What only starts like JSON is a string, as before.
  for (const char* text : {"2024-06-01", "[draft] K sweep", "\"open", "1.2.3", "-"})
    CHECK(spec::parse_override_value(text) == text);
  try {
    nlohmann::json doc = nlohmann::json::object();
    spec::apply_overrides(doc, {"/duration_s=1e400"}, "--set");
    FAIL("1e400 was accepted");
  } catch (const UserError& e) {
    CHECK(e.file() == "--set");
    CHECK(e.pointer() == "/duration_s");
    CHECK_THAT(e.message(), Catch::Contains("number overflow"));
  }
}

TEST_CASE("sweep grid: malformed --vary arguments are user errors", "[sweep]") {
  auto message = [](const std::vector<std::string>& texts) {
    try {
      (void)parse_axes(texts);
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message({"/a"}).find("has no '='") != std::string::npos);
  CHECK(message({"a=1,2"}).find("is not a JSON pointer") != std::string::npos);
  CHECK(message({"/a~2=1"}).find("invalid JSON pointer") != std::string::npos);
  CHECK(message({"/a=1,,2"}).find("/a: value 2 of \"1,,2\" is empty") != std::string::npos);
  CHECK(message({"/a="}).find("is empty") != std::string::npos);
  CHECK(message({"/a=1", "/a=2"}).find("varied twice") != std::string::npos);
  CHECK(message({"/a=1", "/b=2"}) == "no error");
  // An axis inside another's block, in either order: one would replace the other.
  CHECK(message({"/plant/seed=1,2", "/plant={}"}).find("lies inside the axis /plant") !=
        std::string::npos);
  CHECK(message({"/plant={}", "/plant/seed=1,2"}).find("/plant/seed lies inside") !=
        std::string::npos);
  CHECK(message({"/plant/seed=1", "/planted=2"}) == "no error");  // a prefix, not a block
  // The grid's bound: refused before anything is loaded.
  // (Built by appending: GCC 12 warns falsely on "," + std::to_string(i) here.)
  std::string a = "/a=1", b = "/b=1";
  for (int i = 2; i <= 1000; ++i) {
    const std::string v = std::to_string(i);
    a += ',', a += v, b += ',', b += v;
  }
  CHECK_THROWS_AS(grid_size(parse_axes({a, b})), UserError);
  CHECK(grid_size(parse_axes({a, "/b=1,2,3,4,5,6,7,8,9,10"})) == 10000);
}

TEST_CASE("sweep points: each point is the spec that --set with its values loads", "[sweep]") {
  sweep::SweepRequest request;
  request.spec_file = test::source_path("experiments/planar_2link_sinusoid.json");
  request.sets = {"/duration_s=0.2"};
  // /integrator is not in the file: --vary creates it as --set would.
  request.axes = parse_axes({"/controller/K/shoulder=40,60", "/integrator/rtol=1e-6,1e-7"});
  const auto points = sweep::load_points(request);
  REQUIRE(points.size() == 4);
  for (const auto& p : points) {
    const auto overrides = sweep::point_overrides(request, p.assignments);
    CHECK(overrides.front() == "/duration_s=0.2");
    const auto by_set = spec::load_experiment(request.spec_file, overrides);
    // A single run's point keeps its experiment, not its document (held for every point until
    // the sweep ends), and the input files the document named.
    CHECK(p.spec.resolved.is_null());
    CHECK(p.spec.experiment.controller.config.K == by_set.experiment.controller.config.K);
    CHECK(p.spec.experiment.ode.rtol == by_set.experiment.ode.rtol);
    CHECK(p.spec.experiment.duration_s == by_set.experiment.duration_s);
    CHECK(p.inputs == io::spec_input_files(by_set));
    CHECK(p.inputs.size() >= 2);  // the spec and its model
  }
  CHECK(points[3].spec.experiment.controller.config.K[0] == 60);
  CHECK(points[3].spec.experiment.ode.rtol == 1e-7);
  // A campaign's point keeps its document too (its manifest holds it): the one --set loads.
  sweep::SweepRequest campaign_request = request;
  campaign_request.samples = 2;
  const auto campaign_points = sweep::load_points(campaign_request);
  REQUIRE(campaign_points.size() == 4);
  for (const auto& p : campaign_points) {
    const auto overrides = sweep::point_overrides(campaign_request, p.assignments);
    CHECK(overrides.back() == "/campaign/samples=2");
    CHECK(p.spec.resolved == spec::load_experiment(request.spec_file, overrides).resolved);
  }
  CHECK(campaign_points[3].spec.resolved["controller"]["K"]["shoulder"] == 60);
  CHECK(campaign_points[3].spec.resolved["integrator"]["rtol"] == 1e-7);
  // A dry run's validation keeps what the listing names each point by (its memory, by hand:
  // docs/sweep.md).
  const auto infos = sweep::validate_points(request);
  REQUIRE(infos.size() == points.size());
  for (std::size_t i = 0; i < infos.size(); ++i) {
    CHECK(infos[i].index == points[i].index);
    CHECK(infos[i].assignments == points[i].assignments);
    CHECK(infos[i].name == points[i].spec.experiment.name);
  }
}

TEST_CASE("sweep points: a bad value at one point names the file, pointer and --vary value",
          "[sweep]") {
  sweep::SweepRequest request;
  request.spec_file = test::source_path("experiments/planar_2link_sinusoid.json");
  request.axes = parse_axes({"/duration_s=0.2,0.3", "/controller/K/elbow=30,-5"});
  try {
    (void)sweep::load_points(request);
    FAIL("no error");
  } catch (const UserError& e) {
    CHECK(e.file() == request.spec_file.string());
    CHECK(e.pointer() == "/controller/K/elbow");
    CHECK(e.hint().find("--vary /controller/K/elbow=-5 (sweep point 1 of 4)") != std::string::npos);
  }
  // The dry run's validation says the same.
  try {
    (void)sweep::validate_points(request);
    FAIL("no error");
  } catch (const UserError& e) {
    CHECK(e.pointer() == "/controller/K/elbow");
    CHECK(e.hint().find("--vary /controller/K/elbow=-5 (sweep point 1 of 4)") != std::string::npos);
  }
  // A campaign sweep cannot also vary what --samples sets.
  request.axes = parse_axes({"/campaign/samples=2,3"});
  request.samples = 4;
  CHECK_THROWS_WITH(sweep::load_points(request), Catch::Contains("conflicts with --samples"));
}

TEST_CASE("sweep table: the union of metric columns, missing values empty", "[sweep]") {
  std::vector<sweep::PointResult> results(2);
  results[0].columns = {"m/a", "m/b"};
  results[0].values = {1.5, NAN};
  results[1].status = "failed";
  results[1].reason = "diverged, at t = 1";
  results[1].columns = {"m/a", "m/c"};
  results[1].values = {0.1, 3};
  CHECK(io::sweep_metric_columns(results) == std::vector<std::string>{"m/a", "m/b", "m/c"});
  const auto axes = parse_axes({"/name=\"quoted\",plain"});
  CHECK(io::sweep_csv(axes, results, false) ==
        "point,/name,status,reason,m/a,m/b,m/c\n"
        "0,quoted,ok,,1.5,,\n"
        "1,plain,failed,\"diverged, at t = 1\",0.1,,3\n");
  CHECK(io::sweep_csv({}, {results[0]}, true) ==
        "point,status,reason,samples_ok,samples_failed,m/a,m/b\n0,ok,,0,0,1.5,\n");
}

TEST_CASE("sweep reports: a point that ended without a summary writes none", "[sweep]") {
  // An internal error ends a single run before its summary: the manifest lists the point as
  // failed, points/<i>/summary.json is not written (a resume runs the point again), and no
  // "null" file is left for a resume to choke on.
  test::ScratchDir dir("sweep_no_summary");
  sweep::SweepRequest request;
  request.spec_file = dir.path / "spec.json";
  request.axes = parse_axes({"/a=1,2"});
  const io::SweepRun run{&request, nlohmann::json::object(), "2026-12-15T00:00:00Z", 0.0, 1};
  std::vector<sweep::PointResult> results(2);
  // Point 0's summary as the runner wrote it when the point finished.
  std::filesystem::create_directories(dir.path / "points" / "0");
  const std::string summary_text = "{\n  \"status\": \"ok\"\n}\n";
  std::ofstream(dir.path / "points" / "0" / "summary.json") << summary_text;
  results[0].has_summary = true;
  results[1] = sweep::failed_point_result("internal error: boom");
  io::write_sweep_reports(dir.path, run, results);
  CHECK(test::read_all_text(dir.path / "points" / "0" / "summary.json") == summary_text);
  CHECK_FALSE(std::filesystem::exists(dir.path / "points" / "1" / "summary.json"));
  const auto manifest = nlohmann::json::parse(test::read_all_text(dir.path / "manifest.json"));
  CHECK(manifest["files"].contains("points/0/summary.json"));
  CHECK(manifest["files"]["points/0/summary.json"]["sha256"] == io::sha256_hex(summary_text));
  CHECK_FALSE(manifest["files"].contains("points/1/summary.json"));
  CHECK(manifest["points"][1]["status"] == "failed");
  CHECK(io::sweep_identity_of_manifest(manifest) == io::sweep_identity(run, 2));
}

TEST_CASE(
    "sweep reports: a finished sweep's point without a summary is read back from its manifest",
    "[sweep]") {
  // `sweep --resume --junit` of a finished sweep rebuilds every point's result from disk: a
  // single run that an internal error ended has no summary, so its status and reason come from
  // the manifest, and its report is the one the sweep wrote when it finished.
  test::ScratchDir dir("sweep_finished_no_summary");
  sweep::SweepRequest request;
  request.spec_file = test::source_path("experiments/planar_2link_sinusoid.json");
  request.sets = {"/duration_s=0.05"};
  request.axes = parse_axes({"/controller/K/shoulder=40,60"});
  const auto points = sweep::load_points(request);
  REQUIRE(points.size() == 2);
  auto run0 = sweep::run_single_point(points[0]);
  REQUIRE(run0.result.has_summary);
  std::filesystem::create_directories(dir.path / "points" / "0");
  std::ofstream(dir.path / "points" / "0" / "summary.json") << io::dump_json(run0.summary);
  const std::vector<sweep::PointResult> results = {
      run0.result, sweep::failed_point_result("internal error: boom")};
  // The failed point's report names its failure: one failed case, not an empty suite.
  REQUIRE(results[1].outcomes.size() == 1);
  CHECK_FALSE(results[1].outcomes[0].passed);
  const io::SweepRun run{&request, nlohmann::json::object(), "2026-12-17T00:00:00Z", 0.0, 1};
  io::write_sweep_reports(dir.path, run, results);
  auto manifest = nlohmann::json::parse(test::read_all_text(dir.path / "manifest.json"));
  CHECK(manifest["points"][0]["reason"] == "");
  CHECK(manifest["points"][1]["reason"] == "internal error: boom");

  const auto back = io::finished_sweep_results(points, false, dir.path, manifest);
  REQUIRE(back.size() == 2);
  CHECK(back[0].status == results[0].status);
  CHECK(back[0].outcomes.size() == results[0].outcomes.size());
  CHECK(back[1].status == "failed");
  CHECK(back[1].reason == "internal error: boom");
  const std::string junit = io::sweep_junit_xml("s", points, results, 1.0);
  CHECK(io::sweep_junit_xml("s", points, back, 1.0) == junit);
  CHECK(junit.find("internal error: boom") != std::string::npos);

  // A manifest without the reasons (an older rpbc's): exit 2, asking for --force; a summary
  // gone: the results are lost.
  auto older = manifest;
  older["points"][1].erase("reason");
  CHECK_THROWS_WITH(io::finished_sweep_results(points, false, dir.path, older),
                    Catch::Contains("predates the points' reasons"));
  older["points"][1]["reason"] = 42;  // a hand edit, not an older rpbc
  CHECK_THROWS_WITH(io::finished_sweep_results(points, false, dir.path, older),
                    Catch::Contains("/points/1/reason") && Catch::Contains("not a string"));
  std::filesystem::remove(dir.path / "points" / "0" / "summary.json");
  CHECK_THROWS_WITH(io::finished_sweep_results(points, false, dir.path, manifest),
                    Catch::Contains("lost its results (points/0)"));
}

TEST_CASE("sweep reports: a hand-edited finished manifest is refused with the field it broke",
          "[sweep]") {
  // `sweep --resume` of a finished sweep reads its exit code and any JUnit report from the
  // manifest: a shape rpbc never writes is a user's error naming the field, not a crash.
  const std::filesystem::path out = "out";
  const nlohmann::json good = {
      {"files", nlohmann::json::object()},
      {"wall_time_s", 1.5},
      {"points", {{{"index", 0}, {"status", "ok"}}, {{"index", 1}, {"status", "failed"}}}}};
  CHECK_NOTHROW(io::check_finished_sweep_manifest(out, good));
  struct Broken {
    std::function<void(nlohmann::json&)> edit;
    std::string pointer;
  };
  const std::vector<Broken> cases = {
      {[](nlohmann::json& m) { m.erase("files"); }, "/files"},
      {[](nlohmann::json& m) { m["files"] = nlohmann::json::array(); }, "/files"},
      {[](nlohmann::json& m) { m.erase("points"); }, "/points"},
      {[](nlohmann::json& m) {
         m["points"] = {{"0", {{"status", "ok"}}}};
       },
       "/points"},
      {[](nlohmann::json& m) { m["points"][1] = "failed"; }, "/points/1"},
      {[](nlohmann::json& m) { m["points"][0].erase("status"); }, "/points/0/status"},
      {[](nlohmann::json& m) { m["points"][1]["status"] = 3; }, "/points/1/status"},
      {[](nlohmann::json& m) { m["wall_time_s"] = "1 s"; }, "/wall_time_s"},
      {[](nlohmann::json& m) { m = nlohmann::json::array({m}); }, ""},
  };
  for (const Broken& b : cases) {
    nlohmann::json m = good;
    b.edit(m);
    INFO(m.dump());
    try {
      io::check_finished_sweep_manifest(out, m);
      FAIL("accepted");
    } catch (const UserError& err) {
      CHECK(err.pointer() == b.pointer);
      CHECK(err.hint().find("--force") != std::string::npos);
      CHECK(err.file() == (out / "manifest.json").string());
    }
  }
}
