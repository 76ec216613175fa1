#pragma once
// Internal to lib/spec: finds the subschemas that apply to a value at a location in a document.
// valijson reports where validation failed but not against which subschema, so error messages
// and default filling re-walk the schema themselves. Only the draft 7 features rpbc schemas use
// are followed: local $ref, properties, patternProperties, additionalProperties, items,
// additionalItems, allOf, anyOf and oneOf.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rpbc::spec::detail {

using SchemaList = std::vector<const nlohmann::json*>;

// Follows "$ref": "#/..." chains inside root; returns nullptr for unresolvable references.
const nlohmann::json* resolve_ref(const nlohmann::json& root, const nlohmann::json& node);

// Whether a schema "type" (string or array of strings) admits the value.
bool type_matches(const nlohmann::json& type, const nlohmann::json& value);

// Whether a (resolved) schema could be the one meant for value: its type, const and enum fit,
// and so do the const/enum of its properties ("discriminator" keys such as "type": "pid").
bool schema_plausible(const nlohmann::json& root, const nlohmann::json& schema,
                      const nlohmann::json& value);

// The resolved object schemas that apply to value under node: node itself, its allOf members,
// and the plausible branches of anyOf/oneOf (all branches if none is plausible).
SchemaList expand_schema(const nlohmann::json& root, const nlohmann::json& node,
                         const nlohmann::json& value);

// The subschemas (expanded) for the member `token` of container value `parent` under `parents`.
SchemaList child_schemas(const nlohmann::json& root, const SchemaList& parents,
                         const nlohmann::json& parent, const std::string& token);

// The member of a container by reference token (object key or array index); nullptr if absent.
const nlohmann::json* child_value(const nlohmann::json& parent, const std::string& token);

// ECMAScript regex search as valijson does; an invalid pattern matches nothing.
bool pattern_matches(const std::string& pattern, const std::string& text);

}  // namespace rpbc::spec::detail
