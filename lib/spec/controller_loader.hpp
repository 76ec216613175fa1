#pragma once
// The /controller block: the law and its MC/IC split, K and Λ, the target impedance with A
// (paper Eqs. 3-12), the robust term (ρ, ε, the switching or deadzone law), the force
// feed-through, the comparison laws' gains, torque limits, the digital controller and the
// impedance schedule. Every semantic mistake is a UserError with its JSON pointer.
#include <nlohmann/json.hpp>
#include <string>

#include "model/types.hpp"
#include "sim/experiment.hpp"

namespace rpbc::spec {

// Sets e.controller and e.digital from the schema-valid spec `doc` (defaults filled); reads
// e.model and e.environment (a schedule on contact events needs its points). theta0: the
// nominal base parameters Θ₀ of the controller's model (ρ relative to ‖Θ₀‖).
void build_controller(const nlohmann::json& doc, const std::string& file, const ParamVector& theta0,
                      sim::Experiment& e);

}  // namespace rpbc::spec
