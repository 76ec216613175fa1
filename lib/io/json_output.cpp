#include "io/json_output.hpp"

#include <cmath>

namespace rpbc::io {

std::string dump_json(const nlohmann::json& j) {
  // A file name is bytes, not always UTF-8: such a byte is written as U+FFFD, not an abort.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string compact_json(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace rpbc::io
