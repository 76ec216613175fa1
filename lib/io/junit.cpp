#include "io/junit.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "io/csv_cells.hpp"

namespace rpbc::io {

namespace {

std::string describe(const CheckOutcome& c) {
  if (!c.text.empty()) return c.text;
  if (std::isnan(c.value)) return c.metric + ": " + check_comparison(c);  // as on stdout
  return c.metric + " = " + shortest_number(c.value) + " (required " + c.comparison + " " +
         shortest_number(c.bound) + ")";
}

}  // namespace

std::string check_comparison(const CheckOutcome& c) {
  if (std::isnan(c.value))
    return "no value (required " + c.comparison + " " + shortest_number(c.bound) + ")";
  return shortest_number(c.value) + " " + c.comparison + " " + shortest_number(c.bound);
}

std::string xml_escape(const std::string& text) {
  // An XML document is UTF-8: bytes that are not (a file name's, say) become U+FFFD exactly as
  // the JSON reports write them (nlohmann's replace handler, io/json_output.hpp), so a report
  // rebuilt from a manifest's strings is the same bytes as the one written first.
  const std::string s =
      nlohmann::json::parse(
          nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace))
          .get<std::string>();
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char ch = s[i];
    const auto u = static_cast<unsigned char>(ch);
    // U+FFFE and U+FFFF (UTF-8 EF BF BE, EF BF BF) are not XML characters either.
    if (u == 0xEF && i + 2 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0xBF &&
        (static_cast<unsigned char>(s[i + 2]) & 0xFE) == 0xBE) {
      i += 2;
      continue;
    }
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '\t':
        out += "&#9;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\r':
        out += "&#13;";
        break;
      default:
        if (u >= 0x20) out += ch;  // other C0 controls are not allowed anywhere in XML 1.0
    }
  }
  return out;
}

CheckOutcome run_status_outcome(const std::string& status, const std::string& reason) {
  const bool ok = status == "ok";
  CheckOutcome o{"run completed", "/status", ok ? 0.0 : 1.0, "==", 0.0, ok, "", ""};
  o.text = "status = " + status + (reason.empty() ? "" : ": " + reason);
  if (!ok) o.message = o.text;
  return o;
}

std::vector<CheckOutcome> run_cases(std::vector<CheckOutcome> checks, const std::string& status,
                                    const std::string& reason) {
  checks.push_back(run_status_outcome(status, reason));
  return checks;
}

std::string junit_xml(const std::string& suite_name, const std::vector<CheckOutcome>& checks,
                      double wall_time_s) {
  return junit_xml_suites(suite_name, {JUnitSuite{suite_name, checks, wall_time_s}}, wall_time_s);
}

std::string junit_xml_suites(const std::string& name, const std::vector<JUnitSuite>& suites,
                             double wall_time_s) {
  const auto counts = [](std::size_t tests, std::size_t failures, double time_s) {
    return " tests=\"" + std::to_string(tests) + "\" failures=\"" + std::to_string(failures) +
           "\" errors=\"0\" time=\"" + shortest_number(time_s) + "\"";
  };
  std::size_t tests = 0, failures = 0;
  std::string body;
  for (const JUnitSuite& suite : suites) {
    std::size_t suite_failures = 0;
    for (const CheckOutcome& c : suite.cases) suite_failures += c.passed ? 0 : 1;
    tests += suite.cases.size();
    failures += suite_failures;
    const std::string suite_name = xml_escape(suite.name);
    body += "  <testsuite name=\"" + suite_name + "\"" +
            counts(suite.cases.size(), suite_failures, suite.time_s) + " skipped=\"0\">\n";
    for (const CheckOutcome& c : suite.cases) {
      const std::string detail = xml_escape(describe(c));
      body +=
          "    <testcase name=\"" + xml_escape(c.name) + "\" classname=\"" + suite_name + "\">\n";
      if (!c.passed) {
        const std::string msg = c.message.empty() ? detail : xml_escape(c.message);
        body += "      <failure message=\"" + msg + "\" type=\"check\">" + detail + "</failure>\n";
      }
      body += "      <system-out>" + detail + "</system-out>\n";
      body += "    </testcase>\n";
    }
    body += "  </testsuite>\n";
  }
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"" + xml_escape(name) + "\"" + counts(tests, failures, wall_time_s) +
       ">\n";
  x += body;
  x += "</testsuites>\n";
  return x;
}

}  // namespace rpbc::io
