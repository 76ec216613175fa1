#pragma once
// /controller/schedule → control::ImpedanceSchedule, with the checks the schema cannot make:
// phase names and boundaries agree, every joint and phase named exists, the blend fits in the
// shortest phase, the contact-event points touch the belt.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "contact/belt.hpp"
#include "control/impedance_schedule.hpp"
#include "model/chain.hpp"

namespace rpbc::spec {

// `controller` is the schema-valid /controller object; `constant[s]` is /controller/impedance
// of IC slot s where given. Returns nothing when the spec has no schedule.
std::optional<control::ImpedanceSchedule> build_schedule(
    const nlohmann::json& controller, double stride_period_s, const model::Model& model,
    const contact::Environment& environment, const std::vector<int>& impedance_joints,
    const std::vector<std::optional<control::TargetImpedance>>& constant, const std::string& file,
    bool inertia_required = true);

}  // namespace rpbc::spec
