// GCC 12 reports a false -Wrestrict inside std::string::replace when inlining valijson's
// json_pointer helpers (GCC bug 105329); the pragma must precede every include to take effect.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include "spec/schema.hpp"

// valijson aborts on a malformed schema unless exceptions are enabled; a schema bug must reach
// main's internal-error handler instead.
#ifndef VALIJSON_USE_EXCEPTIONS
#define VALIJSON_USE_EXCEPTIONS 1
#endif
#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/schema_errors.hpp"
#include "spec/schema_walk.hpp"

namespace rpbc::spec {

namespace {

using json = nlohmann::json;

struct CompiledSchema {
  json doc;
  valijson::Schema schema;
};

void compile_into(CompiledSchema& c) {
  valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
  const valijson::adapters::NlohmannJsonAdapter adapter(c.doc);
  parser.populateSchema(adapter, c.schema);
}

// Embedded schemas are parsed and compiled once, on first use, under a lock: commands may
// validate from several threads (campaigns). Entries are never removed, so references stay valid.
const CompiledSchema& compiled_schema(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<CompiledSchema>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(name); it != cache.end()) return *it->second;
  const auto& texts = embedded_schemas();
  auto text = texts.find(name);
  if (text == texts.end()) {
    std::string names;
    for (const auto& n : schema_names()) names += (names.empty() ? "" : ", ") + n;
    throw UserError("", "", "unknown schema \"" + name + "\"",
                    "valid names: " + (names.empty() ? std::string("(none)") : names));
  }
  auto c = std::make_unique<CompiledSchema>();
  c->doc = parse_json_text(text->second, "schemas/" + name + ".schema.json");
  compile_into(*c);
  return *cache.emplace(name, std::move(c)).first->second;
}

// valijson contexts look like {"<root>", "[controller]", "[0]"}: bracketed reference tokens.
std::vector<std::string> context_tokens(const std::vector<std::string>& context) {
  std::vector<std::string> tokens;
  for (const auto& part : context) {
    if (part == "<root>") continue;
    if (part.size() >= 2 && part.front() == '[' && part.back() == ']') {
      tokens.push_back(part.substr(1, part.size() - 2));
    } else {
      tokens.push_back(part);
    }
  }
  return tokens;
}

// valijson also reports each failure again at every enclosing level ("Failed to validate
// against schema associated with property name ..."); those say nothing new.
bool is_wrapper(const std::string& description) {
  return description.rfind("Failed to validate against schema associated", 0) == 0 ||
         description.rfind("Failed to validate item #", 0) == 0 ||
         description.rfind("Failed to validate against child schema", 0) == 0 ||
         description.rfind("Failed to validate against additional properties", 0) == 0;
}

[[noreturn]] void report_first_error(const json& doc, const json& schema,
                                     const valijson::ValidationResults& results,
                                     const std::string& file_label) {
  struct Location {
    std::vector<std::string> tokens;
    std::string description;
  };
  std::vector<Location> locations;
  for (const auto& error : results) {
    locations.push_back({context_tokens(error.context), error.description});
  }
  // Deepest first: the innermost failure is the most specific one.
  std::stable_sort(locations.begin(), locations.end(), [](const Location& a, const Location& b) {
    return a.tokens.size() > b.tokens.size();
  });

  // Re-check each location against the subschemas that plausibly apply there (the matching
  // oneOf branch, not every branch valijson tried) and report the first real violation.
  for (const auto& loc : locations) {
    detail::SchemaList schemas = detail::expand_schema(schema, schema, doc);
    const json* value = &doc;
    std::string pointer;
    for (const auto& token : loc.tokens) {
      schemas = detail::child_schemas(schema, schemas, *value, token);
      value = detail::child_value(*value, token);
      if (value == nullptr) break;
      pointer = pointer_append(pointer, token);
    }
    if (value == nullptr) continue;
    if (auto v = detail::check_node(schemas, *value, pointer)) {
      throw UserError(file_label, v->pointer, v->message, v->hint);
    }
  }

  // A keyword we do not explain (e.g. a value matching two oneOf branches): use valijson's text.
  const Location* best = nullptr;
  for (const auto& loc : locations) {
    if (!is_wrapper(loc.description)) {
      best = &loc;
      break;
    }
  }
  if (best == nullptr) best = &locations.front();
  throw UserError(file_label, pointer_from_tokens(best->tokens), best->description);
}

void validate_compiled(const json& doc, const json& schema_doc, const valijson::Schema& schema,
                       const std::string& file_label) {
  valijson::Validator validator(valijson::Validator::kStrongTypes);
  valijson::ValidationResults results;
  const valijson::adapters::NlohmannJsonAdapter target(doc);
  if (validator.validate(schema, target, &results)) return;
  if (results.numErrors() == 0) {
    throw UserError(file_label, "", "does not conform to its schema");
  }
  report_first_error(doc, schema_doc, results, file_label);
}

// Stricter than schema_plausible, for a document already validated: the branch's required keys
// are present and, if it allows no other keys, every key is one of its properties.
bool branch_fits(const json& root, const json& branch, const json& value) {
  if (!detail::schema_plausible(root, branch, value)) return false;
  if (!value.is_object()) return true;
  if (auto req = branch.find("required"); req != branch.end() && req->is_array()) {
    for (const auto& name : *req) {
      if (name.is_string() && !value.contains(name.get<std::string>())) return false;
    }
  }
  if (auto extra = branch.find("additionalProperties"); extra != branch.end() && *extra == false) {
    const json* props = branch.contains("properties") ? &branch.at("properties") : nullptr;
    for (const auto& [key, member] : value.items()) {
      if (props == nullptr || !props->contains(key)) return false;
    }
  }
  return true;
}

void fill_defaults(const json& root, const json& node, json& value, int depth) {
  constexpr int kMaxDepth = 64;  // same bound as the input nesting limit
  const json* s = detail::resolve_ref(root, node);
  if (depth > kMaxDepth || s == nullptr || !s->is_object()) return;
  if (value.is_object()) {
    const json* props = s->contains("properties") ? &s->at("properties") : nullptr;
    if (props != nullptr && props->is_object()) {
      for (const auto& [name, sub] : props->items()) {
        if (!value.contains(name)) {
          // A default written next to a $ref counts too, so look before and after resolving.
          const json* r = detail::resolve_ref(root, sub);
          if (sub.is_object() && sub.contains("default")) {
            value[name] = sub.at("default");
          } else if (r != nullptr && r->is_object() && r->contains("default")) {
            value[name] = r->at("default");
          } else {
            continue;  // absent without a default: do not invent objects
          }
        }
        fill_defaults(root, sub, value[name], depth + 1);
      }
    }
    if (auto extra = s->find("additionalProperties"); extra != s->end() && extra->is_object()) {
      for (auto& [key, member] : value.items()) {
        if (props == nullptr || !props->contains(key))
          fill_defaults(root, *extra, member, depth + 1);
      }
    }
  } else if (value.is_array()) {
    if (auto items = s->find("items"); items != s->end() && items->is_object()) {
      for (auto& element : value) fill_defaults(root, *items, element, depth + 1);
    }
  }
  if (auto all = s->find("allOf"); all != s->end() && all->is_array()) {
    for (const auto& member : *all) fill_defaults(root, member, value, depth + 1);
  }
  // Defaults of an alternative apply only when exactly one alternative fits the value.
  for (const char* keyword : {"anyOf", "oneOf"}) {
    auto it = s->find(keyword);
    if (it == s->end() || !it->is_array()) continue;
    const json* only = nullptr;
    int count = 0;
    for (const auto& branch : *it) {
      const json* b = detail::resolve_ref(root, branch);
      if (b != nullptr && b->is_object() && branch_fits(root, *b, value)) {
        only = &branch;
        ++count;
      }
    }
    if (count == 1) fill_defaults(root, *only, value, depth + 1);
  }
}

}  // namespace

