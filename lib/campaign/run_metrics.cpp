#include "campaign/run_metrics.hpp"

#include <cmath>

#include "io/run_report.hpp"

namespace rpbc::campaign {

namespace {

// Configuration echoes and bookkeeping: the same in every sample, or not a metric.
bool excluded(const std::string& pointer) {
  static const char* prefixes[] = {"/plant/",  "/robust/rho", "/robust/epsilon",
                                   "/samples", "/checks",     "/warnings"};
  for (const char* p : prefixes)
    if (pointer.rfind(p, 0) == 0) return true;
  return pointer.find("/target/") != std::string::npos ||
         (pointer.rfind("/impedance/", 0) == 0 && pointer.ends_with("/samples"));
}

std::string escape(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

void walk(const nlohmann::json& node, const std::string& pointer, std::vector<std::string>& out) {
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it)
      walk(it.value(), pointer + "/" + escape(it.key()), out);
  } else if (node.is_number() && !node.is_boolean() && !excluded(pointer)) {
    out.push_back(pointer);
  }
}

}  // namespace

std::vector<std::string> metric_pointers(const sim::Experiment& experiment) {
  const nlohmann::json summary =
      io::summary_json(experiment, spec::PlantInfo{}, io::skeleton_result(experiment));
  std::vector<std::string> out;
  walk(summary, "", out);
  return out;
}

void metric_values(const nlohmann::json& summary, const std::vector<std::string>& pointers,
                   std::vector<double>& values) {
  values.resize(pointers.size());
  for (std::size_t i = 0; i < pointers.size(); ++i) {
    const nlohmann::json::json_pointer ptr(pointers[i]);
    values[i] = NAN;
    if (summary.contains(ptr)) {
      const auto& v = summary.at(ptr);
      if (v.is_number()) values[i] = v.get<double>();
    }
  }
}

}  // namespace rpbc::campaign
