#include "spec/spec_inputs.hpp"

#include <algorithm>
#include <set>

#include "spec/json_pointer_util.hpp"
#include "spec/name_hint.hpp"

namespace rpbc::spec {

std::string joint_list(const model::Model& m) {
  std::string s;
  for (const auto& j : m.joints) s += (s.empty() ? "" : ", ") + j.name;
  return s;
}

UserError unknown_joint_error(const model::Model& m, const std::string& name,
                              const std::string& file, const std::string& pointer) {
  std::vector<std::string> names;
  for (const auto& j : m.joints) names.push_back(j.name);
  return UserError(file, pointer, "no joint named \"" + name + "\" in model " + m.name,
                   name_hint(name, names, "joints"));
}

int require_joint(const model::Model& m, const std::string& name, const std::string& file,
                  const std::string& pointer) {
  const int idx = m.joint_index(name);
  if (idx >= 0) return idx;
  throw unknown_joint_error(m, name, file, pointer);
}

VectorN per_joint(const nlohmann::json& map, const model::Model& m, const std::string& file,
                  const std::string& pointer, const std::vector<int>& required, double fill) {
  VectorN out = VectorN::Constant(m.dof(), fill);
  std::set<int> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const int j = require_joint(m, it.key(), file, pointer + "/" + escape_pointer_token(it.key()));
    out[j] = it.value().get<double>();
    seen.insert(j);
  }
  for (int j : required)
    if (!seen.count(j))
      throw UserError(file, pointer, "missing a value for joint \"" + m.joints[j].name + "\"");
  return out;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

std::filesystem::path existing_input(const std::string& spec_file, const std::string& pointer,
                                     const std::filesystem::path& base_dir,
                                     const std::string& relative) {
  std::filesystem::path p = resolve(base_dir, relative);
  std::error_code ec;
  if (!std::filesystem::exists(p, ec))
    throw UserError(spec_file, pointer, "no such file: " + p.string(),
                    "a relative path is read from the spec's own directory");
  if (std::filesystem::is_directory(p, ec))
    throw UserError(spec_file, pointer, p.string() + " is a directory, not a file",
                    "name the file inside it");
  return p;
}

UserError named_input_error(const UserError& e, const std::string& spec_file,
                            const std::string& pointer, bool every_error) {
  if (!every_error && !e.pointer().empty()) return e;
  const std::string where = "the file " + pointer + " names (" + spec_file + ", after any --set)";
  return UserError(e.file(), e.pointer(), e.message(),
                   e.hint().empty() ? where : e.hint() + "; " + where);
}

void warn_unread_fields(const nlohmann::json& object, const std::vector<std::string>& reads,
                        const nlohmann::json& properties, const std::string& pointer,
                        const std::string& reader, std::vector<std::string>& warnings) {
  for (const auto& [key, value] : object.items())
    if (std::find(reads.begin(), reads.end(), key) == reads.end() &&
        !(properties.contains(key) && properties[key].contains("default") &&
          properties[key]["default"] == value))
      warnings.push_back(pointer + "/" + escape_pointer_token(key) + " has no effect: " + reader +
                         " does not read it");
}

}  // namespace rpbc::spec
