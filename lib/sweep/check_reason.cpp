#include "sweep/check_reason.hpp"

#include <sstream>

namespace rpbc::sweep {

std::string failed_checks_reason(const std::vector<io::CheckOutcome>& outcomes) {
  std::ostringstream out;
  bool first = true;
  for (const auto& c : outcomes) {
    if (c.passed) continue;
    out << (first ? "" : "; ") << "check " << c.name << ": " << io::check_comparison(c)
        << " failed";
    first = false;
  }
  return out.str();
}

}  // namespace rpbc::sweep
