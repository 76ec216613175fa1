#pragma once
// The grid of `rpbc sweep`: each `--vary /json/pointer=v1,v2,…` is one axis, the grid is the
// cartesian product of the axes in the order given (the first axis varies slowest), and a
// point is the list of `pointer=value` assignments that apply_overrides reads exactly as it
// reads `--set`, so a point is the spec `rpbc simulate --set …` would run.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rpbc::sweep {

struct SweepAxis {
  std::string pointer;              // e.g. /controller/K/knee
  std::vector<std::string> values;  // as typed; parsed by spec::parse_override_value
};

// Parses one `--vary` argument: POINTER=V1,V2,… (values split at every comma). Throws
// UserError("--vary", pointer, …) for a missing '=', a bad pointer or an empty value.
SweepAxis parse_axis(const std::string& text);

// Parses every `--vary` argument; a pointer given twice is a UserError.
std::vector<SweepAxis> parse_axes(const std::vector<std::string>& texts);

// Number of points (1 for no axes); a UserError when it exceeds kMaxSweepPoints.
// Every point's spec is loaded and held before any runs (about 40 KB each, 4 GB at the limit).
inline constexpr long kMaxSweepPoints = 100000;
long grid_size(const std::vector<SweepAxis>& axes);

// The value index on each axis of point `index` (mixed radix, last axis fastest).
std::vector<std::size_t> point_coordinates(const std::vector<SweepAxis>& axes, long index);

// Point `index` as assignments "pointer=value", one per axis in axis order.
std::vector<std::string> point_assignments(const std::vector<SweepAxis>& axes, long index);

// Point `index` as {pointer: parsed value} (for manifest.json), in axis order.
nlohmann::json point_overrides_json(const std::vector<SweepAxis>& axes, long index);

// The axes as [{"pointer", "values": [parsed values]}].
nlohmann::json axes_json(const std::vector<SweepAxis>& axes);

}  // namespace rpbc::sweep
