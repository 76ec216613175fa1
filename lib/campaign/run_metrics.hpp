#pragma once
// The metrics of one run, as a campaign records them: every numeric leaf of the run's
// summary.json (the same document `rpbc simulate` writes), named by its JSON pointer, minus
// the leaves that echo the configuration (plant, ρ, ε, the target impedance, counts).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/experiment.hpp"

namespace rpbc::campaign {

// The pointers, in a fixed order (the summary's key order), for runs of `experiment`.
std::vector<std::string> metric_pointers(const sim::Experiment& experiment);

// The value at each pointer; a null (non-finite) or missing value becomes NaN.
void metric_values(const nlohmann::json& summary, const std::vector<std::string>& pointers,
                   std::vector<double>& values);

}  // namespace rpbc::campaign
