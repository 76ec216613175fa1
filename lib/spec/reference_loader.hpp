#pragma once
// The /reference block: one channel per joint (a gait column fitted with a periodic Fourier
// series, a constant or a sinusoid), the hip's offset solved from a belt preload or the
// contact-consistent hip (model card "Reference gait").
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "contact/belt.hpp"
#include "model/chain.hpp"
#include "reference/trajectory.hpp"

namespace rpbc::spec {

// Warns of each field of a joint reference that its kind does not read (a column left behind
// by --set .../kind=constant): said, since switching kinds with --set is a legitimate use, but
// a field silently ignored is not. `raw`: the spec before its defaults are filled.
void warn_unused_reference_fields(const nlohmann::json& raw, std::vector<std::string>& warnings);

// The reference of a schema-valid /reference block (`ref`, defaults filled). The environment
// is needed for a hip offset solved from a preload, the contact-consistent hip and the
// warnings about the feet's contact with the belt. Appends its warnings (a foot that never
// touches, a contact-consistent fit that misses its depth).
reference::Reference build_reference(const nlohmann::json& ref, const model::Model& m,
                                     const contact::Environment& env, const std::string& file,
                                     const std::filesystem::path& base_dir,
                                     std::vector<std::string>& warnings);

}  // namespace rpbc::spec
