#pragma once
// JUnit XML for check results, the format CI systems (GitLab, Jenkins, GitHub actions) render
// as a test report: one testcase per check, a failure element for each one that did not pass.
#include <string>
#include <vector>

namespace rpbc::io {

struct CheckOutcome {
  std::string name;        // e.g. "tracking_rms_knee"
  std::string metric;      // e.g. "rms_tracking_error_rad"
  double value = 0;        // measured value of the metric
  std::string comparison;  // e.g. "<=", written between value and bound
  double bound = 0;
  bool passed = false;
  std::string message;  // why it failed; a default is derived from the numbers if empty
  std::string text;     // what the report shows; derived from the numbers if empty
};

// The run's own outcome as a test case ("run completed"): it fails with the run's status and
// reason, so a CI report of a run that failed is never green for want of failed checks.
CheckOutcome run_status_outcome(const std::string& status, const std::string& reason);

// A single run's JUnit cases, as `rpbc simulate --junit` writes them (and a sweep for each of
// its points): the checks, then run_status_outcome.
std::vector<CheckOutcome> run_cases(std::vector<CheckOutcome> checks, const std::string& status,
                                    const std::string& reason);

// The comparison a check made, for consoles and reasons: "2500.0004 <= 2500" in the shortest
// round-trip form of both numbers (never rounded to equal), or "no value (required <= 5)".
std::string check_comparison(const CheckOutcome& c);

// A complete document: <testsuites> holding one <testsuite name=suite_name>.
std::string junit_xml(const std::string& suite_name, const std::vector<CheckOutcome>& checks,
                      double wall_time_s);

// One <testsuite> of a document with several (a sweep: one per point).
struct JUnitSuite {
  std::string name;
  std::vector<CheckOutcome> cases;
  double time_s = 0;
};
// A complete document: <testsuites name=name> holding the suites in order, its counts their sums.
std::string junit_xml_suites(const std::string& name, const std::vector<JUnitSuite>& suites,
                             double wall_time_s);

// XML-escapes &, <, >, " and ' (and, so attributes survive, tab and newlines); drops the
// control characters and the noncharacters U+FFFE, U+FFFF that XML 1.0 forbids; writes bytes
// that are not UTF-8 as U+FFFD, as the JSON reports do.
std::string xml_escape(const std::string& s);

}  // namespace rpbc::io
