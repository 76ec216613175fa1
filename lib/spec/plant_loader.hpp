#pragma once
// The /plant block: the true parameters Θ of the simulated robot, the controller's nominal Θ₀
// (kind nominal), Θ₀ perturbed in a random direction with ‖Θ − Θ₀‖ = p‖Θ₀‖ from a seed, as the
// paper's Section IV does (kind perturbed), or given base parameters (kind explicit). Every
// plant is physically consistent or refused.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/types.hpp"
#include "sim/experiment.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::spec {

// Warns of each field of /plant that its kind does not read (base_parameters left beside kind
// perturbed, a seed beside kind explicit). `raw`: the spec before its defaults are filled.
void warn_unused_plant_fields(const nlohmann::json& raw, std::vector<std::string>& warnings);

// Sets e.plant (Θ and the standard parameters π) from the schema-valid /plant block `plant`
// and returns what the reports say of it (kind, seed, redraws, attained ‖Θ − Θ₀‖/‖Θ₀‖); reads
// e.model and e.params. theta0, pi0: the nominal base and standard parameters.
PlantInfo build_plant(const nlohmann::json& plant, const std::string& file,
                      const ParamVector& theta0, const ParamVector& pi0, sim::Experiment& e);

}  // namespace rpbc::spec