std::vector<std::string> schema_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : embedded_schemas()) names.push_back(name);
  return names;  // std::map keeps them sorted
}

const json& schema_json(const std::string& name) {
  return compiled_schema(name).doc;
}

void validate_against_schema(const json& doc, const std::string& schema_name,
                             const std::string& file_label) {
  const CompiledSchema& c = compiled_schema(schema_name);
  validate_compiled(doc, c.doc, c.schema, file_label);
}

void validate_against_schema_json(const json& doc, const json& schema,
                                  const std::string& file_label) {
  CompiledSchema c{schema, {}};
  compile_into(c);
  validate_compiled(doc, c.doc, c.schema, file_label);
}

void apply_schema_defaults(json& doc, const std::string& schema_name) {
  const json& schema = schema_json(schema_name);
  fill_defaults(schema, schema, doc, 0);
}

void apply_schema_defaults_json(json& doc, const json& schema) {
  fill_defaults(schema, schema, doc, 0);
}

std::string detect_document_kind(const json& doc, const std::string& file_label) {
  // The format-version key names the kind, so a file says what it is without a flag.
  struct Kind {
    const char* key;
    const char* kind;
    const char* what;
  };
  static constexpr Kind kKinds[] = {{"rpbc_model", "model", "a model file"},
                                    {"rpbc_spec", "spec", "an experiment spec"}};
  std::vector<std::string> found_keys;
  std::string kind, hint;
  for (const auto& k : kKinds) {
    if (doc.is_object() && doc.contains(k.key)) {
      found_keys.push_back(std::string("\"") + k.key + "\"");
      kind = k.kind;
    }
    hint += std::string(hint.empty() ? "" : " and ") + k.what + " has a top-level \"" + k.key +
            "\" key";
  }
  hint += ", holding the format version";
  if (found_keys.size() == 1) return kind;
  if (found_keys.empty())
    throw UserError(file_label, "", "cannot tell what kind of file this is", hint);
  throw UserError(file_label, "",
                  "the file has more than one kind key: " + found_keys[0] + " and " + found_keys[1],
                  "keep only the one that says what the file is");
}

}  // namespace rpbc::spec
