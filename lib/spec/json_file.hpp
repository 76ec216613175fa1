#pragma once
// Strict JSON input for every rpbc file. nlohmann's defaults are too lenient for configuration
// files: a duplicated key silently keeps the last value, so we reject it, and we cap file size
// and nesting depth so that a wrong path (a log, a binary) fails fast with a clear message.
// Every failure is a rpbc::UserError naming the file (and the JSON pointer when there is one).
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace rpbc::spec {

inline constexpr std::size_t kDefaultMaxJsonBytes = std::size_t{16} * 1024 * 1024;
inline constexpr int kMaxJsonDepth = 64;  // containers nested deeper than this are rejected

// Reads and parses a file; the top level must be an object. The error label is path.string().
nlohmann::json load_json_file(const std::filesystem::path& path,
                              std::size_t max_bytes = kDefaultMaxJsonBytes);

// Parses text with the same rules; file_label names the source in error messages.
nlohmann::json parse_json_text(std::string_view text, const std::string& file_label);

// The JSON pointer (within text) of the first key repeated in one of its objects, or "" when
// there is none (or text is not JSON): a --set value obeys the files' rule.
std::string first_duplicate_key(std::string_view text);

}  // namespace rpbc::spec
