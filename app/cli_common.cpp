#include "cli_common.hpp"

#include <cstdio>

#include "spec/json_file.hpp"
#include "spec/overrides.hpp"
#include "spec/schema.hpp"
#include "spec/semantic_checks.hpp"

namespace rpbc::cli {

CLI::Option* add_set_option(CLI::App& sub, std::vector<std::string>& sets) {
  return sub
      .add_option("--set", sets,
                  "Override one value before validation: /json/pointer=value (value parsed as "
                  "JSON, else taken as a string); repeatable")
      ->type_name("PTR=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void validate_document(const nlohmann::json& doc, const std::filesystem::path& path,
                       const std::string& schema_name, const std::vector<std::string>& sets) {
  try {
    spec::validate_against_schema(doc, schema_name, path.string());
    spec::check_semantics(schema_name, doc, path);
  } catch (const UserError& e) {
    // The file may be fine and the override wrong: point at the --set that wrote the value.
    for (auto it = sets.rbegin(); it != sets.rend(); ++it) {
      const std::string pointer = it->substr(0, it->find('='));
      const std::string& p = e.pointer();
      if (p == pointer || p.rfind(pointer + "/", 0) == 0) {
        const std::string hint = "the value comes from --set " + *it;
        throw UserError(e.file(), e.pointer(), e.message(),
                        e.hint().empty() ? hint : e.hint() + "; " + hint);
      }
    }
    throw;
  }
}

nlohmann::json load_spec_with_overrides(const std::filesystem::path& path,
                                        const std::vector<std::string>& sets,
                                        const std::string& schema_name) {
  const std::string label = path.string();
  nlohmann::json doc = spec::load_json_file(path);
  spec::apply_overrides(doc, sets, "--set");
  // A file of the wrong kind would fail the schema with a confusing list of keys; say it.
  std::string kind;
  try {
    kind = spec::detect_document_kind(doc, label);
  } catch (const UserError&) {
    // No (or an ambiguous) kind key: the schema's "required" gives the precise message.
  }
  if (!kind.empty() && kind != schema_name) {
    throw UserError(label, "",
                    "this is a " + kind + " file, but a " + schema_name + " file is needed");
  }
  validate_document(doc, path, schema_name, sets);
  return doc;
}

std::string one_line(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace rpbc::cli
