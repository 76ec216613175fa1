#pragma once
// CSV output of numeric time series. Numbers are written in the shortest form that parses back
// to the same double (std::to_chars), so files are byte-deterministic and lose nothing.
#include <cstddef>
#include <ostream>
#include <span>
#include <string>
#include <vector>

namespace rpbc::io {

class CsvWriter {
 public:
  // Writes the header line at once. Throws std::logic_error for an empty header.
  CsvWriter(std::ostream& out, std::vector<std::string> header);

  // One line of `n` values; NaN is written as `nan`, infinities as `inf`/`-inf`. Throws
  // std::logic_error if `n` differs from the header's column count (a bug, not a user error).
  void row(const double* values, std::size_t n);
  void row(std::span<const double> values) { row(values.data(), values.size()); }

  std::size_t columns() const { return header_.size(); }

 private:
  std::ostream& out_;
  std::vector<std::string> header_;
  std::vector<char> line_;  // reused for every row so rows do not allocate
};

}  // namespace rpbc::io
