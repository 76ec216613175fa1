#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/json_output.hpp"
#include "io/junit.hpp"
#include "sweep/check_reason.hpp"
#include "test_support.hpp"

using rpbc::io::CheckOutcome;
using rpbc::io::junit_xml;
using rpbc::test::count_occurrences;

TEST_CASE("io: junit XML counts tests and failures", "[io]") {
  const std::vector<CheckOutcome> checks = {
      {"tracking", "rms_error", 0.01, "<=", 0.05, true, "", ""},
      {"torque", "peak_torque", 120.5, "<=", 100, false, "", ""},
      {"energy", "energy_j", 3, ">=", 5, false, "too little energy", ""},
  };
  const std::string x = junit_xml("campaign", checks, 1.5);
  CHECK(x.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites ", 0) == 0);
  CHECK(count_occurrences(x, "tests=\"3\" failures=\"2\"") == 2);  // testsuites and testsuite
  CHECK(count_occurrences(x, "<testcase ") == 3);
  CHECK(count_occurrences(x, "<failure ") == 2);
  CHECK_THAT(x, Catch::Contains("time=\"1.5\""));
  CHECK_THAT(x, Catch::Contains("message=\"peak_torque = 120.5 (required &lt;= 100)\""));
  CHECK_THAT(x, Catch::Contains("message=\"too little energy\""));
  CHECK(x.ends_with("\n</testsuites>\n"));
}

TEST_CASE("io: junit XML escapes special characters", "[io]") {
  const std::vector<CheckOutcome> checks = {
      {"a<b>&\"c'", "m", 1, "<", 0, false, "x < y & \"z\" 'w'\n", ""},
  };
  const std::string x = junit_xml("s&s", checks, 0);
  CHECK_THAT(x, Catch::Contains("name=\"a&lt;b&gt;&amp;&quot;c&apos;\""));
  CHECK_THAT(x, Catch::Contains("message=\"x &lt; y &amp; &quot;z&quot; &apos;w&apos;&#10;\""));
  CHECK_THAT(x, Catch::Contains("name=\"s&amp;s\""));
  // U+FFFE and U+FFFF are not XML characters; U+FFFD is.
  CHECK(rpbc::io::xml_escape("a\xEF\xBF\xBE"
                             "b\xEF\xBF\xBF"
                             "c\xEF\xBF\xBD") == "abc\xEF\xBF\xBD");
  CHECK(rpbc::io::xml_escape(std::string("a\x01"
                                         "b")) == "ab");
}

TEST_CASE("io: junit XML writes bytes that are not UTF-8 as the JSON reports do", "[io]") {
  // A reason naming a file whose name is not UTF-8: the XML stays well-formed, and a report
  // rebuilt from the manifest's copy of the reason (a sweep's --resume --junit) is the same.
  const std::string reason = "cannot open /data/run\xFF\xFE.json: \xC3(\xE2\x82 truncated";
  const std::string escaped = rpbc::io::xml_escape(reason);
  CHECK(escaped.find('\xFF') == std::string::npos);
  CHECK_THAT(escaped, Catch::Contains("run\xEF\xBF\xBD"));
  const auto round_trip = nlohmann::json::parse(rpbc::io::dump_json({{"reason", reason}}));
  CHECK(rpbc::io::xml_escape(round_trip["reason"].get<std::string>()) == escaped);
  // Valid UTF-8 passes through.
  CHECK(rpbc::io::xml_escape("\xCE\x98\xE2\x82\x80 \xF0\x9F\x99\x82") ==
        "\xCE\x98\xE2\x82\x80 \xF0\x9F\x99\x82");
}

TEST_CASE("io: junit XML with no checks is a valid empty suite", "[io]") {
  const std::string x = junit_xml("empty", {}, 0);
  CHECK(count_occurrences(x, "tests=\"0\" failures=\"0\"") == 2);
  CHECK(count_occurrences(x, "<testcase ") == 0);
}

TEST_CASE("io: a sweep's check reason quotes the numbers compared in full", "[io]") {
  const std::vector<CheckOutcome> checks = {
      {"toe", "/contacts/toe/peak_normal_force_N", 2500.0004, "<=", 2500, false, "", ""},
      {"hip", "/joints/hip/peak_square_error", 1e-6, "<=", 1e-5, true, "", ""},
      {"knee", "/joints/knee/rms_error", 0.1 + 0.2, "<=", 0.3, false, "", ""},
  };
  CHECK(rpbc::sweep::failed_checks_reason(checks) ==
        "check toe: 2500.0004 <= 2500 failed; check knee: 0.30000000000000004 <= 0.3 failed");
  CHECK(rpbc::sweep::failed_checks_reason({checks[1]}).empty());
  // A metric without a value (a campaign's std over one sample) says so, not "nan".
  const CheckOutcome none{"sd", "/metrics/x/std", NAN, "<=", 5, false, "", ""};
  CHECK(rpbc::io::check_comparison(none) == "no value (required <= 5)");
  CHECK(rpbc::sweep::failed_checks_reason({none}) == "check sd: no value (required <= 5) failed");
  CHECK(rpbc::io::check_comparison(checks[0]) == "2500.0004 <= 2500");
  // The JUnit report words it as stdout does.
  const std::string xml = rpbc::io::junit_xml("suite", {none}, 0.0);
  CHECK_THAT(xml, Catch::Contains("no value (required &lt;= 5)") && !Catch::Contains("nan"));
}

TEST_CASE("io: a junit document of several suites sums their counts", "[io]") {
  const CheckOutcome pass{"p", "/m", 1, "<=", 2, true, "", ""};
  const CheckOutcome fail{"f", "/m", 3, "<=", 2, false, "", ""};
  const std::string x = rpbc::io::junit_xml_suites(
      "all", {{"one", {pass, fail}, 0.5}, {"two", {fail, fail, pass}, 0}, {"none", {}, 0}}, 2);
  CHECK(count_occurrences(x, "<testsuite ") == 3);
  CHECK(count_occurrences(x, "<testcase ") == 5);
  CHECK(count_occurrences(x, "<failure ") == 3);
  CHECK_THAT(x, Catch::Contains("<testsuites name=\"all\" tests=\"5\" failures=\"3\" errors=\"0\" "
                                "time=\"2\">"));
  CHECK_THAT(x, Catch::Contains("<testsuite name=\"one\" tests=\"2\" failures=\"1\" errors=\"0\" "
                                "time=\"0.5\""));
  CHECK_THAT(x, Catch::Contains("<testsuite name=\"two\" tests=\"3\" failures=\"2\""));
  CHECK_THAT(x, Catch::Contains("<testsuite name=\"none\" tests=\"0\" failures=\"0\""));
  // A single suite is the one-suite document of junit_xml, whose suite shares the run's time.
  CHECK(junit_xml("s", {pass, fail}, 1.5) ==
        rpbc::io::junit_xml_suites("s", {{"s", {pass, fail}, 1.5}}, 1.5));
}
