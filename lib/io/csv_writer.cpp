#include "io/csv_writer.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace rpbc::io {

namespace {

// Longest shortest-round-trip double, e.g. "-2.2250738585072014e-308", plus a separator.
constexpr std::size_t kMaxNumberChars = 32;

// RFC 4180 quoting, needed only if a column name contains a separator, quote or newline.
void write_field(std::ostream& out, const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) {
    out << s;
    return;
  }
  out << '"';
  for (char c : s) {
    if (c == '"') out << '"';
    out << c;
  }
  out << '"';
}

}  // namespace

CsvWriter::CsvWriter(std::ostream& out, std::vector<std::string> header)
    : out_(out), header_(std::move(header)) {
  if (header_.empty()) throw std::logic_error("CsvWriter: empty header");
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (i > 0) out_ << ',';
    write_field(out_, header_[i]);
  }
  out_ << '\n';
  line_.resize(header_.size() * kMaxNumberChars);
}

void CsvWriter::row(const double* values, std::size_t n) {
  if (n != header_.size()) {
    throw std::logic_error("CsvWriter: row has " + std::to_string(n) +
                           " values but the header has " + std::to_string(header_.size()) +
                           " columns");
  }
  char* p = line_.data();
  char* const end = line_.data() + line_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(values[i])) {
      // to_chars would write "-nan" for a negative NaN; the sign of a NaN carries nothing.
      *p++ = 'n', *p++ = 'a', *p++ = 'n';
    } else {
      const auto [next, ec] = std::to_chars(p, end, values[i]);
      if (ec != std::errc()) throw std::logic_error("CsvWriter: number buffer too small");
      p = next;
    }
    *p++ = i + 1 < n ? ',' : '\n';
  }
  out_.write(line_.data(), p - line_.data());
}

}  // namespace rpbc::io
