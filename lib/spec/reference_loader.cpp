#include "spec/reference_loader.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include "reference/gait_table.hpp"
#include "spec/contact_consistent_hip.hpp"
#include "spec/error.hpp"
#include "spec/hip_offset.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/name_hint.hpp"
#include "spec/schema.hpp"
#include "spec/spec_inputs.hpp"

namespace rpbc::spec {

// The fields each kind of joint reference reads. One of another kind (a column left behind by
// --set .../kind=constant) has no effect: said in a warning, since switching kinds with --set
// is a legitimate use, but a field silently ignored is not. A field at its schema default says
// nothing (a resolved spec, such as rpbc optimize's best.json, holds every default).
void warn_unused_reference_fields(const nlohmann::json& raw, std::vector<std::string>& warnings) {
  if (!raw.contains("reference") || !raw["reference"].is_object() ||
      !raw["reference"].contains("joints") || !raw["reference"]["joints"].is_object())
    return;
  static const std::map<std::string, std::vector<std::string>> reads{
      {"gait", {"kind", "column", "scale", "offset"}},
      {"constant", {"kind", "value"}},
      {"sinusoid", {"kind", "mean", "amplitude", "frequency_hz", "phase_deg"}}};
  const nlohmann::json& properties =
      schema_json("spec").at("definitions").at("joint_reference").at("properties");
  for (const auto& [name, jr] : raw["reference"]["joints"].items()) {
    if (!jr.is_object()) continue;
    const std::string kind = jr.contains("kind") && jr["kind"].is_string() ? jr["kind"] : "gait";
    const auto fields = reads.find(kind);
    if (fields == reads.end()) continue;
    warn_unread_fields(jr, fields->second, properties,
                       "/reference/joints/" + escape_pointer_token(name),
                       "a " + kind + " reference", warnings);
  }
}

reference::Reference build_reference(const nlohmann::json& ref, const model::Model& m,
                                     const contact::Environment& env, const std::string& file,
                                     const std::filesystem::path& base_dir,
                                     std::vector<std::string>& warnings) {
  const auto& joints = ref["joints"];
  for (auto it = joints.begin(); it != joints.end(); ++it)
    require_joint(m, it.key(), file, "/reference/joints/" + it.key());
  reference::Reference out;
  std::unique_ptr<reference::GaitTable> table;
  const int harmonics = ref["harmonics"].get<int>();
  const double period = ref["stride_period_s"].get<double>();
  int offset_joint = -1;
  double preload = 0;
  const nlohmann::json* contact_consistent = nullptr;  // the preload joint's, if on
  for (int j = 0; j < m.dof(); ++j) {
    const std::string& name = m.joints[j].name;
    const std::string ptr = "/reference/joints/" + name;
    if (!joints.contains(name))
      throw UserError(file, "/reference/joints", "no reference for joint \"" + name + "\"",
                      "every joint needs one: " + joint_list(m));
    const auto& jr = joints[name];
    const std::string kind = jr["kind"].get<std::string>();
    if (kind == "constant") {
      out.add_channel(reference::Channel::constant(jr["value"].get<double>()));
    } else if (kind == "sinusoid") {
      out.add_channel(reference::Channel::sinusoid(
          jr["mean"].get<double>(), jr["amplitude"].get<double>(), jr["frequency_hz"].get<double>(),
          jr["phase_deg"].get<double>() * M_PI / 180.0));
    } else {
      if (!ref.contains("gait_csv"))
        throw UserError(file, "/reference",
                        "joint \"" + name + "\" uses kind gait but no gait_csv is given");
      if (!jr.contains("column"))
        throw UserError(file, ptr, "missing required key \"column\" for kind gait");
      if (!table) {
        const std::filesystem::path csv = existing_input(file, "/reference/gait_csv", base_dir,
                                                         ref["gait_csv"].get<std::string>());
        try {
          table = std::make_unique<reference::GaitTable>(reference::load_gait_csv(csv));
        } catch (const UserError& error) {
          throw named_input_error(error, file, "/reference/gait_csv", /*every_error=*/true);
        }
      }
      const std::string column = jr["column"].get<std::string>();
      if (!table->has_column(column)) {
        throw UserError(file, ptr + "/column", "the gait CSV has no column \"" + column + "\"",
                        name_hint(column, table->column_names(), "columns"));
      }
      if (2 * harmonics + 1 > static_cast<int>(table->rows()))
        throw UserError(file, "/reference/harmonics",
                        std::to_string(harmonics) + " harmonics need at least " +
                            std::to_string(2 * harmonics + 1) + " rows; the gait CSV has " +
                            std::to_string(table->rows()));
      reference::Channel ch = reference::fit_gait_channel(*table, column, harmonics, period);
      const double user_scale = jr["scale"].get<double>();
      ch.scale *= user_scale;
      ch.offset *= user_scale;
      if (jr.contains("offset")) {
        const auto& off = jr["offset"];
        if (off.contains("contact_consistent")) {
          if (!off.contains("preload_m"))
            throw UserError(file, ptr + "/offset/contact_consistent",
                            "the contact-consistent hip needs \"preload_m\", the depth it holds "
                            "the lowest contact point at in stance",
                            off.contains("offset") ? "replace \"offset\" with \"preload_m\""
                                                   : "add \"preload_m\" (model card: 0.032)");
          contact_consistent = &off["contact_consistent"];
        }
        if (off.contains("offset") == off.contains("preload_m"))
          throw UserError(file, ptr + "/offset",
                          "give exactly one of \"offset\" and \"preload_m\"");
        // q_d = scale·(h − mean(h)) + offset: the mean-removed signal plus a chosen offset.
        ch = reference::Channel::fourier(ch.series, ch.scale, 0.0);
        if (off.contains("offset")) {
          ch.offset = off["offset"].get<double>();
        } else {
          if (offset_joint >= 0)
            throw UserError(file, ptr + "/offset/preload_m",
                            "only one joint can have its offset solved from a preload",
                            "joint \"" + m.joints[offset_joint].name + "\" already has one");
          offset_joint = j;
          preload = off["preload_m"].get<double>();
        }
      }
      out.add_channel(ch);
    }
  }
  double stance_fraction = ref["stance_fraction"].get<double>();
  if (offset_joint >= 0 && contact_consistent != nullptr) {
    // Model card "Reference gait", the option: q1_d from the stance-leg kinematics, C²-joined to
    // the hip-height shape in swing, Fourier-fitted (spec/contact_consistent_hip.hpp).
    const std::string cc_ptr =
        "/reference/joints/" + m.joints[offset_joint].name + "/offset/contact_consistent";
    ContactConsistentOptions options;
    options.preload_m = preload;
    options.stance_end = contact_consistent->value("stance_end", stance_fraction);
    options.blend = (*contact_consistent)["blend"].get<double>();
    options.swing_clearance_m = (*contact_consistent)["swing_clearance_m"].get<double>();
    options.harmonics = harmonics;
    options.period_s = period;
    const ContactConsistentHip hip =
        contact_consistent_hip(m, env, out, offset_joint, options, file, cc_ptr);
    out.set_channel(offset_joint, reference::Channel::fourier_absolute(hip.series, 1.0));
    stance_fraction = options.stance_end;
    if (std::max(std::abs(hip.fitted_depth_min - preload),
                 std::abs(hip.fitted_depth_max - preload)) > 0.25 * std::abs(preload)) {
      std::ostringstream os;
      os.precision(3);
      os << "contact-consistent hip: with " << harmonics
         << " harmonics the lowest contact point is " << hip.fitted_depth_min * 1000 << "–"
         << hip.fitted_depth_max * 1000 << " mm deep in mid-stance instead of " << preload * 1000
         << " mm (fit error up to " << hip.fit_max_error * 1000
         << " mm); more harmonics or a wider blend follow the stance closer";
      warnings.push_back(os.str());
    }
  } else if (offset_joint >= 0) {
    const double offset = solve_preload_offset(
        m, env, out, offset_joint, preload, period, file,
        "/reference/joints/" + m.joints[offset_joint].name + "/offset/preload_m");
    out.set_offset(offset_joint, offset);
  }
  // A gait walked on a belt without a solved offset is checked too: its feet may never touch.
  if (offset_joint >= 0 || (table && !env.points.empty())) {
    const auto more =
        reference_contact_warnings(m, env, out, period, stance_fraction, offset_joint >= 0);
    warnings.insert(warnings.end(), more.begin(), more.end());
  }
  return out;
}

}  // namespace rpbc::spec
