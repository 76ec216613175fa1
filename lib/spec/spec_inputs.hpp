#pragma once
// What the loaders of a spec's blocks share: joint names checked against the model, per-joint
// maps, input files resolved against the spec's directory, the errors that name the setting an
// input file came from, and the warning for a field its reader ignores.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/chain.hpp"
#include "model/types.hpp"
#include "spec/error.hpp"

namespace rpbc::spec {

// The model's joint names, comma-separated (for messages).
std::string joint_list(const model::Model& m);

// "no joint named <name> in model <model>" at `pointer`, with a did-you-mean hint.
UserError unknown_joint_error(const model::Model& m, const std::string& name,
                              const std::string& file, const std::string& pointer);

// The index of joint `name`; throws unknown_joint_error when there is none.
int require_joint(const model::Model& m, const std::string& name, const std::string& file,
                  const std::string& pointer);

// A per-joint number map that must name real joints; `required` joints must all be present,
// the others are `fill`.
VectorN per_joint(const nlohmann::json& map, const model::Model& m, const std::string& file,
                  const std::string& pointer, const std::vector<int>& required, double fill);

// p itself when absolute, else base / p.
std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p);

// A file the spec names at `pointer`, resolved against base_dir; a missing one is the spec's
// mistake, so the message names the spec and the pointer (errors inside the file name the file).
std::filesystem::path existing_input(const std::string& spec_file, const std::string& pointer,
                                     const std::filesystem::path& base_dir,
                                     const std::string& relative);

// Where an input file's error came from: an error about the whole file (unreadable, not JSON,
// dynamics that overflow) names only that file, and the user may not know which setting
// brought /etc/passwd in. With every_error (a gait CSV, whose "pointers" are its lines) all
// errors get it.
UserError named_input_error(const UserError& e, const std::string& spec_file,
                            const std::string& pointer, bool every_error);

// Warns of each field of `object` that `reads` does not list and that is not at its schema
// default (`properties`: the object's schema properties): "<pointer>/<key> has no effect:
// <reader> does not read it".
void warn_unread_fields(const nlohmann::json& object, const std::vector<std::string>& reads,
                        const nlohmann::json& properties, const std::string& pointer,
                        const std::string& reader, std::vector<std::string>& warnings);

}  // namespace rpbc::spec
