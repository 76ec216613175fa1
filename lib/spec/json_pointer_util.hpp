#pragma once
// Building RFC 6901 JSON pointers for error messages: every UserError names the offending value
// by its pointer, so keys containing '~' or '/' must be escaped the same way everywhere.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace rpbc::spec {

// Escapes one reference token: '~' -> "~0", '/' -> "~1".
std::string escape_pointer_token(std::string_view token);

// base + "/" + escaped token; base is a pointer ("" is the whole document).
std::string pointer_append(const std::string& base, std::string_view key);
std::string pointer_append(const std::string& base, std::size_t index);

// Whether pointer p is q or lies inside it ("/a/b" is within "/a", "/ab" is not).
bool pointer_within(const std::string& p, const std::string& q);

// Whether one of p and q lies within the other: a value written at one touches the other.
bool pointers_overlap(const std::string& p, const std::string& q);

// Joins unescaped tokens into a pointer; no tokens gives "".
std::string pointer_from_tokens(const std::vector<std::string>& tokens);

}  // namespace rpbc::spec
