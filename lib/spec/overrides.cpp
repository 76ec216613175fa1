#include "spec/overrides.hpp"

#include <regex>

#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "spec/json_pointer_util.hpp"

namespace rpbc::spec {
namespace {

using json = nlohmann::json;

void apply_one(json& doc, const std::string& assignment, const std::string& file_label) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw UserError(file_label, "", "\"" + assignment + "\" has no '='",
                    "write --set /json/pointer=value, e.g. --set /controller/K/knee=200");
  }
  const std::string pointer_text = assignment.substr(0, eq);
  if (pointer_text.empty() || pointer_text[0] != '/') {
    throw UserError(file_label, "", "\"" + pointer_text + "\" is not a JSON pointer",
                    "a JSON pointer starts with '/', e.g. /controller/K/knee");
  }
  json::json_pointer pointer;
  try {
    pointer = json::json_pointer(pointer_text);
  } catch (const json::parse_error&) {
    throw UserError(file_label, pointer_text, "invalid JSON pointer",
                    "'~' must be written ~0 and a '/' inside a key ~1");
  }
  const std::string value_text = assignment.substr(eq + 1);
  json value;
  try {
    value = parse_override_value(value_text);
  } catch (const UserError& e) {
    throw UserError(file_label, pointer_text, e.message(), e.hint());
  }
  if (value.is_structured()) {
    // As in a file, a key given twice is a mistake, not "the last one wins".
    const std::string repeated = first_duplicate_key(value_text);
    if (!repeated.empty())
      throw UserError(file_label, pointer_text + repeated,
                      "duplicate key \"" + json::json_pointer(repeated).back() + "\" in the value",
                      "each key may appear only once in an object");
  }
  const json::json_pointer parent_ptr = pointer.parent_pointer();
  const std::string parent_text = parent_ptr.to_string();
  if (!doc.contains(parent_ptr)) {
    // Missing objects on the way are created (as `mkdir -p`), so an optional block the schema
    // defaults need not be written out first: /campaign/perturbation/model=physical. Only
    // below an existing object; the schema then rejects a misspelt key with a hint.
    json::json_pointer existing = parent_ptr;
    while (!existing.empty() && !doc.contains(existing)) existing = existing.parent_pointer();
    if (!doc[existing].is_object())
      throw UserError(file_label, pointer_text, "cannot set: " + parent_text + " does not exist",
                      "--set creates missing objects only inside an existing object");
    std::vector<std::string> tokens;
    for (json::json_pointer p = parent_ptr; p != existing; p = p.parent_pointer())
      tokens.insert(tokens.begin(), p.back());
    json* node = &doc[existing];
    for (const auto& t : tokens) node = &(*node)[t];
    *node = json::object();
  }
  json& parent = doc[parent_ptr];
  const std::string& token = pointer.back();
  if (parent.is_object()) {
    parent[token] = value;
  } else if (parent.is_array()) {
    if (token == "-") {
      parent.push_back(value);
      return;
    }
    const bool numeric = !token.empty() && token.size() <= 18 &&
                         token.find_first_not_of("0123456789") == std::string::npos &&
                         (token == "0" || token[0] != '0');
    const std::size_t index = numeric ? std::stoull(token) : 0;
    if (!numeric || index > parent.size()) {
      throw UserError(file_label, pointer_text,
                      "\"" + token + "\" is not an index of the array at " +
                          (parent_text.empty() ? "the top level" : parent_text) + " (size " +
                          std::to_string(parent.size()) + ")",
                      "use an index from 0 to the size, or - to append");
    }
    if (index == parent.size()) {
      parent.push_back(value);
    } else {
      parent[index] = value;
    }
  } else {
    throw UserError(
        file_label, pointer_text,
        "cannot set: " + parent_text + " is a " + parent.type_name() + ", not an object or array");
  }
}

}  // namespace

json parse_override_value(const std::string& text) {
  try {
    (void)json(text).dump();  // the report writers need UTF-8; say so now, not at the end
  } catch (const json::type_error&) {
    throw UserError("", "", "the value is not valid UTF-8", "spec values are UTF-8 text");
  }
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    // A bare word is a string (--set /controller/robust/law=switching); what looks like a
    // number, an array, an object or a quoted string was meant as JSON: say why it is not.
    // (2024-06-01 and "[draft] K sweep" stay strings.)
    static const std::regex number(R"(-?[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?)");
    const bool number_like = std::regex_match(text, number);
    const bool structured = text.size() >= 2 && ((text.front() == '[' && text.back() == ']') ||
                                                 (text.front() == '{' && text.back() == '}') ||
                                                 (text.front() == '"' && text.back() == '"'));
    if (!number_like && !structured) return json(text);
    std::string why = e.what();
    if (const auto dash = why.rfind(" - "); dash != std::string::npos) why = why.substr(dash + 3);
    throw UserError("", "", "the value " + text + " is not valid JSON: " + why,
                    number_like ? "numbers are JSON numbers: no leading zeros, within ±1.8e308"
                                : "to pass it as a string, write it as a JSON string in quotes");
  }
}

void apply_overrides(json& doc, const std::vector<std::string>& assignments,
                     const std::string& file_label) {
  for (const auto& a : assignments) apply_one(doc, a, file_label);
}

UserError with_override_hint(const UserError& e, const std::vector<std::string>& assignments,
                             const std::string& option) {
  for (auto it = assignments.rbegin(); it != assignments.rend(); ++it) {
    const std::string pointer = it->substr(0, it->find('='));
    const std::string& p = e.pointer();
    // The override wrote the value, a part of it, or (a new key) inside it.
    if (!pointer.empty() && !p.empty() && pointers_overlap(p, pointer)) {
      const std::string hint = "the value comes from " + option + " " + *it;
      return UserError(e.file(), e.pointer(), e.message(),
                       e.hint().empty() ? hint : e.hint() + "; " + hint);
    }
  }
  return e;
}

}  // namespace rpbc::spec
