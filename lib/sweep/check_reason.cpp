#include "sweep/check_reason.hpp"

#include <sstream>

#include "io/csv_cells.hpp"

namespace rpbc::sweep {

std::string failed_checks_reason(const std::vector<io::CheckOutcome>& outcomes) {
  std::ostringstream out;
  bool first = true;
  for (const auto& c : outcomes) {
    if (c.passed) continue;
    out << (first ? "" : "; ") << "check " << c.name << ": " << io::shortest_number(c.value) << ' '
        << c.comparison << ' ' << io::shortest_number(c.bound) << " failed";
    first = false;
  }
  return out.str();
}

}  // namespace rpbc::sweep
