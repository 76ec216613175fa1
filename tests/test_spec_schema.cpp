// lib/spec/schema: validation errors as one human message with file, pointer and hint; default
// filling; kind detection; semantic-check registry. Uses tests/data/schemas/robot.schema.json so
// that it does not depend on the shipped schemas.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "spec/schema.hpp"
#include "spec/semantic_checks.hpp"
#include "test_support.hpp"

namespace {

using nlohmann::json;
using rpbc::UserError;
namespace spec = rpbc::spec;

using rpbc::test::user_error_of;

const json& robot_schema() {
  static const json schema =
      spec::load_json_file(std::string(RPBC_SOURCE_DIR) + "/tests/data/schemas/robot.schema.json");
  return schema;
}

json valid_robot() {
  return json::parse(R"({
    "rpbc_model": "1.0",
    "name": "arm",
    "links": [{"mass": 1.0, "length": 0.5}, {"mass": 2, "length": 1, "damping": 0.3}],
    "controller": {"type": "impedance",
                   "impedance": {"knee": {"k": 100, "b": 2}, "ankle": {"k": 50, "b": 1}}}
  })");
}

UserError error_for(const json& doc) {
  return user_error_of(
      [&] { spec::validate_against_schema_json(doc, robot_schema(), "robot.json"); });
}

}  // namespace

TEST_CASE("spec schema: a valid document passes", "[spec][schema]") {
  CHECK_NOTHROW(spec::validate_against_schema_json(valid_robot(), robot_schema(), "robot.json"));
  json pid = valid_robot();
  pid["controller"] = {{"type", "pid"}, {"kp", 10}, {"kd", 1}};
  CHECK_NOTHROW(spec::validate_against_schema_json(pid, robot_schema(), "robot.json"));
}

TEST_CASE("spec schema: a wrong type names the pointer and the types", "[spec][schema]") {
  json doc = valid_robot();
  doc["links"][1]["mass"] = "heavy";
  const auto e = error_for(doc);
  CHECK(e.file() == "robot.json");
  CHECK(e.pointer() == "/links/1/mass");
  CHECK(e.message() == "expected number, got string");
}

TEST_CASE("spec schema: a non-integer for an integer says so", "[spec][schema]") {
  json doc = valid_robot();
  doc["solver"] = {{"max_steps", 1.5}};
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/solver/max_steps");
  CHECK(e.message() == "expected integer, got number 1.5");
}

TEST_CASE("spec schema: an unknown key gets a did-you-mean hint", "[spec][schema]") {
  json doc = valid_robot();
  doc["links"][0]["dampng"] = 0.2;
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/links/0/dampng");
  CHECK(e.message() == "unknown key \"dampng\"");
  CHECK(e.hint() == "did you mean \"damping\"?");
}

TEST_CASE("spec schema: an unknown key far from every name lists the allowed keys",
          "[spec][schema]") {
  json doc = valid_robot();
  doc["links"][0]["colour"] = "red";
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/links/0/colour");
  CHECK_THAT(e.hint(), Catch::Contains("allowed keys:") && Catch::Contains("\"mass\"") &&
                           Catch::Contains("\"damping\""));
}

TEST_CASE("spec schema: an unknown top-level key is found", "[spec][schema]") {
  json doc = valid_robot();
  doc["gravty"] = 9.8;
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/gravty");
  CHECK(e.hint() == "did you mean \"gravity\"?");
}

TEST_CASE("spec schema: a missing required key is named", "[spec][schema]") {
  json doc = valid_robot();
  doc["links"][1].erase("mass");
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/links/1");
  CHECK(e.message() == "missing required key \"mass\"");
  CHECK_THAT(e.what(), Catch::StartsWith("robot.json: /links/1: missing required key"));
}

TEST_CASE("spec schema: values out of range name the bound", "[spec][schema]") {
  json doc = valid_robot();
  doc["links"][0]["mass"] = -1;
  CHECK(error_for(doc).message() == "value -1 is below the minimum 0");
  doc = valid_robot();
  doc["links"][0]["length"] = 11.5;
  CHECK(error_for(doc).message() == "value 11.5 is above the maximum 10");
  doc = valid_robot();
  doc["links"][0]["length"] = 0;
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/links/0/length");
  CHECK(e.message() == "value 0 must be greater than 0");
}

TEST_CASE("spec schema: array sizes are checked", "[spec][schema]") {
  json doc = valid_robot();
  doc["links"] = json::array();
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/links");
  CHECK(e.message() == "expected at least 1 item, got 0");
  for (int i = 0; i < 4; ++i) doc["links"].push_back({{"mass", 1}, {"length", 1}});
  doc["links"].push_back({{"mass", 1}, {"length", 1}});
  CHECK(error_for(doc).message() == "expected at most 4 items, got 5");
}

