#pragma once
// The failed checks of a point as the `reason` cell of sweep.csv.
#include <string>
#include <vector>

#include "io/junit.hpp"

namespace rpbc::sweep {

// "" when every check passed, else e.g. "check tracking: 0.02 <= 0.01 failed; …".
std::string failed_checks_reason(const std::vector<io::CheckOutcome>& outcomes);

}  // namespace rpbc::sweep
