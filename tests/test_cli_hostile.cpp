// Hostile input end to end: every case gets one clear error and exit 2 before any work (no
// output directory content, no crash, no hang), or a bounded, reported failure (exit 3).
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "test_support.hpp"

using namespace rpbc::test;
namespace fs = std::filesystem;

namespace {
std::string paper_low() {
  return shell_quote(source_path("experiments/paper_low_impedance.json").string());
}
bool empty_dir(const fs::path& d) {
  return !fs::exists(d) || fs::is_empty(d);
}
}  // namespace

TEST_CASE("hostile spec values are refused with their pointer before any work", "[cli][hostile]") {
  const fs::path out = cli_temp_dir() / "hostile_values";
  fs::remove_all(out);
  struct Case {
    std::string set, pointer;
  } cases[] = {
      {"/duration_s=1e308", "/duration_s"},  // edge of double
      {"/duration_s=-0.0", "/duration_s"},   // negative zero
      {"/duration_s=5e-324", ""},            // denormal: too many samples?
      {"/output/rate_hz=0", "/output/rate_hz"},
      {"/environment/stiffness_N_per_m=1.7976931348623157e308", "/environment/stiffness_N_per_m"},
      {"/reference/harmonics=1000000", "/reference/harmonics"},
      {"/campaign/samples=100000000000", "/campaign/samples"},
      {"/controller/K/knee=\"300\"", "/controller/K/knee"},  // a string for a number
      {"/checks=" + std::string("[") +
           [] {
             std::string s;
             for (int i = 0; i < 1500; ++i)
               s += std::string(i ? "," : "") + "{\"metric\":\"/x\",\"max\":1}";
             return s;
           }() +
           "]",
       "/checks"},  // a huge array
  };
  for (const auto& c : cases) {
    const Run r = run_rpbc("simulate " + paper_low() + " --out " + shell_quote(out.string()) +
                           " --set " + shell_quote(c.set));
    INFO(c.set.substr(0, 80) << " -> " << r.err);
    if (c.pointer.empty()) {
      // A legal but degenerate value: it runs or fails, boundedly and with a status.
      CHECK((r.exit_code == 0 || r.exit_code == 2 || r.exit_code == 3));
      fs::remove_all(out);
      continue;
    }
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.pointer));
    CHECK(empty_dir(out));
  }
}

TEST_CASE("hostile files and paths are refused clearly", "[cli][hostile]") {
  const fs::path dir = cli_temp_dir() / "hostile_files";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Deeply nested JSON, a file over the size limit, a binary file, an empty file.
  {
    std::ofstream(dir / "deep.json") << std::string(100000, '[') << std::string(100000, ']');
    std::ofstream big(dir / "big.json");
    big << "{\"a\": \"" << std::string(17 * 1024 * 1024, 'x') << "\"}";
    std::ofstream(dir / "binary.json", std::ios::binary) << std::string(
        "\x7f"
        "ELF\x00\x01\x02",
        7);
    std::ofstream(dir / "empty.json");
  }
  for (const char* f : {"deep.json", "big.json", "binary.json", "empty.json", "missing.json"}) {
    for (const char* cmd : {"simulate", "montecarlo", "validate"}) {
      const std::string out =
          std::string(cmd) == "validate" ? "" : " --out " + shell_quote((dir / "out").string());
      const Run r = run_rpbc(std::string(cmd) + " " + shell_quote((dir / f).string()) + out);
      INFO(cmd << ' ' << f << " -> " << r.err);
      CHECK(r.exit_code == 2);
      CHECK_THAT(r.err, Catch::Contains(f));
      CHECK(r.err.size() < 2000);  // one clear line, not a dump
    }
  }
  CHECK(empty_dir(dir / "out"));

  // Output paths: not a directory, not writable, already holding results.
  std::ofstream(dir / "a_file") << "x";
  const Run not_dir = run_rpbc("montecarlo " + paper_low() + " --samples 2 --out " +
                               shell_quote((dir / "a_file").string()));
  CHECK(not_dir.exit_code == 2);
  const Run proc = run_rpbc("simulate " + paper_low() + " --out /proc/rpbc_cannot_write_here");
  CHECK(proc.exit_code == 2);
  CHECK_THAT(proc.err, Catch::Contains("/proc/rpbc_cannot_write_here"));
}

TEST_CASE("a hostile gait CSV is refused naming the file and line", "[cli][hostile]") {
  const fs::path dir = cli_temp_dir() / "hostile_csv";
  fs::remove_all(dir);
  fs::create_directories(dir / "data");
  fs::create_directories(dir / "models");
  fs::copy(model_path("prosthesis_test_robot"), dir / "models/prosthesis_test_robot.json");
  fs::copy(source_path("experiments/paper_low_impedance.json"), dir / "spec.json");
  const std::string good = read_all(source_path("experiments/data/winter_stride.csv"));
  std::istringstream lines(good);
  std::string header, first, second, rest, line;
  std::getline(lines, header);
  while (header.rfind('#', 0) == 0) std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  while (std::getline(lines, line)) rest += line + "\n";
  const std::string cases[] = {
      header + "\n" + first + "\n" + second.substr(0, second.rfind(',')) + "\n" +
          rest,                                                      // missing field
      header + "\n" + first + "\nnot,a,number,row,at,all\n" + rest,  // non-numeric
      header + "\n" + second + "\n" + first + "\n" + rest,           // non-monotonic
      header + "\n" + first + "\n" + second + "\n",                  // too few rows
  };
  for (const auto& csv : cases) {
    std::ofstream(dir / "data/winter_stride.csv", std::ios::trunc) << csv;
    const Run r = run_rpbc("simulate " + shell_quote((dir / "spec.json").string()) + " --out " +
                           shell_quote((dir / "out").string()));
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("winter_stride.csv"));
    CHECK(empty_dir(dir / "out"));
  }
}

TEST_CASE("a file name that is not UTF-8 runs and reports with U+FFFD", "[cli][hostile]") {
  // Paths are bytes: the run must not abort when a report quotes one (nlohmann-json throws on
  // invalid UTF-8 unless told otherwise); the byte 0xFF is written as U+FFFD.
  const fs::path dir = cli_temp_dir() /
                       "sp\xff"
                       "ec";
  fs::remove_all(dir);
  fs::create_directories(dir / "models");
  fs::copy(source_path("experiments/planar_2link_sinusoid.json"), dir / "spec.json");
  for (const auto& e : fs::directory_iterator(source_path("experiments/models")))
    fs::copy(e.path(), dir / "models" / e.path().filename());
  const Run ok = run_rpbc("simulate " + shell_quote((dir / "spec.json").string()) + " --out " +
                          shell_quote((dir / "out").string()));
  INFO(ok.err);
  REQUIRE(ok.exit_code == 0);
  const auto manifest = nlohmann::json::parse(read_all(dir / "out/manifest.json"));
  CHECK_THAT(manifest["spec_file"].get<std::string>(), Catch::Contains("sp\xEF\xBF\xBD"
                                                                       "ec"));
  CHECK(nlohmann::json::parse(read_all(dir / "out/summary.json"))["status"] == "ok");
  // A mistake under such a path: one message naming it (bytes replaced), exit 2.
  const Run missing = run_rpbc("simulate " + shell_quote((dir / "missing.json").string()) +
                               " --out " + shell_quote((dir / "out2").string()));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Catch::Contains("missing.json"));
  CHECK(empty_dir(dir / "out2"));
}
