// lib/spec/json_file: strict JSON input (syntax errors with line:column, duplicate keys, depth,
// size, missing files, top-level type).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "test_support.hpp"

namespace {

using rpbc::UserError;
using rpbc::spec::load_json_file;
using rpbc::spec::parse_json_text;

using rpbc::test::user_error_of;

// One directory per test process, removed when the process exits.
struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("rpbc_test_spec_json_" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

std::filesystem::path temp_file(const std::string& name, const std::string& content) {
  static const TempDir dir;
  const auto path = dir.path / name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

std::string nested_objects(int levels) {
  std::string s;
  for (int i = 0; i < levels; ++i) s += i == 0 ? "{" : "\"a\":{";
  s += "\"x\":1";
  for (int i = 0; i < levels; ++i) s += "}";
  return s;
}

}  // namespace

TEST_CASE("spec json: a valid object parses", "[spec][json]") {
  const auto doc = parse_json_text(R"({"a": [1, 2.5, "x"], "b": {"c": null}})", "t.json");
  CHECK(doc.at("a").at(1) == 2.5);
  CHECK(doc.at("b").at("c").is_null());
}

TEST_CASE("spec json: malformed JSON reports line and column", "[spec][json]") {
  const auto e =
      user_error_of([] { parse_json_text("{\n  \"a\": 1,\n  \"b\": x\n}", "bad.json"); });
  CHECK(e.file() == "bad.json");
  CHECK_THAT(e.message(), Catch::Contains("line 3, column 8"));
  CHECK_THAT(e.what(), Catch::StartsWith("bad.json: invalid JSON at line 3"));
}

TEST_CASE("spec json: an empty text is malformed at line 1 column 1", "[spec][json]") {
  const auto e = user_error_of([] { parse_json_text("", "empty.json"); });
  CHECK_THAT(e.message(), Catch::Contains("line 1, column 1"));
}

TEST_CASE("spec json: a trailing comma is malformed", "[spec][json]") {
  const auto e = user_error_of([] { parse_json_text("{\"a\": 1,}", "t.json"); });
  CHECK_THAT(e.message(), Catch::Contains("line 1, column 9"));
}

TEST_CASE("spec json: NaN and Infinity are rejected", "[spec][json]") {
  CHECK_THROWS_AS(parse_json_text(R"({"a": NaN})", "t.json"), UserError);
  CHECK_THROWS_AS(parse_json_text(R"({"a": Infinity})", "t.json"), UserError);
  CHECK_THROWS_AS(parse_json_text(R"({"a": -Infinity})", "t.json"), UserError);
}

TEST_CASE("spec json: a duplicate key is an error with its pointer", "[spec][json]") {
  const auto e =
      user_error_of([] { parse_json_text(R"({"a": {"b": 1, "c": 2, "b": 3}})", "d.json"); });
  CHECK(e.pointer() == "/a/b");
  CHECK_THAT(e.message(), Catch::Contains("duplicate key \"b\""));
}

TEST_CASE("spec json: duplicate key pointers count array elements", "[spec][json]") {
  const auto e = user_error_of(
      [] { parse_json_text(R"({"l": [1, [2, 3], {"x": 1}, {"x": 1, "x": 2}]})", "d.json"); });
  CHECK(e.pointer() == "/l/3/x");
}

TEST_CASE("spec json: duplicate key pointers escape ~ and /", "[spec][json]") {
  const auto e = user_error_of([] { parse_json_text(R"({"a/b": {"~k": 1, "~k": 2}})", "d.json"); });
  CHECK(e.pointer() == "/a~1b/~0k");
}

TEST_CASE("spec json: the same key in different objects is fine", "[spec][json]") {
  CHECK_NOTHROW(
      parse_json_text(R"({"a": {"x": 1}, "b": {"x": 2}, "l": [{"x": 1}, {"x": 2}]})", "t"));
}

TEST_CASE("spec json: 64 levels of nesting are allowed, 65 are not", "[spec][json]") {
  CHECK_NOTHROW(parse_json_text(nested_objects(64), "deep.json"));
  const auto e = user_error_of([] { parse_json_text(nested_objects(65), "deep.json"); });
  CHECK_THAT(e.message(), Catch::Contains("deeper than 64"));
  std::string pointer;
  for (int i = 0; i < 64; ++i) pointer += "/a";
  CHECK(e.pointer() == pointer);
}

TEST_CASE("spec json: nesting depth counts arrays", "[spec][json]") {
  const std::string text = "{\"a\":" + std::string(64, '[') + std::string(64, ']') + "}";
  const auto e = user_error_of([&] { parse_json_text(text, "deep.json"); });
  CHECK_THAT(e.message(), Catch::Contains("deeper than 64"));
}

TEST_CASE("spec json: the top level must be an object", "[spec][json]") {
  const auto e = user_error_of([] { parse_json_text("[1, 2]", "arr.json"); });
  CHECK_THAT(e.message(), Catch::Contains("top level must be a JSON object, got array"));
}

TEST_CASE("spec json: load_json_file reads a file", "[spec][json]") {
  const auto path = temp_file("ok.json", R"({"k": "v"})");
  CHECK(load_json_file(path).at("k") == "v");
}

TEST_CASE("spec json: a missing file cannot be opened", "[spec][json]") {
  const auto e = user_error_of([] { load_json_file("/nonexistent/rpbc/missing.json"); });
  CHECK(e.file() == "/nonexistent/rpbc/missing.json");
  CHECK(e.message() == "cannot open file: No such file or directory");
}

TEST_CASE("spec json: a directory cannot be opened as a file", "[spec][json]") {
  const auto e = user_error_of([] { load_json_file(std::filesystem::temp_directory_path()); });
  CHECK_THAT(e.message(), Catch::Contains("Is a directory"));
}

TEST_CASE("spec json: a file over the size limit is rejected naming the limit", "[spec][json]") {
  const auto path = temp_file("big.json", "{\"a\": \"" + std::string(1024 * 1024, 'x') + "\"}");
  const auto e = user_error_of([&] { load_json_file(path, 1024 * 1024); });
  CHECK_THAT(e.message(), Catch::Contains("1 MiB"));
  const auto small = user_error_of([&] { load_json_file(path, 100); });
  CHECK_THAT(small.message(), Catch::Contains("100 bytes"));
  CHECK_NOTHROW(load_json_file(path, 2 * 1024 * 1024));
}

TEST_CASE("spec json: syntax errors in files name the file", "[spec][json]") {
  const auto path = temp_file("syntax.json", "{\n\"a\": [1, 2,,]\n}");
  const auto e = user_error_of([&] { load_json_file(path); });
  CHECK(e.file() == path.string());
  CHECK_THAT(e.message(), Catch::Contains("line 2, column 12"));
}

TEST_CASE("spec json: a number beyond double's range is a user error", "[spec][json]") {
  // Found by fuzzing the model loader: nlohmann throws out_of_range, which escaped as exit 70.
  const auto e =
      rpbc::test::user_error_of([] { rpbc::spec::parse_json_text("{\"m\": 1e400}", "big.json"); });
  CHECK(e.file() == "big.json");
  CHECK_THAT(e.message(), Catch::Contains("number overflow"));
  CHECK_THAT(e.message(), !Catch::Contains("json.exception"));
}

TEST_CASE("spec json: a number beyond double's range is reported at its line and column",
          "[spec][json]") {
  const UserError e = user_error_of([] { parse_json_text("{\n  \"a\": [1,\n    1e400]\n}", "f"); });
  CHECK_THAT(e.message(), Catch::Contains("line 3, column 5") && Catch::Contains("1e400"));
}

TEST_CASE("spec json: a NUL quoted in a message does not cut it short", "[spec][json]") {
  const UserError e("f.csv", "", std::string("duplicate column name \"a\0b\"", 27), "rename it");
  const std::string what = e.what();
  CHECK(what == "f.csv: duplicate column name \"a\\x00b\" (hint: rename it)");
}
