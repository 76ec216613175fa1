// Loading gait CSV files: the Winter stride, phase derived from time, and one check per class
// of input error (each must name the file and the line).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "reference/gait_table.hpp"
#include "spec/error.hpp"

namespace fs = std::filesystem;
using rpbc::reference::load_gait_csv;

namespace {

// A fresh temporary directory per test case (ctest may run test cases in parallel).
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("rpbc_gait_table_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path(name);
    std::ofstream(p) << text;
    return p;
  }

 private:
  fs::path dir_;
};

// n good rows of phase,knee_deg after a comment and a header.
std::string good_rows(int n) {
  std::string s = "# comment\nphase,knee_deg\n";
  for (int i = 0; i < n; ++i) s += std::to_string(i / double(n)) + "," + std::to_string(i) + "\n";
  return s;
}

// Loads `text` and returns the UserError's what(), or "" if it loaded.
std::string load_error(const TempDir& tmp, const std::string& text) {
  const fs::path p = tmp.write("bad.csv", text);
  try {
    load_gait_csv(p);
  } catch (const rpbc::UserError& e) {
    CHECK(e.file() == p.string());
    return e.what();
  }
  return "";
}

void check_error(const TempDir& tmp, const std::string& text, const std::string& line,
                 const std::string& message_part) {
  const std::string what = load_error(tmp, text);
  INFO(what);
  CHECK(what.find("bad.csv: " + line) != std::string::npos);  // file, then "line N"
  CHECK(what.find(message_part) != std::string::npos);
}

}  // namespace

TEST_CASE("reference: loads the Winter stride", "[reference]") {
  const auto t =
      load_gait_csv(std::string(RPBC_SOURCE_DIR) + "/experiments/data/winter_stride.csv");
  CHECK(t.rows() == 69);
  CHECK(t.column_names() == std::vector<std::string>{"phase", "time_s", "hip_height_m", "thigh_deg",
                                                     "knee_deg", "ankle_deg"});
  CHECK_FALSE(t.phase_from_time());
  CHECK(t.phase().front() == 0.0);
  CHECK(t.phase().back() == Approx(0.9848));
  CHECK(t.column("knee_deg")[1] == Approx(1.10));
  CHECK(t.column("hip_height_m").size() == 69);
  // 0.972 s + 0.972/68 s; the file's comment gives 0.987 s.
  REQUIRE(t.recorded_period_s().has_value());
  CHECK(*t.recorded_period_s() == Approx(0.972 * 69.0 / 68.0));
}

TEST_CASE("reference: phase derived from time_s", "[reference]") {
  TempDir tmp;
  std::string s = "time_s,x\n";
  for (int i = 0; i < 10; ++i) s += std::to_string(0.5 + 0.1 * i) + ", " + std::to_string(i) + "\n";
  const auto t = load_gait_csv(tmp.write("time.csv", s));
  CHECK(t.phase_from_time());
  REQUIRE(t.recorded_period_s().has_value());
  CHECK(*t.recorded_period_s() == Approx(1.0));  // span 0.9 + mean spacing 0.1
  for (int i = 0; i < 10; ++i) CHECK(t.phase()[i] == Approx(0.1 * i).margin(1e-12));
  CHECK(t.column("phase") == t.phase());
}

TEST_CASE("reference: tolerant parsing of blanks and CRLF and plus signs and mid-file comments",
          "[reference]") {
  TempDir tmp;
  std::string s = "\xEF\xBB\xBF# c\r\n phase , a \r\n\r\n";
  for (int i = 0; i < 8; ++i)
    s += std::to_string(i / 8.0) + ", +" + std::to_string(i) + "e0\r\n# mid\n";
  const auto t = load_gait_csv(tmp.write("ok.csv", s));
  CHECK(t.rows() == 8);
  CHECK(t.column("a")[7] == 7.0);
}

TEST_CASE("reference: unknown column suggests the close names", "[reference]") {
  TempDir tmp;
  const auto t = load_gait_csv(tmp.write("g.csv", good_rows(8)));
  try {
    t.column("Knee_dge");
    FAIL("no error");
  } catch (const rpbc::UserError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("g.csv") != std::string::npos);
    CHECK(what.find("did you mean \"knee_deg\"") != std::string::npos);
    CHECK(what.find("available columns: \"phase\", \"knee_deg\"") != std::string::npos);
  }
  CHECK_THROWS_WITH(t.column("zzzzzzzzzz"), !Catch::Contains("did you mean"));
}

