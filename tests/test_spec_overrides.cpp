// lib/spec/overrides: `--set /json/pointer=value` on a loaded document.
#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "spec/error.hpp"
#include "spec/overrides.hpp"
#include "test_support.hpp"

namespace {

using nlohmann::json;
using rpbc::UserError;
using rpbc::spec::apply_overrides;

using rpbc::test::user_error_of;

json base() {
  return json::parse(R"({"name": "arm", "gain": 1, "links": [{"mass": 1}], "opt": {}})");
}

json with(const std::vector<std::string>& sets) {
  json doc = base();
  apply_overrides(doc, sets, "--set");
  return doc;
}

UserError error_of(const std::string& set) {
  return user_error_of([&] { with({set}); });
}

}  // namespace

TEST_CASE("spec overrides: a number replaces a value", "[spec][overrides]") {
  CHECK(with({"/links/0/mass=2.5"})["links"][0]["mass"] == 2.5);
  CHECK(with({"/gain=-3"})["gain"] == -3);
  CHECK(with({"/gain=1e3"})["gain"] == 1000.0);
}

TEST_CASE("spec overrides: booleans and null are JSON", "[spec][overrides]") {
  const json doc = with({"/opt/verbose=true", "/opt/x=null"});
  CHECK(doc["opt"]["verbose"] == true);
  CHECK(doc["opt"]["x"].is_null());
}

TEST_CASE("spec overrides: strings plain or quoted", "[spec][overrides]") {
  CHECK(with({"/name=robot two"})["name"] == "robot two");
  CHECK(with({"/name=\"42\""})["name"] == "42");  // quoted: a string, not a number
  CHECK(with({"/name="})["name"] == "");
  CHECK(with({"/name=a=b"})["name"] == "a=b");  // only the first '=' separates
}

TEST_CASE("spec overrides: arrays and objects", "[spec][overrides]") {
  CHECK(with({"/links=[1, 2, 3]"})["links"] == json::array({1, 2, 3}));
  CHECK(with({"/opt={\"a\": {\"b\": 1}}"})["opt"]["a"]["b"] == 1);
}

TEST_CASE("spec overrides: array indices replace, - and the size append", "[spec][overrides]") {
  CHECK(with({"/links/-={\"mass\": 2}"})["links"].size() == 2);
  CHECK(with({"/links/1={\"mass\": 3}"})["links"][1]["mass"] == 3);
  CHECK(with({"/links/0=7"})["links"] == json::array({7}));
}

TEST_CASE("spec overrides: a new key in an existing object is allowed", "[spec][overrides]") {
  CHECK(with({"/opt/new_key=1"})["opt"]["new_key"] == 1);
}

TEST_CASE("spec overrides: later assignments see earlier ones", "[spec][overrides]") {
  CHECK(with({"/opt/sub={}", "/opt/sub/x=5"})["opt"]["sub"]["x"] == 5);
}

TEST_CASE("spec overrides: an assignment without '=' is an error", "[spec][overrides]") {
  const auto e = error_of("/gain");
  CHECK(e.file() == "--set");
  CHECK_THAT(e.message(), Catch::Contains("no '='"));
}

TEST_CASE("spec overrides: the pointer must start with '/'", "[spec][overrides]") {
  CHECK_THAT(error_of("gain=2").message(), Catch::Contains("not a JSON pointer"));
  CHECK_THROWS_AS(with({"=2"}), UserError);
}

TEST_CASE("spec overrides: a bad ~ escape is an error", "[spec][overrides]") {
  const auto e = error_of("/a~2b=1");
  CHECK(e.pointer() == "/a~2b");
  CHECK_THAT(e.message(), Catch::Contains("invalid JSON pointer"));
}

TEST_CASE("spec overrides: missing objects are created, missing array elements are not",
          "[spec][overrides]") {
  const auto doc = with({"/controller/gains/kp=40"});
  CHECK(doc["controller"]["gains"]["kp"] == 40);
  const auto e = error_of("/links/5/mass=1");
  CHECK(e.file() == "--set");
  CHECK(e.pointer() == "/links/5/mass");
  CHECK_THAT(e.message(), Catch::Contains("/links/5 does not exist"));
}

TEST_CASE("spec overrides: bad array indices are errors", "[spec][overrides]") {
  CHECK_THAT(error_of("/links/3=1").message(), Catch::Contains("not an index"));
  CHECK_THROWS_AS(with({"/links/x=1"}), UserError);
  CHECK_THROWS_AS(with({"/links/01=1"}), UserError);
}

TEST_CASE("spec overrides: a scalar has no members", "[spec][overrides]") {
  CHECK(error_of("/gain/x=1").message() == "cannot set: /gain is a number, not an object or array");
}