TEST_CASE("spec schema: enum values get a did-you-mean hint", "[spec][schema]") {
  json doc = valid_robot();
  doc["solver"] = {{"method", "bfd"}};
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/solver/method");
  CHECK(e.message() == "value \"bfd\" is not one of \"bdf\", \"adams\"");
  CHECK(e.hint() == "did you mean \"bdf\"?");
}

TEST_CASE("spec schema: string patterns and lengths are checked", "[spec][schema]") {
  json doc = valid_robot();
  doc["rpbc_model"] = "v1";
  CHECK_THAT(error_for(doc).message(), Catch::Contains("does not match the pattern"));
  doc = valid_robot();
  doc["name"] = "";
  CHECK(error_for(doc).message() == "expected at least 1 character, got 0");
}

TEST_CASE("spec schema: errors inside $ref and the matching oneOf branch", "[spec][schema]") {
  json doc = valid_robot();
  doc["controller"]["impedance"]["knee"]["b"] = "soft";
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/controller/impedance/knee/b");
  CHECK(e.message() == "expected number, got string");
}

TEST_CASE("spec schema: a oneOf discriminator typo lists the alternatives", "[spec][schema]") {
  json doc = valid_robot();
  doc["controller"] = {{"type", "pdi"}, {"kp", 1}, {"kd", 2}};
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/controller/type");
  CHECK(e.message() == "value \"pdi\" is not one of \"pid\", \"impedance\"");
  CHECK(e.hint() == "did you mean \"pid\"?");
}

TEST_CASE("spec schema: a missing key in the chosen oneOf branch is reported", "[spec][schema]") {
  json doc = valid_robot();
  doc["controller"] = {{"type", "pid"}, {"kp", 1}};
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/controller");
  CHECK(e.message() == "missing required key \"kd\"");
}

TEST_CASE("spec schema: unknown keys under additionalProperties schemas", "[spec][schema]") {
  json doc = valid_robot();
  doc["controller"]["impedance"]["ankle"]["kk"] = 3;
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/controller/impedance/ankle/kk");
  CHECK(e.hint() == "did you mean \"k\"?");
}

TEST_CASE("spec schema: the deepest error is reported first", "[spec][schema]") {
  json doc = valid_robot();
  doc.erase("name");
  doc["controller"]["impedance"]["knee"]["k"] = -5;
  const auto e = error_for(doc);
  CHECK(e.pointer() == "/controller/impedance/knee/k");
  CHECK(e.message() == "value -5 is below the minimum 0");
}

TEST_CASE("spec schema: keys with / and ~ are escaped in pointers", "[spec][schema]") {
  json doc = valid_robot();
  doc["controller"]["impedance"]["a/b~c"] = {{"k", "x"}, {"b", 1}};
  CHECK(error_for(doc).pointer() == "/controller/impedance/a~1b~0c/k");
}

TEST_CASE("spec schema: suggest_closest ranks near names", "[spec][schema]") {
  const std::vector<std::string> names = {"mass", "damping", "length", "dumping"};
  CHECK(spec::suggest_closest("dampng", names) == std::vector<std::string>{"damping", "dumping"});
  CHECK(spec::suggest_closest("MASS", names) == std::vector<std::string>{"mass"});
  CHECK(spec::suggest_closest("zzzz", names).empty());
}

TEST_CASE("spec schema: an unknown schema name lists the valid names", "[spec][schema]") {
  const auto e = user_error_of([] { spec::schema_json("nosuch"); });
  CHECK_THAT(e.message(), Catch::Contains("unknown schema \"nosuch\""));
  CHECK_THAT(e.hint(), Catch::StartsWith("valid names: "));
  for (const auto& name : spec::schema_names()) CHECK_THAT(e.hint(), Catch::Contains(name));
}

TEST_CASE("spec schema: every embedded schema parses and compiles", "[spec][schema]") {
  for (const auto& name : spec::schema_names()) {
    INFO(name);
    CHECK(spec::schema_json(name).is_object());
    CHECK(&spec::schema_json(name) == &spec::schema_json(name));  // cached
  }
}

