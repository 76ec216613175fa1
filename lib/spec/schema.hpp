#pragma once
// JSON Schema validation with human error messages. The schemas in schemas/*.schema.json are
// embedded in the library (see cmake/embed_schemas.cmake) and are the single description of
// every file format. valijson decides validity; we then turn the most specific failure into one
// rpbc::UserError with the file, the JSON pointer and a plain-English message and hint.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rpbc::spec {

// Schema file stem -> schema text, generated from schemas/*.schema.json at build time.
const std::map<std::string, std::string>& embedded_schemas();

// Names of the embedded schemas (file stems, e.g. "model", "spec"), sorted.
std::vector<std::string> schema_names();

// The parsed embedded schema; throws UserError naming the valid names if there is none.
const nlohmann::json& schema_json(const std::string& name);

// Throws UserError(file_label, pointer, message, hint) for the first (deepest) violation.
void validate_against_schema(const nlohmann::json& doc, const std::string& schema_name,
                             const std::string& file_label);
void validate_against_schema_json(const nlohmann::json& doc, const nlohmann::json& schema,
                                  const std::string& file_label);

// Candidates within a small edit distance of word (case-insensitive), closest first.
std::vector<std::string> suggest_closest(const std::string& word,
                                         const std::vector<std::string>& candidates);

// Fills absent optional properties of present objects with the schema's "default" values,
// recursively (following $ref, allOf, and the one oneOf/anyOf branch that fits the value).
void apply_schema_defaults(nlohmann::json& doc, const std::string& schema_name);
void apply_schema_defaults_json(nlohmann::json& doc, const nlohmann::json& schema);

// The document kind from its format-version key: "rpbc_model" -> "model", "rpbc_spec" ->
// "spec". Throws UserError (with a hint naming the keys) when neither or both are present.
std::string detect_document_kind(const nlohmann::json& doc, const std::string& file_label);

}  // namespace rpbc::spec
