#pragma once
// Internal to lib/spec: explains why a value violates the subschemas that apply to it, in the
// words rpbc users see ("unknown key", "expected number, got string", ...).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "spec/schema_walk.hpp"

namespace rpbc::spec::detail {

struct Violation {
  std::string pointer;  // the offending value (for an unknown key: the key's own pointer)
  std::string message;
  std::string hint;
};

// Checks value, found at pointer, against the non-recursive keywords of schemas: type, const,
// enum, additionalProperties false, required, numeric bounds, item counts, string length and
// pattern. Returns the first violation, or nullopt if these keywords are all satisfied.
std::optional<Violation> check_node(const SchemaList& schemas, const nlohmann::json& value,
                                    const std::string& pointer);

}  // namespace rpbc::spec::detail
