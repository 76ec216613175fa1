#include "spec/schema_walk.hpp"

#include <algorithm>
#include <optional>
#include <regex>

namespace rpbc::spec::detail {
namespace {

using json = nlohmann::json;

// Bounds $ref chains and allOf/oneOf nesting so a cyclic schema cannot loop forever.
constexpr int kMaxExpandDepth = 32;

std::optional<std::size_t> parse_index(const std::string& token) {
  if (token.empty() || token.size() > 18) return std::nullopt;
  for (char c : token) {
    if (c < '0' || c > '9') return std::nullopt;
  }
  return static_cast<std::size_t>(std::stoull(token));
}

bool value_allowed(const json& schema, const json& value) {
  if (auto it = schema.find("const"); it != schema.end() && *it != value) return false;
  if (auto it = schema.find("enum"); it != schema.end() && it->is_array() &&
                                     std::find(it->begin(), it->end(), value) == it->end()) {
    return false;
  }
  if (auto it = schema.find("type"); it != schema.end() && !type_matches(*it, value)) return false;
  return true;
}

void expand_into(const json& root, const json& node, const json& value, SchemaList& out,
                 int depth) {
  if (depth > kMaxExpandDepth) return;
  const json* s = resolve_ref(root, node);
  if (s == nullptr || !s->is_object()) return;  // boolean schemas carry no keywords to report
  out.push_back(s);
  if (auto it = s->find("allOf"); it != s->end() && it->is_array()) {
    for (const auto& member : *it) expand_into(root, member, value, out, depth + 1);
  }
  for (const char* keyword : {"anyOf", "oneOf"}) {
    auto it = s->find(keyword);
    if (it == s->end() || !it->is_array()) continue;
    SchemaList plausible;
    for (const auto& branch : *it) {
      const json* b = resolve_ref(root, branch);
      if (b != nullptr && b->is_object() && schema_plausible(root, *b, value)) {
        plausible.push_back(&branch);
      }
    }
    if (plausible.empty()) {
      for (const auto& branch : *it) plausible.push_back(&branch);
    }
    for (const json* branch : plausible) expand_into(root, *branch, value, out, depth + 1);
  }
}

}  // namespace

bool pattern_matches(const std::string& pattern, const std::string& text) {
  try {
    return std::regex_search(text, std::regex(pattern));
  } catch (const std::regex_error&) {
    return false;  // valijson rejects such schemas; nothing sensible to match here
  }
}

const json* resolve_ref(const json& root, const json& node) {
  const json* s = &node;
  for (int i = 0; i < kMaxExpandDepth; ++i) {
    if (!s->is_object()) return s;
    auto it = s->find("$ref");
    if (it == s->end()) return s;
    if (!it->is_string()) return nullptr;
    const auto& ref = it->get_ref<const std::string&>();
    if (ref.empty() || ref[0] != '#') return nullptr;  // remote references are not supported
    try {
      const json::json_pointer ptr(ref.substr(1));
      if (!root.contains(ptr)) return nullptr;
      s = &root.at(ptr);
    } catch (const json::exception&) {
      return nullptr;
    }
  }
  return nullptr;
}

bool type_matches(const json& type, const json& value) {
  if (type.is_array()) {
    return std::any_of(type.begin(), type.end(),
                       [&](const json& t) { return type_matches(t, value); });
  }
  if (!type.is_string()) return true;
  const auto& t = type.get_ref<const std::string&>();
  if (t == "object") return value.is_object();
  if (t == "array") return value.is_array();
  if (t == "string") return value.is_string();
  if (t == "boolean") return value.is_boolean();
  if (t == "null") return value.is_null();
  if (t == "number") return value.is_number();
  if (t == "integer") return value.is_number_integer();  // as valijson's strict types do
  return false;
}

bool schema_plausible(const json& root, const json& schema, const json& value) {
  if (!value_allowed(schema, value)) return false;
  if (!value.is_object()) return true;
  auto props = schema.find("properties");
  if (props == schema.end() || !props->is_object()) return true;
  for (const auto& [key, sub] : props->items()) {
    auto member = value.find(key);
    if (member == value.end()) continue;
    const json* s = resolve_ref(root, sub);
    // Only const/enum count as discriminators: a wrong type is an error in the right branch.
    if (s == nullptr || !s->is_object()) continue;
    if (auto c = s->find("const"); c != s->end() && *c != *member) return false;
    if (auto e = s->find("enum");
        e != s->end() && e->is_array() && std::find(e->begin(), e->end(), *member) == e->end()) {
      return false;
    }
  }
  return true;
}

SchemaList expand_schema(const json& root, const json& node, const json& value) {
  SchemaList out;
  expand_into(root, node, value, out, 0);
  return out;
}

const json* child_value(const json& parent, const std::string& token) {
  if (parent.is_object()) {
    auto it = parent.find(token);
    return it == parent.end() ? nullptr : &*it;
  }
  if (parent.is_array()) {
    const auto i = parse_index(token);
    return i && *i < parent.size() ? &parent[*i] : nullptr;
  }
  return nullptr;
}

SchemaList child_schemas(const json& root, const SchemaList& parents, const json& parent,
                         const std::string& token) {
  const json* value = child_value(parent, token);
  static const json kNull;
  const json& v = value != nullptr ? *value : kNull;
  SchemaList out;
  auto add = [&](const json& node) {
    for (const json* s : expand_schema(root, node, v)) {
      if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    }
  };
  for (const json* s : parents) {
    if (parent.is_object()) {
      bool matched = false;
      if (auto props = s->find("properties"); props != s->end() && props->contains(token)) {
        add(props->at(token));
        matched = true;
      }
      if (auto pats = s->find("patternProperties"); pats != s->end() && pats->is_object()) {
        for (const auto& [pattern, sub] : pats->items()) {
          if (pattern_matches(pattern, token)) {
            add(sub);
            matched = true;
          }
        }
      }
      if (auto extra = s->find("additionalProperties");
          !matched && extra != s->end() && extra->is_object()) {
        add(*extra);
      }
    } else if (parent.is_array()) {
      auto items = s->find("items");
      if (items == s->end()) continue;
      if (items->is_object()) {
        add(*items);
      } else if (items->is_array()) {
        const auto i = parse_index(token);
        if (i && *i < items->size()) {
          add((*items)[*i]);
        } else if (auto extra = s->find("additionalItems");
                   extra != s->end() && extra->is_object()) {
          add(*extra);
        }
      }
    }
  }
  return out;
}

}  // namespace rpbc::spec::detail
