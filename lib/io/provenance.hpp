#pragma once
// What built the binary that produced a result. Only deterministic fields live here, so that
// re-running the same build on the same inputs gives byte-identical outputs; the wall-clock
// time goes separately into the manifest's non-deterministic part.
#include <nlohmann/json.hpp>
#include <string>

namespace rpbc::io {

// {"rpbc_version", "git_commit", "compiler", "build_type"}.
nlohmann::json provenance();

// Current UTC time as ISO 8601, e.g. "2024-05-01T12:34:56Z".
std::string utc_timestamp_now();

}  // namespace rpbc::io
