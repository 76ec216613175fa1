#include "spec/schema_errors.hpp"

#include <algorithm>
#include <cctype>

#include "spec/json_pointer_util.hpp"
#include "spec/schema.hpp"

namespace rpbc::spec {
namespace {

using json = nlohmann::json;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Edit distance counting a swap of adjacent letters as one edit ("bfd" -> "bdf"), the most
// common typo (optimal string alignment distance).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace

std::vector<std::string> suggest_closest(const std::string& word,
                                         const std::vector<std::string>& candidates) {
  // Allow roughly one edit per three characters: "dampng" -> "damping", but not "b" -> "kp".
  const std::size_t limit = word.size() <= 3 ? 1 : (word.size() <= 6 ? 2 : 3);
  const std::string w = lower(word);
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(w, lower(c));
    if (d <= limit && c != word) scored.emplace_back(d, c);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (auto& [d, c] : scored) {
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(std::move(c));
  }
  return out;
}

namespace detail {
namespace {

std::string quoted_list(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += "\"" + items[i] + "\"";
  }
  return out;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const auto close = suggest_closest(word, candidates);
  if (close.empty()) return {};
  return "did you mean \"" + close.front() + "\"?";
}

std::string got_name(const json& value) {
  return value.is_number() ? "number" : value.type_name();
}

void add_unique(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

std::optional<Violation> check_type(const SchemaList& schemas, const json& value,
                                    const std::string& pointer) {
  std::vector<std::string> expected;
  bool constrained = false, ok = false;
  for (const json* s : schemas) {
    auto t = s->find("type");
    if (t == s->end()) continue;
    constrained = true;
    ok = ok || type_matches(*t, value);
    for (const auto& name : t->is_array() ? *t : json::array({*t})) {
      if (name.is_string()) add_unique(expected, name.get<std::string>());
    }
  }
  if (!constrained || ok) return std::nullopt;
  std::string got = got_name(value);
  if (value.is_number_float())
    got += " " + value.dump();  // e.g. "expected integer, got number 1.5"
  std::string list;
  for (std::size_t i = 0; i < expected.size(); ++i) list += (i > 0 ? " or " : "") + expected[i];
  return Violation{pointer, "expected " + list + ", got " + got, {}};
}

std::optional<Violation> check_allowed_values(const SchemaList& schemas, const json& value,
                                              const std::string& pointer) {
  std::vector<json> allowed;
  bool violated = false;
  for (const json* s : schemas) {
    if (!s->contains("const") && !s->contains("enum")) continue;
    std::vector<json> mine;
    if (auto c = s->find("const"); c != s->end()) mine.push_back(*c);
    if (auto e = s->find("enum"); e != s->end() && e->is_array())
      mine.insert(mine.end(), e->begin(), e->end());
    violated = violated || std::find(mine.begin(), mine.end(), value) == mine.end();
    for (auto& m : mine) {
      if (std::find(allowed.begin(), allowed.end(), m) == allowed.end()) allowed.push_back(m);
    }
  }
  if (!violated) return std::nullopt;
  std::string list;
  std::vector<std::string> strings;
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    list += (i > 0 ? ", " : "") + allowed[i].dump();
    if (allowed[i].is_string()) strings.push_back(allowed[i].get<std::string>());
  }
  const std::string hint = value.is_string() ? did_you_mean(value.get<std::string>(), strings) : "";
  if (allowed.size() == 1)
    return Violation{pointer, "expected " + list + ", got " + value.dump(), hint};
  return Violation{pointer, "value " + value.dump() + " is not one of " + list, hint};
}

std::optional<Violation> check_object(const SchemaList& schemas, const json& value,
                                      const std::string& pointer) {
  for (const json* s : schemas) {
    auto extra = s->find("additionalProperties");
    if (extra == s->end() || *extra != false) continue;
    // The keys this (sub)schema allows: suggesting a key of another oneOf branch would mislead.
    std::vector<std::string> allowed;
    const json* props = s->contains("properties") ? &s->at("properties") : nullptr;
    if (props != nullptr && props->is_object()) {
      for (const auto& [k, v] : props->items()) allowed.push_back(k);
    }
    const json* pats = s->contains("patternProperties") ? &s->at("patternProperties") : nullptr;
    for (const auto& [key, member] : value.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      bool by_pattern = false;
      if (pats != nullptr && pats->is_object()) {
        for (const auto& [pattern, sub] : pats->items()) {
          by_pattern = by_pattern || pattern_matches(pattern, key);
        }
      }
      if (by_pattern) continue;
      std::string hint = did_you_mean(key, allowed);
      if (hint.empty()) {
        hint = allowed.empty() ? "this object takes no keys"
                               : "allowed keys: " + quoted_list(allowed, ", ");
      }
      return Violation{pointer_append(pointer, key), "unknown key \"" + key + "\"", hint};
    }
  }
  for (const json* s : schemas) {
    auto req = s->find("required");
    if (req == s->end() || !req->is_array()) continue;
    for (const auto& name : *req) {
      if (name.is_string() && !value.contains(name.get<std::string>())) {
        return Violation{pointer, "missing required key " + name.dump(), {}};
      }
    }
  }
  return std::nullopt;
}

std::optional<Violation> check_number(const SchemaList& schemas, const json& value,
                                      const std::string& pointer) {
  const double x = value.get<double>();
  const std::string v = "value " + value.dump();
  for (const json* s : schemas) {
    auto num = [&](const char* k) { return s->contains(k) && s->at(k).is_number(); };
    if (num("minimum") && x < s->at("minimum").get<double>())
      return Violation{pointer, v + " is below the minimum " + s->at("minimum").dump(), {}};
    if (num("exclusiveMinimum") && x <= s->at("exclusiveMinimum").get<double>())
      return Violation{
          pointer, v + " must be greater than " + s->at("exclusiveMinimum").dump(), {}};
    if (num("maximum") && x > s->at("maximum").get<double>())
      return Violation{pointer, v + " is above the maximum " + s->at("maximum").dump(), {}};
    if (num("exclusiveMaximum") && x >= s->at("exclusiveMaximum").get<double>())
      return Violation{pointer, v + " must be less than " + s->at("exclusiveMaximum").dump(), {}};
  }
  return std::nullopt;
}

// Item or character counts; unit is singular ("item") and gets an "s" unless the limit is 1.
std::optional<Violation> check_size(const SchemaList& schemas, std::size_t n, const char* min_key,
                                    const char* max_key, const std::string& unit,
                                    const std::string& pointer) {
  auto message = [&](const char* bound, const json& limit) {
    return "expected " + std::string(bound) + " " + limit.dump() + " " + unit +
           (limit == 1 ? "" : "s") + ", got " + std::to_string(n);
  };
  for (const json* s : schemas) {
    auto lo = s->find(min_key);
    if (lo != s->end() && lo->is_number_unsigned() && n < lo->get<std::size_t>()) {
      return Violation{pointer, message("at least", *lo), {}};
    }
    auto hi = s->find(max_key);
    if (hi != s->end() && hi->is_number_unsigned() && n > hi->get<std::size_t>()) {
      return Violation{pointer, message("at most", *hi), {}};
    }
  }
  return std::nullopt;
}

std::optional<Violation> check_string(const SchemaList& schemas, const std::string& text,
                                      const std::string& pointer) {
  // JSON Schema counts characters (code points), not bytes.
  const auto chars = static_cast<std::size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
  if (auto v = check_size(schemas, chars, "minLength", "maxLength", "character", pointer)) return v;
  for (const json* s : schemas) {
    auto p = s->find("pattern");
    if (p != s->end() && p->is_string() && !pattern_matches(p->get<std::string>(), text)) {
      // A regular expression says little to a reader: the field's description says it in words.
      const auto d = s->find("description");
      return Violation{pointer,
                       "string " + json(text).dump() + " does not match the pattern " + p->dump(),
                       d != s->end() && d->is_string() ? d->get<std::string>() : std::string()};
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<Violation> check_node(const SchemaList& schemas, const json& value,
                                    const std::string& pointer) {
  if (auto v = check_type(schemas, value, pointer)) return v;
  // Only schemas whose type fits the value can explain anything further.
  SchemaList fitting;
  for (const json* s : schemas) {
    if (!s->contains("type") || type_matches(s->at("type"), value)) fitting.push_back(s);
  }
  if (auto v = check_allowed_values(fitting, value, pointer)) return v;
  if (value.is_object()) return check_object(fitting, value, pointer);
  if (value.is_number()) return check_number(fitting, value, pointer);
  if (value.is_array())
    return check_size(fitting, value.size(), "minItems", "maxItems", "item", pointer);
  if (value.is_string()) return check_string(fitting, value.get_ref<const std::string&>(), pointer);
  return std::nullopt;
}

}  // namespace detail
}  // namespace rpbc::spec
