#pragma once
// samples.csv: the header is the layout (fixed columns, then one column per perturbation
// factor, then one per metric); each row is a SampleRecord. Numbers are written in the
// shortest form that parses back to the same double, so a row read back is bit-identical to
// the record written; a missing value is an empty cell.
#include <string>
#include <string_view>
#include <vector>

#include "campaign/sample_record.hpp"

namespace rpbc::campaign {

struct SamplesLayout {
  std::vector<std::string> factors;  // factor names, e.g. "theta/thigh.Izz"
  std::vector<std::string> metrics;  // JSON pointers into a run's summary.json
  std::vector<std::string> header() const;
  std::string header_line() const;  // with its newline
};

inline constexpr const char* kSampleFixedColumns[] = {
    "index", "seed", "status", "failure", "reason", "redraws", "plant_relative_norm", "within_rho"};

std::string format_sample_row(const SampleRecord& record);  // with its newline

// Splits one CSV line (RFC 4180 quoting, no trailing newline) into fields.
std::vector<std::string> split_csv_line(std::string_view line);

// Parses a row written by format_sample_row; returns "" or what is wrong with it.
std::string parse_sample_row(std::string_view line, const SamplesLayout& layout,
                             SampleRecord& record);

// The layout from a header line (fixed columns, "perturbation/…", the rest metrics), or
// throws std::runtime_error when the fixed columns are not there.
SamplesLayout parse_samples_header(std::string_view line);

}  // namespace rpbc::campaign
