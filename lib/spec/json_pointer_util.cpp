#include "spec/json_pointer_util.hpp"

namespace rpbc::spec {

std::string escape_pointer_token(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string pointer_append(const std::string& base, std::string_view key) {
  return base + "/" + escape_pointer_token(key);
}

std::string pointer_append(const std::string& base, std::size_t index) {
  return base + "/" + std::to_string(index);
}

bool pointer_within(const std::string& p, const std::string& q) {
  return p == q || p.rfind(q + "/", 0) == 0;
}

bool pointers_overlap(const std::string& p, const std::string& q) {
  return pointer_within(p, q) || pointer_within(q, p);
}

std::string pointer_from_tokens(const std::vector<std::string>& tokens) {
  std::string out;
  for (const auto& t : tokens) out = pointer_append(out, t);
  return out;
}

}  // namespace rpbc::spec
