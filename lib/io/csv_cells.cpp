#include "io/csv_cells.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace rpbc::io {

namespace {
// x's shortest round-trip text into buf; returns its end. NaN is "nan", never "-nan".
char* write_shortest(char (&buf)[32], double x) {
  if (std::isnan(x)) {
    buf[0] = 'n', buf[1] = 'a', buf[2] = 'n';
    return buf + 3;
  }
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  if (ec != std::errc()) throw std::logic_error("shortest_number: buffer too small");
  return end;
}
}  // namespace

std::string shortest_number(double x) {
  char buf[32];
  return std::string(buf, write_shortest(buf, x));
}

void append_number_cell(std::string& out, double x) {
  if (std::isnan(x)) return;
  char buf[32];
  out.append(buf, write_shortest(buf, x));
}

std::string number_cell(double x) {
  std::string out;
  append_number_cell(out, x);
  return out;
}

void append_text_cell(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  out += '"';
}

std::string text_cell(std::string_view s) {
  std::string out;
  append_text_cell(out, s);
  return out;
}

}  // namespace rpbc::io
