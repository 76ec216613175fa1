#include "io/json_output.hpp"

#include <cmath>

namespace rpbc::io {

std::string dump_json(const nlohmann::json& j) {
  return j.dump(2) + "\n";
}

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace rpbc::io