TEST_CASE("reference: gait CSV errors name the file and line", "[reference]") {
  TempDir tmp;
  SECTION("missing file") {
    CHECK_THROWS_WITH(load_gait_csv(tmp.path("missing.csv")),
                      Catch::Contains("missing.csv: no such file"));
  }
  SECTION("empty file") {
    check_error(tmp, "", "line 1", "empty file");
  }
  SECTION("blank lines only") {
    check_error(tmp, "\n  \n", "line 1", "empty file");
  }
  SECTION("comments only: no header") {
    check_error(tmp, "# a\n# b\n", "line 2", "no header");
  }
  SECTION("numeric first line: no header") {
    check_error(tmp, "# a\n0.0,1.0\n0.1,2.0\n", "line 2", "no header");
  }
  SECTION("wrong number of fields") {
    std::string s = good_rows(8) + "0.95,1,2\n";
    check_error(tmp, s, "line 11", "expected 2 fields");
    check_error(tmp, "phase,a\n0.0\n", "line 2", "found 1");
  }
  SECTION("not a number") {
    check_error(tmp, "phase,knee_deg\n0.0,1\n0.1,abc\n", "line 3, column knee_deg",
                "not a number: \"abc\"");
    check_error(tmp, "phase,knee_deg\n0.0,\n", "line 2, column knee_deg", "not a number");
    check_error(tmp, "phase,knee_deg\n0.0,1.5x\n", "line 2, column knee_deg", "not a number");
  }
  SECTION("non-finite value") {
    check_error(tmp, "phase,knee_deg\n0.0,nan\n", "line 2, column knee_deg", "not a finite");
    check_error(tmp, "phase,knee_deg\n0.0,-inf\n", "line 2, column knee_deg", "not a finite");
    // Finite but no angle of a stride (a unit mistake): said at the cell, not left to the fit.
    check_error(tmp, "phase,knee_deg\n0.0,1e300\n", "line 2, column knee_deg",
                "1e300 is outside ±1e6");
    check_error(tmp, "phase,knee_deg\n0.0,1e999\n", "line 2, column knee_deg", "not a");
  }
  SECTION("phase not increasing") {
    check_error(tmp, "phase,a\n0.0,1\n0.2,1\n0.2,1\n", "line 4, column phase", "does not increase");
    check_error(tmp, "phase,a\n0.0,1\n0.2,1\n0.1,1\n", "line 4, column phase", "does not increase");
    check_error(tmp, "time_s,a\n0.0,1\n0.2,1\n0.1,1\n", "line 4, column time_s",
                "does not increase");
  }
  SECTION("phase outside [0, 1)") {
    check_error(tmp, "phase,a\n0.0,1\n1.0,1\n", "line 3, column phase", "outside [0, 1)");
    check_error(tmp, "phase,a\n-0.1,1\n", "line 2, column phase", "outside [0, 1)");
  }
  SECTION("fewer than 8 rows") {
    check_error(tmp, good_rows(7), "line 9", "only 7 data rows");
    CHECK(load_error(tmp, good_rows(8)).empty());
  }
  SECTION("more than 100000 rows") {
    std::string s = "phase,a\n";
    s.reserve(2'000'000);
    for (int i = 0; i <= 100000; ++i) s += std::to_string(i * 1e-6) + ",0\n";
    check_error(tmp, s, "line 100002", "more than 100000 data rows");
  }
  SECTION("duplicate column name") {
    check_error(tmp, "# x\nphase,a,a\n", "line 2", "duplicate column name \"a\"");
  }
  SECTION("empty column name") {
    check_error(tmp, "phase,,a\n", "line 1", "empty column name");
  }
  SECTION("no phase or time column") {
    std::string s = "# x\nhip,a\n";
    for (int i = 0; i < 8; ++i) s += std::to_string(i) + ",0\n";
    check_error(tmp, s, "line 2", "no \"phase\" or \"time_s\" column");
  }
}
