#pragma once
// Model files (schemas/model.schema.json) → an immutable Model, with the semantic checks a
// schema cannot express. Every mistake is a UserError naming the file and the JSON pointer.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "model/chain.hpp"

namespace rpbc::model {

// Loads, validates against the schema, fills defaults and builds. An experiment spec given
// instead is a WrongFileKind (spec/error.hpp), so a caller that named the file can say where.
Model load_model_file(const std::filesystem::path& path);

// Builds from a document that already passed schema validation (defaults are filled here).
Model build_model(const nlohmann::json& doc, const std::string& file_label);

// The semantic checks alone, for `rpbc validate`.
void check_model_semantics(const nlohmann::json& doc, const std::filesystem::path& file);

}  // namespace rpbc::model
