#pragma once
// A table of gait samples over one stride, read from a CSV file. The rows are samples of a
// periodic signal at increasing phase in [0, 1); the last row is not a copy of the first.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

namespace rpbc::reference {

inline constexpr std::size_t kMinGaitRows = 8;
inline constexpr std::size_t kMaxGaitRows = 100000;
// The largest magnitude of any value in a gait table (degrees, metres, seconds).
inline constexpr double kMaxGaitValue = 1e6;

class GaitTable {
 public:
  const std::string& file() const { return file_; }
  std::size_t rows() const { return phase_.size(); }

  // Column names in file order; "phase" is appended when it was derived from "time_s".
  const std::vector<std::string>& column_names() const { return names_; }
  bool has_column(const std::string& name) const;
  // Throws UserError naming the closest columns when `name` is unknown.
  const std::vector<double>& column(const std::string& name) const;

  // Stride phase of each row, strictly increasing in [0, 1).
  const std::vector<double>& phase() const { return phase_; }
  bool phase_from_time() const { return phase_from_time_; }
  // Recorded stride period when a "time_s" column exists: (last - first time) + mean spacing,
  // i.e. the time at which the next stride's first sample would come. Empty otherwise.
  std::optional<double> recorded_period_s() const { return recorded_period_s_; }

 private:
  friend GaitTable parse_gait_csv(std::istream& in, const std::string& label);
  std::string file_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;  // parallel to names_
  std::vector<double> phase_;
  bool phase_from_time_ = false;
  std::optional<double> recorded_period_s_;
};

// Reads a CSV: lines starting with '#' (after optional blanks) and blank lines are skipped; the
// first other line is the header (unique, non-empty names); every further line is a row of
// finite numbers with one field per column. A "phase" column, strictly increasing in [0, 1),
// is required; without one, a "time_s" column is used instead: phase = (t - t_first) / P with
// the assumed period P = (t_last - t_first) + mean spacing (for data starting at t = 0 this is
// last time + mean spacing), so the samples are taken as one evenly closed stride.
// Between kMinGaitRows and kMaxGaitRows rows. Errors are UserErrors with pointer "line N[,
// column NAME]".
GaitTable load_gait_csv(const std::filesystem::path& path);
// The same from a stream (label names it in errors); load_gait_csv adds the file checks and
// the size limit.
GaitTable parse_gait_csv(std::istream& in, const std::string& label);

inline constexpr std::uintmax_t kMaxGaitCsvBytes = 16u * 1024 * 1024;

}  // namespace rpbc::reference
