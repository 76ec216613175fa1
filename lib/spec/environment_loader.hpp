#pragma once
// The /environment block: the compliant belt of the model card (paper Eqs. 14-15) and the
// contact points it acts on (all of the model's when the spec has no contact_points; an empty
// list: none), or no contact.
#include <nlohmann/json.hpp>
#include <string>

#include "contact/belt.hpp"
#include "model/chain.hpp"

namespace rpbc::spec {

// The environment of a schema-valid /environment block (`env`, defaults filled).
contact::Environment build_environment(const nlohmann::json& env, const model::Model& m,
                                       const std::string& file);

}  // namespace rpbc::spec
