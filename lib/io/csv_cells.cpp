#include "io/csv_cells.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace rpbc::io {

std::string shortest_number(double x) {
  if (std::isnan(x)) return "nan";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  if (ec != std::errc()) throw std::logic_error("shortest_number: buffer too small");
  return std::string(buf, end);
}

void append_number_cell(std::string& out, double x) {
  if (!std::isnan(x)) out += shortest_number(x);
}

std::string number_cell(double x) {
  return std::isnan(x) ? std::string() : shortest_number(x);
}

std::string text_cell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

}  // namespace rpbc::io
