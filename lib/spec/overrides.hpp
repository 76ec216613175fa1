#pragma once
// Command-line overrides: `--set /json/pointer=value` changes one value of a loaded document
// before validation, so a parameter sweep or a quick experiment needs no edited copy of a file.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "spec/error.hpp"

namespace rpbc::spec {

// Applies each "pointer=value" in order. The value is parsed as JSON when it parses (numbers,
// true/false/null, arrays, objects, quoted strings) and is otherwise taken as a plain string.
// Missing objects on the pointer's path are created below an existing object (schema
// validation afterwards rejects unknown keys), a new key in an existing object is allowed, an
// array index must exist or be its size, and "-" appends.
// Errors are UserError(file_label, pointer, ...); the CLI passes "--set" as file_label.
void apply_overrides(nlohmann::json& doc, const std::vector<std::string>& assignments,
                     const std::string& file_label);

// An error about a value that one of `assignments` wrote is that override's, not the file's:
// `e` with a hint naming the last assignment at, above or inside its pointer (`e` itself if
// none, or if the error is about the whole document).
UserError with_override_hint(const UserError& e, const std::vector<std::string>& assignments,
                             const std::string& option = "--set");

// The value of one assignment as apply_overrides reads it (shared with `rpbc sweep --vary`):
// JSON, or a bare word as a string. Throws UserError (no file, no pointer) for text meant as
// JSON that is not (1e400, 05, [1,) and for invalid UTF-8.
nlohmann::json parse_override_value(const std::string& text);

}  // namespace rpbc::spec