TEST_CASE("spec schema: defaults fill absent optional keys of present objects",
          "[spec][schema][defaults]") {
  json doc = valid_robot();
  doc["options"] = json::object();
  doc["controller"] = {{"type", "pid"}, {"kp", 10}, {"kd", 1}};
  spec::apply_schema_defaults_json(doc, robot_schema());
  CHECK(doc["gravity"] == 9.81);
  CHECK(doc["links"][0]["damping"] == 0.1);
  CHECK(doc["links"][1]["damping"] == 0.3);  // present values are kept
  CHECK(doc["options"] == json({{"verbose", false}, {"tolerance", 1e-6}}));
  CHECK(doc["solver"] == json({{"method", "bdf"}, {"max_steps", 5000}}));  // default {} filled
  CHECK(doc["controller"]["ki"] == 0);  // the oneOf branch that fits
  CHECK_NOTHROW(spec::validate_against_schema_json(doc, robot_schema(), "robot.json"));
}

TEST_CASE("spec schema: defaults do not create absent objects without a default",
          "[spec][schema][defaults]") {
  json doc = valid_robot();
  spec::apply_schema_defaults_json(doc, robot_schema());
  CHECK_FALSE(doc.contains("options"));
  CHECK(doc["controller"]["impedance"]["knee"]["k_max"] == 1000);  // via additionalProperties
  CHECK_FALSE(doc["controller"].contains("ki"));                   // not the impedance branch's key
}

TEST_CASE("spec schema: the document kind comes from its version key", "[spec][schema]") {
  CHECK(spec::detect_document_kind(json{{"rpbc_model", "1"}}, "m.json") == "model");
  CHECK(spec::detect_document_kind(json{{"rpbc_spec", "1"}}, "s.json") == "spec");
  const auto none = user_error_of([] {
    spec::detect_document_kind(json{{"name", "x"}}, "x.json");
  });
  CHECK_THAT(none.hint(), Catch::Contains("\"rpbc_model\"") && Catch::Contains("\"rpbc_spec\""));
  CHECK_THROWS_AS(spec::detect_document_kind(json{{"rpbc_model", "1"}, {"rpbc_spec", "1"}}, "b"),
                  UserError);
}

TEST_CASE("spec schema: registered semantic checks run for their schema only", "[spec][semantic]") {
  static int calls = 0;  // static: the registry outlives this test case
  spec::register_semantic_check("test_semantic_only", [](const json& doc, const auto& file) {
    ++calls;
    if (doc.contains("bad")) throw UserError(file.string(), "/bad", "bad is not allowed");
  });
  const int before = calls;
  CHECK_NOTHROW(spec::check_semantics("test_semantic_only", json::object(), "a.json"));
  CHECK(calls == before + 1);
  const auto e = user_error_of([] {
    spec::check_semantics("test_semantic_only", json{{"bad", 1}}, "b.json");
  });
  CHECK(e.pointer() == "/bad");
  CHECK_NOTHROW(spec::check_semantics("test_semantic_other", json{{"bad", 1}}, "c.json"));
}

TEST_CASE("spec schema: defaults pick the oneOf branch whose required keys are present",
          "[spec][schema][defaults]") {
  const json schema = json::parse(R"({
    "type": "object",
    "properties": {"geometry": {"oneOf": [
      {"type": "object", "additionalProperties": false, "required": ["mdh"],
       "properties": {"mdh": {"type": "object", "properties": {"a": {"default": 0}}}}},
      {"type": "object", "additionalProperties": false, "required": ["origin"],
       "properties": {"origin": {"type": "object"}, "axis": {"default": [0, 0, 1]}}}
    ]}}
  })");
  json mdh = {{"geometry", {{"mdh", json::object()}}}};
  spec::apply_schema_defaults_json(mdh, schema);
  CHECK(mdh["geometry"] == json({{"mdh", {{"a", 0}}}}));
  json origin = {{"geometry", {{"origin", json::object()}}}};
  spec::apply_schema_defaults_json(origin, schema);
  CHECK(origin["geometry"]["axis"] == json::array({0, 0, 1}));
}

TEST_CASE("spec schema: shipped models stay valid after default filling",
          "[spec][schema][defaults]") {
  const auto names = spec::schema_names();
  if (std::find(names.begin(), names.end(), "model") == names.end()) return;
  for (const char* model : {"planar_2link", "spatial_3dof", "prosthesis_test_robot"}) {
    const std::string path =
        std::string(RPBC_SOURCE_DIR) + "/experiments/models/" + model + ".json";
    if (!std::filesystem::exists(path)) continue;
    INFO(path);
    json doc = spec::load_json_file(path);
    spec::apply_schema_defaults(doc, "model");
    CHECK_NOTHROW(spec::validate_against_schema(doc, "model", path));
    for (const auto& joint : doc["joints"]) {
      if (joint["geometry"].contains("mdh")) CHECK(joint["geometry"]["mdh"].contains("d"));
      CHECK(joint["link"]["inertia"].contains("Ixy"));
    }
  }
}
