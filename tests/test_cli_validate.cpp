// End-to-end tests of the rpbc executable: exit codes and the one-line error on stderr for
// `validate`, `schema` and the root options.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <rpbc/version.hpp>
#include <sstream>
#include <string>
#include <system_error>

#include "cli_support.hpp"
#include "spec/schema.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace rpbc::test;

const fs::path kModelSchema = fs::path(RPBC_SOURCE_DIR) / "schemas/model.schema.json";
const fs::path kShippedModel = fs::path(RPBC_SOURCE_DIR) / "experiments/models/planar_2link.json";

}  // namespace

TEST_CASE("cli: --version prints the version and commit", "[cli]") {
  const Run r = run_rpbc("--version");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains(rpbc::kVersion) && Catch::Contains(rpbc::kGitCommit));
}

TEST_CASE("cli: no subcommand is a usage error", "[cli]") {
  CHECK(run_rpbc("").exit_code == 2);
  CHECK(run_rpbc("frobnicate").exit_code == 2);
}

TEST_CASE("cli: validate reports malformed JSON with file and line", "[cli][validate]") {
  const auto path = write_temp_file("malformed.json", "{\n  \"rpbc_model\": \"1\",\n  oops\n}");
  const Run r = run_rpbc("validate " + shell_quote(path.string()));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err,
             Catch::StartsWith("rpbc: error: " + path.string() + ": invalid JSON at line 3"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one line
}

TEST_CASE("cli: validate needs a kind key", "[cli][validate]") {
  const auto path = write_temp_file("nokind.json", R"({"name": "x"})");
  const Run r = run_rpbc("validate " + shell_quote(path.string()));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains(path.string()) && Catch::Contains("\"rpbc_model\"") &&
                        Catch::Contains("\"rpbc_spec\""));
}

TEST_CASE("cli: validate reports a missing file", "[cli][validate]") {
  const Run r = run_rpbc("validate /nonexistent/rpbc/x.json");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("/nonexistent/rpbc/x.json: cannot open file: No such file"));
}

TEST_CASE("cli: schema with an unknown name lists the valid names", "[cli][schema]") {
  const Run r = run_rpbc("schema nosuch");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("unknown schema \"nosuch\""));
  for (const auto& name : rpbc::spec::schema_names()) CHECK_THAT(r.err, Catch::Contains(name));
}

TEST_CASE("cli: schema without a name lists the names", "[cli][schema]") {
  const Run r = run_rpbc("schema");
  CHECK(r.exit_code == 0);
  for (const auto& name : rpbc::spec::schema_names()) CHECK_THAT(r.out, Catch::Contains(name));
}

TEST_CASE("cli: schema prints each embedded schema as JSON", "[cli][schema]") {
  for (const auto& name : rpbc::spec::schema_names()) {
    INFO(name);
    const Run r = run_rpbc("schema " + name);
    CHECK(r.exit_code == 0);
    CHECK(json::parse(r.out) == rpbc::spec::schema_json(name));
    CHECK_THAT(r.out, Catch::StartsWith("{\n  \""));  // 2-space indent
  }
}

TEST_CASE("cli: validate accepts a shipped model and rejects broken copies", "[cli][validate]") {
  if (!fs::exists(kModelSchema) || !fs::exists(kShippedModel)) {
    WARN("schemas/model.schema.json or the shipped model is missing: skipped");
    return;
  }
  const Run ok = run_rpbc("validate " + shell_quote(kShippedModel.string()));
  CHECK(ok.exit_code == 0);
  CHECK(ok.out == "ok: " + kShippedModel.string() + " (model)\n");

  json doc = json::parse(read_all(kShippedModel));
  doc["joints"][0]["link"]["mass"] = "heavy";
  const auto bad_type = write_temp_file("bad_type.json", doc.dump(2));
  const Run r1 = run_rpbc("validate " + shell_quote(bad_type.string()));
  CHECK(r1.exit_code == 2);
  CHECK_THAT(r1.err, Catch::Contains(bad_type.string() +
                                     ": /joints/0/link/mass: expected number, got string"));

  doc = json::parse(read_all(kShippedModel));
  doc["joints"][0]["link"]["mas"] = doc["joints"][0]["link"]["mass"];
  doc["joints"][0]["link"].erase("mass");
  const auto typo = write_temp_file("typo.json", doc.dump(2));
  const Run r2 = run_rpbc("validate " + shell_quote(typo.string()) + " " +
                          shell_quote(kShippedModel.string()));
  CHECK(r2.exit_code == 2);  // every file is checked; any failure fails the run
  CHECK_THAT(r2.err, Catch::Contains("/joints/0/link/mas: unknown key \"mas\"") &&
                         Catch::Contains("did you mean \"mass\"?"));
  CHECK_THAT(r2.out, Catch::Contains("ok: " + kShippedModel.string()));
}

TEST_CASE("cli: validate applies --set before validating", "[cli][validate]") {
  if (!fs::exists(kModelSchema) || !fs::exists(kShippedModel)) {
    WARN("schemas/model.schema.json or the shipped model is missing: skipped");
    return;
  }
  const std::string file = shell_quote(kShippedModel.string());
  CHECK(run_rpbc("validate " + file + " --set /name=renamed").exit_code == 0);
  const Run r = run_rpbc("validate " + file + " --set /joints/0/link/mass=-2");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("/joints/0/link/mass: value -2 is below the minimum 0") &&
                        Catch::Contains("the value comes from --set /joints/0/link/mass=-2"));
  const Run bad = run_rpbc("validate " + file + " --set nopointer=1");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Contains("rpbc: error: --set: "));
}
