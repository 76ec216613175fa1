#pragma once
// The one way rpbc writes JSON files, so every output has the same layout.
#include <nlohmann/json.hpp>
#include <string>

namespace rpbc::io {

// Pretty-printed with a 2-space indent and a trailing newline.
std::string dump_json(const nlohmann::json& j);

// On one line, without spaces, as hashed (resolved_spec_sha256) and streamed (JSONL events).
// Bytes that are not UTF-8 (a file name) become U+FFFD instead of an exception.
std::string compact_json(const nlohmann::json& j);

// JSON has no NaN or infinity: non-finite values become null, so readers see "no value"
// instead of a parse error.
nlohmann::json finite_or_null(double x);

}  // namespace rpbc::io
