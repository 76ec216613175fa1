#include "reference/gait_table.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <system_error>

#include "spec/error.hpp"

namespace rpbc::reference {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const auto comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

// Parses the whole field as a double (from_chars: locale-independent, no allocation).
bool parse_double(std::string_view s, double& out) {
  if (s.size() > 1 && s.front() == '+') s.remove_prefix(1);  // from_chars rejects a '+' sign
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

std::string line_ptr(std::size_t line) {
  return "line " + std::to_string(line);
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      const std::size_t next = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "\"" : ", \"") + n + "\"";
  return s;
}

}  // namespace

bool GaitTable::has_column(const std::string& name) const {
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

const std::vector<double>& GaitTable::column(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it != names_.end()) return columns_[static_cast<std::size_t>(it - names_.begin())];
  // Suggest names within a third of the length in edits (typos, case), closest first.
  std::vector<std::pair<std::size_t, std::string>> close;
  for (const auto& n : names_) {
    const std::size_t d = edit_distance(name, n);
    if (d <= std::max<std::size_t>(2, n.size() / 3)) close.emplace_back(d, n);
  }
  std::stable_sort(close.begin(), close.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> suggestions;
  for (const auto& c : close) suggestions.push_back(c.second);
  std::string hint = suggestions.empty() ? "" : "did you mean " + quoted_list(suggestions) + "? ";
  hint += "available columns: " + quoted_list(names_);
  throw UserError(file_, "column " + name, "no column named \"" + name + "\"", hint);
}

GaitTable load_gait_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw UserError(file, "",
                    std::filesystem::exists(path, ec) ? "not a regular file" : "no such file",
                    "give the path of a CSV file with a header row and one stride of samples");
  }
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxGaitCsvBytes)
    throw UserError(file, "",
                    "the file has " + std::to_string(bytes) + " bytes, more than the limit of " +
                        std::to_string(kMaxGaitCsvBytes),
                    "a gait CSV holds one stride: a few hundred rows");
  errno = 0;
  std::ifstream in(path);
  if (!in) {
    const int err = errno;  // set by the open (libstdc++), not promised by the standard
    throw UserError(file, "",
                    err ? "cannot open file: " + std::generic_category().message(err)
                        : std::string("cannot open file for reading"));
  }
  return parse_gait_csv(in, file);
}

GaitTable parse_gait_csv(std::istream& in, const std::string& label) {
  GaitTable t;
  t.file_ = label;
  const std::string& file = t.file_;
  std::string raw;
  std::size_t line_no = 0;
  std::size_t header_line = 0;
  bool any_content = false;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string_view line = raw;
    if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // UTF-8 BOM
    line = trim(line);
    if (line.empty()) continue;
    any_content = true;
    if (line.front() == '#') continue;
    const auto fields = split_fields(line);

    if (header_line == 0) {
      header_line = line_no;
      bool all_numeric = true;
      for (const auto f : fields) {
        double v;
        all_numeric = all_numeric && parse_double(f, v);
      }
      if (all_numeric) {
        throw UserError(file, line_ptr(line_no),
                        "no header row: the first line that is not a comment is numeric",
                        "add a header such as phase,hip_height_m,thigh_deg,knee_deg,ankle_deg");
      }
      for (std::size_t j = 0; j < fields.size(); ++j) {
        const std::string name(fields[j]);
        if (name.empty()) {
          throw UserError(file, line_ptr(line_no),
                          "empty column name in header field " + std::to_string(j + 1));
        }
        if (t.has_column(name)) {
          throw UserError(file, line_ptr(line_no), "duplicate column name \"" + name + "\"",
                          "every column needs a distinct name");
        }
        t.names_.push_back(name);
      }
      t.columns_.resize(t.names_.size());
      continue;
    }

    if (fields.size() != t.names_.size()) {
      throw UserError(file, line_ptr(line_no),
                      "expected " + std::to_string(t.names_.size()) +
                          " fields (as in the header), found " + std::to_string(fields.size()));
    }
    if (t.columns_[0].size() >= kMaxGaitRows) {
      throw UserError(file, line_ptr(line_no),
                      "more than " + std::to_string(kMaxGaitRows) + " data rows",
                      "resample the stride to fewer points");
    }
    for (std::size_t j = 0; j < fields.size(); ++j) {
      double v;
      const std::string where = line_ptr(line_no) + ", column " + t.names_[j];
      if (!parse_double(fields[j], v)) {
        throw UserError(file, where, "not a number: \"" + std::string(fields[j]) + "\"");
      }
      if (!std::isfinite(v)) {
        throw UserError(file, where, "not a finite number: \"" + std::string(fields[j]) + "\"");
      }
      // Degrees, metres or seconds of one stride: a larger value is a mistake, and its Fourier
      // fit would drive the loop to a non-finite state rather than say so.
      static_assert(kMaxGaitValue == 1e6, "the message below says ±1e6");
      if (std::abs(v) > kMaxGaitValue) {
        throw UserError(file, where, std::string(fields[j]) + " is outside ±1e6",
                        "gait columns are in degrees, metres and seconds");
      }
      // Phase (or time) checks here, while the line number is at hand.
      const bool is_phase = t.names_[j] == "phase";
      const bool is_time = t.names_[j] == "time_s";
      auto& col = t.columns_[j];
      if (is_phase && !(v >= 0.0 && v < 1.0)) {
        throw UserError(file, where, "phase " + std::string(fields[j]) + " is outside [0, 1)",
                        "phase is the fraction of the stride; the next stride's 1.0 is not a row");
      }
      if ((is_phase || is_time) && !col.empty() && !(v > col.back())) {
        throw UserError(file, where,
                        std::string(fields[j]) + " does not increase from the previous row's " +
                            std::to_string(col.back()),
                        "rows must be in strictly increasing " + t.names_[j]);
      }
      col.push_back(v);
    }
  }
  if (!any_content)
    throw UserError(file, line_ptr(1), "empty file", "expected a header row and data rows");
  if (header_line == 0) {
    throw UserError(file, line_ptr(line_no), "no header row: the file holds only comments",
                    "add a header such as phase,hip_height_m,thigh_deg,knee_deg,ankle_deg");
  }
  const std::size_t n = t.columns_[0].size();
  if (n < kMinGaitRows) {
    throw UserError(file, line_ptr(line_no),
                    "only " + std::to_string(n) + " data rows; at least " +
                        std::to_string(kMinGaitRows) + " are needed",
                    "give more samples of the stride");
  }

  const bool has_phase = t.has_column("phase");
  const bool has_time = t.has_column("time_s");
  if (has_time) {
    const auto& time = t.column("time_s");
    const double span = time.back() - time.front();
    t.recorded_period_s_ = span + span / static_cast<double>(n - 1);
  }
  if (has_phase) {
    t.phase_ = t.column("phase");
  } else if (has_time) {
    const auto& time = t.column("time_s");
    t.phase_.reserve(n);
    for (double ti : time) t.phase_.push_back((ti - time.front()) / *t.recorded_period_s_);
    t.phase_from_time_ = true;
    t.names_.push_back("phase");
    t.columns_.push_back(t.phase_);
  } else {
    throw UserError(file, line_ptr(header_line), "no \"phase\" or \"time_s\" column",
                    "columns found: " + quoted_list(t.names_));
  }
  return t;
}

}  // namespace rpbc::reference
