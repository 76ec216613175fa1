#include "campaign/samples_file.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "io/csv_cells.hpp"

namespace rpbc::campaign {

namespace {

constexpr std::size_t kFixed = std::size(kSampleFixedColumns);
constexpr const char* kFactorPrefix = "perturbation/";

template <class Int>
void append_integer(std::string& out, Int x) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

bool parse_double(const std::string& s, double& x) {
  if (s.empty()) {
    x = NAN;
    return true;
  }
  if (s == "inf" || s == "-inf") {
    x = s[0] == '-' ? -INFINITY : INFINITY;
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

template <class Int>
bool parse_integer(const std::string& s, Int& x) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

std::vector<std::string> SamplesLayout::header() const {
  std::vector<std::string> h(std::begin(kSampleFixedColumns), std::end(kSampleFixedColumns));
  for (const auto& f : factors) h.push_back(kFactorPrefix + f);
  for (const auto& m : metrics) h.push_back(m.substr(1));  // the pointer without its leading /
  return h;
}

std::string SamplesLayout::header_line() const {
  std::string out;
  const auto h = header();
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (i > 0) out += ',';
    io::append_text_cell(out, h[i]);
  }
  return out + '\n';
}

std::string format_sample_row(const SampleRecord& r) {
  std::string out;
  out.reserve(32 * (kFixed + r.factors.size() + r.metrics.size()));
  append_integer(out, r.index);
  out += ',';
  append_integer(out, r.seed);
  out += ',';
  io::append_text_cell(out, r.status);
  out += ',';
  io::append_text_cell(out, r.failure);
  out += ',';
  io::append_text_cell(out, r.reason);
  out += ',';
  append_integer(out, r.redraws);
  out += ',';
  io::append_number_cell(out, r.plant_relative_norm);
  out += ',';
  // A plant that was never drawn (non_physical_plant) has no distance to compare with ρ.
  if (!std::isnan(r.plant_relative_norm)) out += r.within_rho ? '1' : '0';
  for (double x : r.factors) {
    out += ',';
    io::append_number_cell(out, x);
  }
  for (double x : r.metrics) {
    out += ',';
    io::append_number_cell(out, x);
  }
  return out + '\n';
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::string parse_sample_row(std::string_view line, const SamplesLayout& layout, SampleRecord& r) {
  const auto f = split_csv_line(line);
  const std::size_t expected = kFixed + layout.factors.size() + layout.metrics.size();
  if (f.size() != expected)
    return "has " + std::to_string(f.size()) + " fields, expected " + std::to_string(expected);
  if (!parse_integer(f[0], r.index) || !parse_integer(f[1], r.seed))
    return "index or seed is not an integer";
  r.status = f[2];
  r.failure = f[3];
  r.reason = f[4];
  if (r.status != "ok" && r.status != "failed") return "unknown status \"" + r.status + "\"";
  if (!parse_integer(f[5], r.redraws)) return "redraws is not an integer";
  if (!parse_double(f[6], r.plant_relative_norm)) return "plant_relative_norm is not a number";
  // Without a distance within_rho is empty; earlier versions wrote 0 there, which reads the
  // same, so their shards still merge.
  if (std::isnan(r.plant_relative_norm) ? !f[7].empty() && f[7] != "0" : f[7] != "0" && f[7] != "1")
    return "within_rho is not 0 or 1, or, without a plant_relative_norm, empty";
  r.within_rho = f[7] == "1";
  r.factors.resize(layout.factors.size());
  r.metrics.resize(layout.metrics.size());
  std::size_t k = kFixed;
  for (auto& x : r.factors)
    if (!parse_double(f[k++], x)) return "column " + std::to_string(k) + " is not a number";
  for (auto& x : r.metrics)
    if (!parse_double(f[k++], x)) return "column " + std::to_string(k) + " is not a number";
  r.cancelled = false;
  return "";
}

SamplesLayout parse_samples_header(std::string_view line) {
  const auto h = split_csv_line(line);
  if (h.size() < kFixed) throw std::runtime_error("too few columns for a samples.csv header");
  for (std::size_t i = 0; i < kFixed; ++i)
    if (h[i] != kSampleFixedColumns[i])
      throw std::runtime_error("column " + std::to_string(i + 1) + " is \"" + h[i] +
                               "\", expected \"" + kSampleFixedColumns[i] + "\"");
  SamplesLayout layout;
  const std::string prefix = kFactorPrefix;
  for (std::size_t i = kFixed; i < h.size(); ++i) {
    if (h[i].rfind(prefix, 0) == 0)
      layout.factors.push_back(h[i].substr(prefix.size()));
    else
      layout.metrics.push_back("/" + h[i]);
  }
  return layout;
}

}  // namespace rpbc::campaign
