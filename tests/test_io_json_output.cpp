#include <catch2/catch.hpp>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "io/json_output.hpp"
#include "io/provenance.hpp"

using rpbc::io::dump_json;
using rpbc::io::finite_or_null;

TEST_CASE("io: dump_json is indented by 2 and ends with a newline", "[io]") {
  const nlohmann::json j = {{"a", 1}, {"b", {1.5, 2}}};
  const std::string s = dump_json(j);
  CHECK(s.back() == '\n');
  CHECK(s == "{\n  \"a\": 1,\n  \"b\": [\n    1.5,\n    2\n  ]\n}\n");
  CHECK(nlohmann::json::parse(s) == j);
}

TEST_CASE("io: finite_or_null writes null for non-finite values", "[io]") {
  CHECK(finite_or_null(std::nan("")).is_null());
  CHECK(finite_or_null(std::numeric_limits<double>::infinity()).is_null());
  CHECK(finite_or_null(-std::numeric_limits<double>::infinity()).is_null());
  CHECK(finite_or_null(0.25) == 0.25);
}

TEST_CASE("io: provenance has only the deterministic build fields", "[io]") {
  const nlohmann::json p = rpbc::io::provenance();
  CHECK(p.size() == 4);
  for (const char* k : {"rpbc_version", "git_commit", "compiler", "build_type"}) {
    REQUIRE(p.contains(k));
    CHECK(p[k].is_string());
  }
  CHECK(p == rpbc::io::provenance());
}

TEST_CASE("io: utc_timestamp_now is ISO 8601 UTC", "[io]") {
  const std::string t = rpbc::io::utc_timestamp_now();
  const std::string shape = "dddd-dd-ddTdd:dd:ddZ";  // d = any digit
  REQUIRE(t.size() == shape.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    CHECK(
        (shape[i] == 'd' ? std::isdigit(static_cast<unsigned char>(t[i])) != 0 : t[i] == shape[i]));
  }
}
