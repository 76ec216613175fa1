#pragma once
// SHA-256 digests (OpenSSL) for the run manifest: they pin exactly which inputs and outputs
// a result came from.
#include <filesystem>
#include <string>
#include <string_view>

namespace rpbc::io {

// Lower-case hex, 64 characters.
std::string sha256_hex(std::string_view data);

// Streams the file; throws rpbc::UserError naming it if it cannot be read.
std::string sha256_file_hex(const std::filesystem::path& path);

}  // namespace rpbc::io
