#include "io/junit.hpp"

#include <cmath>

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

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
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

std::string junit_xml(const std::string& suite_name, const std::vector<CheckOutcome>& checks,
                      double wall_time_s) {
  std::size_t failures = 0;
  for (const CheckOutcome& c : checks) failures += c.passed ? 0 : 1;
  const std::string name = xml_escape(suite_name);
  const std::string counts = " tests=\"" + std::to_string(checks.size()) + "\" failures=\"" +
                             std::to_string(failures) + "\" errors=\"0\" time=\"" +
                             shortest_number(wall_time_s) + "\"";

  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"" + name + "\"" + counts + ">\n";
  x += "  <testsuite name=\"" + name + "\"" + counts + " skipped=\"0\">\n";
  for (const CheckOutcome& c : checks) {
    const std::string detail = xml_escape(describe(c));
    x += "    <testcase name=\"" + xml_escape(c.name) + "\" classname=\"" + name + "\">\n";
    if (!c.passed) {
      const std::string msg = c.message.empty() ? detail : xml_escape(c.message);
      x += "      <failure message=\"" + msg + "\" type=\"check\">" + detail + "</failure>\n";
    }
    x += "      <system-out>" + detail + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace rpbc::io
