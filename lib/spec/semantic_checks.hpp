#pragma once
// Checks a JSON Schema cannot express (a joint's parent must name an existing body, a
// reference trajectory must fit the joint limits, ...). Each module registers its checks by
// schema name and `rpbc validate` / load_spec_with_overrides run them after schema validation,
// so a document that passes `validate` is one every command can load.
//
// Registration is explicit (called from app/main.cpp before parsing the command line), not
// through static initializers, which the linker may drop from a static library.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace rpbc::spec {

// A check receives a schema-valid document and throws rpbc::UserError on the first problem.
using SemanticCheck =
    std::function<void(const nlohmann::json& doc, const std::filesystem::path& file)>;

// Adds a check for documents of the given schema ("model", "spec"); checks run in order.
void register_semantic_check(const std::string& schema_name, SemanticCheck check);

// Runs the checks registered for schema_name (none registered: nothing to do).
void check_semantics(const std::string& schema_name, const nlohmann::json& doc,
                     const std::filesystem::path& file);

}  // namespace rpbc::spec
