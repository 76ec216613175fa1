#include "sweep/sweep_grid.hpp"

#include "spec/error.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/overrides.hpp"

namespace rpbc::sweep {

SweepAxis parse_axis(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos)
    throw UserError("--vary", "", "\"" + text + "\" has no '='",
                    "write --vary /json/pointer=v1,v2,…, e.g. --vary /controller/K/knee=20,40");
  SweepAxis axis;
  axis.pointer = text.substr(0, eq);
  if (axis.pointer.empty() || axis.pointer[0] != '/')
    throw UserError("--vary", "", "\"" + axis.pointer + "\" is not a JSON pointer",
                    "a JSON pointer starts with '/', e.g. /controller/K/knee");
  try {
    (void)nlohmann::json::json_pointer(axis.pointer);
  } catch (const nlohmann::json::exception&) {
    throw UserError("--vary", axis.pointer, "invalid JSON pointer",
                    "'~' must be written ~0 and a '/' inside a key ~1");
  }
  const std::string list = text.substr(eq + 1);
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = list.find(',', start);
    axis.values.push_back(list.substr(start, comma - start));
    if (axis.values.back().empty())
      throw UserError(
          "--vary", axis.pointer,
          "value " + std::to_string(axis.values.size()) + " of \"" + list + "\" is empty",
          "separate the values by single commas, e.g. 20,40,80");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return axis;
}

std::vector<SweepAxis> parse_axes(const std::vector<std::string>& texts) {
  std::vector<SweepAxis> axes;
  for (const auto& t : texts) {
    SweepAxis a = parse_axis(t);
    for (const auto& b : axes) {
      if (b.pointer == a.pointer)
        throw UserError("--vary", a.pointer, "the pointer is varied twice",
                        "give all its values in one --vary");
      // One axis inside the other's block: at each point one of them would replace the other.
      if (spec::pointers_overlap(a.pointer, b.pointer)) {
        const bool a_inner = spec::pointer_within(a.pointer, b.pointer);
        throw UserError("--vary", a.pointer,
                        "the axis " + (a_inner ? a.pointer : b.pointer) + " lies inside the axis " +
                            (a_inner ? b.pointer : a.pointer) +
                            ": the block's values would replace it at every point",
                        "vary the block's fields as axes of their own");
      }
    }
    axes.push_back(std::move(a));
  }
  return axes;
}

long grid_size(const std::vector<SweepAxis>& axes) {
  long n = 1;
  for (const auto& a : axes) {
    n *= static_cast<long>(a.values.size());
    if (n > kMaxSweepPoints)
      throw UserError("--vary", "",
                      "the grid has more than " + std::to_string(kMaxSweepPoints) + " points",
                      "split the study into several sweeps");
  }
  return n;
}

std::vector<std::size_t> point_coordinates(const std::vector<SweepAxis>& axes, long index) {
  std::vector<std::size_t> c(axes.size());
  auto rest = static_cast<std::size_t>(index);
  for (std::size_t k = axes.size(); k-- > 0;) {
    c[k] = rest % axes[k].values.size();
    rest /= axes[k].values.size();
  }
  return c;
}

std::vector<std::string> point_assignments(const std::vector<SweepAxis>& axes, long index) {
  const auto c = point_coordinates(axes, index);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < axes.size(); ++k)
    out.push_back(axes[k].pointer + "=" + axes[k].values[c[k]]);
  return out;
}

nlohmann::json point_overrides_json(const std::vector<SweepAxis>& axes, long index) {
  const auto c = point_coordinates(axes, index);
  // An array of pairs keeps the axis order (a JSON object would sort the pointers).
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < axes.size(); ++k)
    out.push_back({{"pointer", axes[k].pointer},
                   {"value", spec::parse_override_value(axes[k].values[c[k]])}});
  return out;
}

nlohmann::json axes_json(const std::vector<SweepAxis>& axes) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& a : axes) {
    nlohmann::json values = nlohmann::json::array();
    for (const auto& v : a.values) values.push_back(spec::parse_override_value(v));
    out.push_back({{"pointer", a.pointer}, {"values", values}});
  }
  return out;
}

}  // namespace rpbc::sweep
