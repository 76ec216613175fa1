#include "spec/experiment_loader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "campaign/perturbation.hpp"
#include "model/model_loader.hpp"
#include "reference/gait_table.hpp"
#include "spec/contact_consistent_hip.hpp"
#include "spec/error.hpp"
#include "spec/hip_offset.hpp"
#include "spec/json_file.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/name_hint.hpp"
#include "spec/overrides.hpp"
#include "spec/schedule_loader.hpp"
#include "spec/schema.hpp"

namespace rpbc::spec {

namespace {

std::string joint_list(const model::Model& m) {
  std::string s;
  for (const auto& j : m.joints) s += (s.empty() ? "" : ", ") + j.name;
  return s;
}

int require_joint(const model::Model& m, const std::string& name, const std::string& file,
                  const std::string& pointer) {
  const int idx = m.joint_index(name);
  if (idx >= 0) return idx;
  std::vector<std::string> names;
  for (const auto& j : m.joints) names.push_back(j.name);
  throw UserError(file, pointer, "no joint named \"" + name + "\" in model " + m.name,
                  name_hint(name, names, "joints"));
}

// A per-joint number map that must name real joints; `required` joints must all be present.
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

// A file the spec names at `pointer`, resolved against base_dir; a missing one is the spec's
// mistake, so the message names the spec and the pointer (errors inside the file name the file).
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

// Where an input file's error came from: an error about the whole file (unreadable, not JSON,
// dynamics that overflow) names only that file, and the user may not know which setting
// brought /etc/passwd in. A gait CSV's errors all get it (their "pointers" are its lines).
UserError named_input_error(const UserError& e, const std::string& spec_file,
                            const std::string& pointer, bool every_error) {
  if (!every_error && !e.pointer().empty()) return e;
  const std::string where = "the file " + pointer + " names (" + spec_file + ", after any --set)";
  return UserError(e.file(), e.pointer(), e.message(),
                   e.hint().empty() ? where : e.hint() + "; " + where);
}

// Warns of each field of `object` that `reads` does not list and that is not at its schema
// default (`properties`: the object's schema properties): "<pointer>/<key> has no effect:
// <reader> does not read it".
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

// The same for the plant: a field its kind does not read (base_parameters left beside
// kind perturbed, a seed beside kind explicit) has no effect, said in a warning.
void warn_unused_plant_fields(const nlohmann::json& raw, std::vector<std::string>& warnings) {
  if (!raw.contains("plant") || !raw["plant"].is_object()) return;
  const nlohmann::json& plant = raw["plant"];
  static const std::map<std::string, std::vector<std::string>> reads{
      {"nominal", {"kind"}},
      {"perturbed", {"kind", "relative_norm", "direction", "seed", "max_redraws"}},
      {"explicit", {"kind", "base_parameters"}}};
  const std::string kind =
      plant.contains("kind") && plant["kind"].is_string() ? plant["kind"] : "nominal";
  const auto fields = reads.find(kind);
  if (fields == reads.end()) return;
  const nlohmann::json& properties =
      schema_json("spec").at("definitions").at("plant").at("properties");
  warn_unread_fields(plant, fields->second, properties, "/plant", "a " + kind + " plant", warnings);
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

// The sampled switching law flips δΘ at its hold instants (or a digital controller's steps),
// far faster than the default output rate: the metrics taken at the output samples alias that
// chattering (energies measured 9.4 J at 1 kHz against 88.6 J at 20 and 100 kHz on 0.1 s of the
// paper's case; docs/outputs.md). The warning for such a spec, if it is one.
std::optional<std::string> switching_aliasing_warning(const sim::Experiment& e) {
  const auto& cfg = e.controller.config;
  const double period = e.digital.enabled ? e.digital.period_s() : cfg.switching_hold_s;
  // One sample per period or more: no warning; the margin absorbs the rounding of 1/rate.
  if (!(cfg.kind == control::ControllerKind::RobustPassivity &&
        cfg.law == control::RobustLaw::Switching && cfg.rho > 0 &&
        (period == 0 || e.output_rate_hz * period < 1 - 1e-9)))
    return std::nullopt;
  std::ostringstream os;
  os << "the switching law changes the torque ";
  if (period == 0) {
    os << "continuously (switching_hold_s = 0)";
  } else {
    os << "at every " << (e.digital.enabled ? "control step" : "hold instant") << " (every "
       << period << " s)";
  }
  os << ", between the output samples (every " << 1.0 / e.output_rate_hz
     << " s): every metric taken at the output samples (errors, maxima such as "
        "max_abs_torque and the peak forces, energy_consumed_J, energy_regenerated_J, "
        "peak_power_W, V) can miss that chattering; compare with a higher /output/rate_hz";
  return os.str();
}

}  // namespace

LoadedSpec build_experiment(const nlohmann::json& raw, const std::string& file,
                            const std::filesystem::path& base_dir) {
  nlohmann::json doc = raw;
  apply_schema_defaults(doc, "spec");
  LoadedSpec out;
  out.resolved = doc;
  out.has_campaign_perturbation = raw.contains("campaign") && raw["campaign"].is_object() &&
                                  raw["campaign"].contains("perturbation");
  sim::Experiment& e = out.experiment;
  e.name = doc["name"].get<std::string>();
  {
    const std::filesystem::path model_file =
        existing_input(file, "/model", base_dir, doc["model"].get<std::string>());
    try {
      e.model = model::load_model_file(model_file);
    } catch (const WrongFileKind& error) {
      // The spec's mistake, not the file's: say where it is named.
      throw UserError(file, "/model", model_file.string() + " is an experiment spec, not a model",
                      error.hint());
    } catch (const UserError& error) {
      throw named_input_error(error, file, "/model", /*every_error=*/false);
    }
    try {
      e.params = model::make_parameterization(e.model);
    } catch (const UserError& error) {  // the model file's numbers: name it
      throw named_input_error(
          UserError(model_file.string(), error.pointer(), error.message(), error.hint()), file,
          "/model", /*every_error=*/false);
    }
  }
  const model::Model& m = e.model;
  const ParamVector pi0 = model::standard_parameters(m, e.params.layout);
  const ParamVector theta0 = model::base_from_standard(e.params.base, pi0);

  // Environment.
  const auto& env = doc["environment"];
  if (env["kind"] == "belt") {
    auto& b = e.environment.belt;
    b.stiffness_N_per_m = env["stiffness_N_per_m"];
    b.damping_Ns_per_m = env["damping_Ns_per_m"];
    b.friction_coefficient = env["friction_coefficient"];
    b.slip_velocity_m_per_s = env["slip_velocity_m_per_s"];
    b.belt_speed_m_per_s = env["belt_speed_m_per_s"];
    b.surface_height_m = env["surface_height_m"];
    if (env.contains("contact_points")) {
      const auto& pts = env["contact_points"];
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const int idx = m.contact_index(pts[i].get<std::string>());
        if (idx < 0) {
          std::vector<std::string> names;
          for (const auto& cp : m.contact_points) names.push_back(cp.name);
          throw UserError(file, "/environment/contact_points/" + std::to_string(i),
                          "no contact point named \"" + pts[i].get<std::string>() + "\"",
                          name_hint(pts[i].get<std::string>(), names, "contact points"));
        }
        if (std::find(e.environment.points.begin(), e.environment.points.end(), idx) !=
            e.environment.points.end())
          throw UserError(file, "/environment/contact_points/" + std::to_string(i),
                          "contact point \"" + pts[i].get<std::string>() + "\" is listed twice");
        e.environment.points.push_back(idx);
      }
    } else {
      for (int i = 0; i < static_cast<int>(m.contact_points.size()); ++i)
        e.environment.points.push_back(i);
    }
  }

  // Controller.
  const auto& c = doc["controller"];
  control::ControllerConfig cfg;
  {
    const std::string type = c["type"];
    for (int k = 0; k < 5; ++k)
      if (type == control::kControllerKindNames[k])
        cfg.kind = static_cast<control::ControllerKind>(k);
  }
  const bool passivity_based = cfg.kind == control::ControllerKind::RobustPassivity ||
                               cfg.kind == control::ControllerKind::Passivity;
  std::vector<int> all(m.dof());
  for (int j = 0; j < m.dof(); ++j) all[j] = j;
  std::set<int> ic;
  const auto& ic_names = c["impedance_controlled"];
  for (std::size_t i = 0; i < ic_names.size(); ++i) {
    const std::string ptr = "/controller/impedance_controlled/" + std::to_string(i);
    if (!ic.insert(require_joint(m, ic_names[i].get<std::string>(), file, ptr)).second)
      throw UserError(file, ptr,
                      "joint \"" + ic_names[i].get<std::string>() + "\" is listed twice");
  }
  cfg.impedance_joints.assign(ic.begin(), ic.end());
  cfg.K = per_joint(c["K"], m, file, "/controller/K", all, 0);
  cfg.Lambda = per_joint(c["Lambda"], m, file, "/controller/Lambda", all, 0);
  for (int j = 0; j < m.dof(); ++j) {
    if (!(cfg.K[j] > 0))
      throw UserError(file, "/controller/K/" + m.joints[j].name, "K must be positive",
                      "the paper's Table I uses 155–300");
    if (!(cfg.Lambda[j] > 0))
      throw UserError(file, "/controller/Lambda/" + m.joints[j].name, "Λ must be positive");
  }
  const VectorN A_all = per_joint(c["A"], m, file, "/controller/A", {}, -1.0);
  cfg.A.resize(cfg.impedance_joints.size());
  const auto& imp = c["impedance"];
  for (auto it = imp.begin(); it != imp.end(); ++it) {
    const int j = require_joint(m, it.key(), file, "/controller/impedance/" + it.key());
    if (!ic.count(j))
      throw UserError(
          file, "/controller/impedance/" + it.key(),
          "joint \"" + it.key() + "\" is motion-controlled, so it has no target impedance",
          "list it in /controller/impedance_controlled");
  }
  for (auto it = c["A"].begin(); it != c["A"].end(); ++it)
    if (!ic.count(m.joint_index(it.key())))
      throw UserError(file, "/controller/A/" + it.key(),
                      "A is defined only for impedance-controlled joints");
  std::vector<std::optional<control::TargetImpedance>> constant;
  for (std::size_t s = 0; s < cfg.impedance_joints.size(); ++s) {
    const int j = cfg.impedance_joints[s];
    const std::string& name = m.joints[j].name;
    if (imp.contains(name)) {
      const auto& t = imp[name];
      // The finite-state law has no inertia term: I is optional there (and ignored). A
      // passivity law may take it from the schedule: NaN marks it missing for build_schedule.
      if (!t.contains("I") && passivity_based && !c.contains("schedule"))
        throw UserError(
            file, "/controller/impedance/" + name,
            "the " + c["type"].get<std::string>() + " controller needs the target inertia I",
            "give {\"I\": …, \"b\": …, \"k\": …}");
      constant.push_back(control::TargetImpedance{t.value("I", passivity_based ? NAN : 1.0), t["b"],
                                                  t["k"], t["q0"], t["f"]});
    } else if (c.contains("schedule")) {
      constant.push_back(std::nullopt);  // the schedule must then give every phase and field
    } else {
      throw UserError(file, "/controller/impedance",
                      "no target impedance for joint \"" + name + "\"",
                      "give {\"I\": …, \"b\": …, \"k\": …}");
    }
    cfg.A[s] = A_all[j];
    if (!(cfg.A[s] < 0))
      throw UserError(file, "/controller/A/" + name, "A must be Hurwitz: every entry negative");
  }
  const auto& robust = c["robust"];
  const std::string law = robust["law"];
  cfg.law = law == "deadzone"    ? control::RobustLaw::Deadzone
            : law == "switching" ? control::RobustLaw::Switching
                                 : control::RobustLaw::None;
  cfg.rho = robust.contains("rho") ? robust["rho"].get<double>()
                                   : robust["rho_relative"].get<double>() * theta0.norm();
  cfg.epsilon = robust["epsilon"];
  cfg.switching_hold_s = robust["switching_hold_s"];
  if (cfg.kind == control::ControllerKind::RobustPassivity &&
      cfg.law == control::RobustLaw::Switching && cfg.switching_hold_s > 0 &&
      doc["duration_s"].get<double>() / cfg.switching_hold_s > 1e8)
    throw UserError(file, "/controller/robust/switching_hold_s",
                    "more than 1e8 hold instants over the run: it would not finish",
                    "each hold restarts the solver (about 0.1 ms); use 1e-5 s or more");
  cfg.feedthrough = c["force_feedthrough"] == "full" ? control::ForceFeedthrough::Full
                                                     : control::ForceFeedthrough::ImpedanceJoints;
  // The comparison laws' gains (empty: make_controller's defaults) and the actuator limits.
  auto optional_gains = [&](const char* block, const char* key, VectorN& out) {
    if (!c.contains(block) || !c[block].contains(key)) return;
    const std::string ptr = std::string("/controller/") + block + "/" + key;
    out = per_joint(c[block][key], m, file, ptr, {}, NAN);  // NaN: make_controller's default
    for (int j = 0; j < m.dof(); ++j)
      if (!std::isnan(out[j]) && !(out[j] >= 0))
        throw UserError(file, ptr + "/" + escape_pointer_token(m.joints[j].name),
                        "gains must be non-negative");
  };
  optional_gains("computed_torque", "K_p", cfg.ct_K_p);
  optional_gains("computed_torque", "K_d", cfg.ct_K_d);
  optional_gains("pd_gravity", "K_p", cfg.pd_K_p);
  optional_gains("pd_gravity", "K_d", cfg.pd_K_d);
  if (!c["torque_limits"].empty()) {
    cfg.torque_limit =
        per_joint(c["torque_limits"], m, file, "/controller/torque_limits", {}, INFINITY);
    for (int j = 0; j < m.dof(); ++j)
      if (!(cfg.torque_limit[j] > 0))
        throw UserError(file, "/controller/torque_limits/" + m.joints[j].name,
                        "a torque limit must be positive");
  }
  const auto& digital = c["digital"];
  e.digital.enabled = digital["enabled"];
  e.digital.sample_rate_hz = digital["sample_rate_hz"];
  e.digital.velocity = digital["velocity"] == "backward_difference"
                           ? sim::VelocitySource::BackwardDifference
                           : sim::VelocitySource::Measured;
  e.digital.velocity_filter_hz = digital["velocity_filter_hz"];
  e.digital.position_noise_std = digital["noise"]["position_std"];
  e.digital.velocity_noise_std = digital["noise"]["velocity_std"];
  e.digital.force_noise_std = digital["noise"]["force_std"];
  e.digital.noise_seed = digital["noise"]["seed"].get<std::uint64_t>();
  if (e.digital.enabled && doc["duration_s"].get<double>() * e.digital.sample_rate_hz > 1e8)
    throw UserError(file, "/controller/digital/sample_rate_hz",
                    "more than 1e8 control steps over the run: it would not finish",
                    "each step restarts the solver; 1–10 kHz is the range of real prostheses");
  if (e.digital.enabled && e.digital.velocity == sim::VelocitySource::BackwardDifference &&
      e.digital.velocity_filter_hz >= 0.5 * e.digital.sample_rate_hz)
    throw UserError(file, "/controller/digital/velocity_filter_hz",
                    "the velocity filter's cutoff must be below the Nyquist rate",
                    "use less than half of sample_rate_hz, or 0 for no filter");
  auto schedule =
      build_schedule(c, doc["reference"]["stride_period_s"].get<double>(), m, e.environment,
                     cfg.impedance_joints, constant, file, passivity_based);
  // Without a schedule the target is the constant one; with one, the first phase's stands in
  // for reports of the configuration.
  for (std::size_t s = 0; s < constant.size(); ++s)
    cfg.target.push_back(constant[s] && !schedule ? *constant[s] : schedule->targets[0][s]);
  e.controller = control::make_controller(cfg, m.dof(), theta0);
  e.controller.schedule = std::move(schedule);

  // Reference (needs the environment for the hip preload).
  warn_unused_reference_fields(raw, out.warnings);
  warn_unused_plant_fields(raw, out.warnings);
  e.reference = build_reference(doc["reference"], m, e.environment, file, base_dir, out.warnings);

  // Plant.
  const auto& plant = doc["plant"];
  out.plant.kind = plant["kind"];
  e.plant.theta = theta0;
  e.plant.pi = pi0;
  if (out.plant.kind == "perturbed") {
    campaign::PerturbationSpec ps;
    ps.direction = plant["direction"] == "sphere" ? campaign::PerturbationDirection::Sphere
                                                  : campaign::PerturbationDirection::ScaledGaussian;
    ps.relative_norm = plant["relative_norm"];
    ps.seed = plant["seed"].get<std::uint64_t>();
    ps.max_redraws = plant["max_redraws"];
    const auto drawn = campaign::draw_perturbed_plant(m, e.params, theta0, ps);
    if (!drawn.physical)
      throw UserError(file, "/plant",
                      "no physical plant in " + std::to_string(ps.max_redraws + 1) +
                          " draws (last: " + drawn.rejection + ")",
                      "lower relative_norm or use direction scaled_gaussian");
    e.plant.theta = drawn.theta;
    e.plant.pi = model::standard_from_base(e.params.base, e.params.layout, drawn.theta);
    out.plant.seed = ps.seed;
    out.plant.redraws = drawn.redraws;
  } else if (out.plant.kind == "explicit") {
    if (!plant.contains("base_parameters"))
      throw UserError(file, "/plant", "kind explicit needs base_parameters");
    const auto& bp = plant["base_parameters"];
    for (auto it = bp.begin(); it != bp.end(); ++it) {
      const auto& names = e.params.base.names;
      const auto pos = std::find(names.begin(), names.end(), it.key());
      if (pos == names.end()) {
        throw UserError(file, "/plant/base_parameters/" + it.key(),
                        "no base parameter named \"" + it.key() + "\"",
                        name_hint(it.key(), names, "base parameters (see `rpbc model`)"));
      }
      e.plant.theta[pos - names.begin()] = it.value().get<double>();
    }
    const std::string why = campaign::physical_violation(m, e.params, theta0, e.plant.theta);
    if (!why.empty())
      throw UserError(file, "/plant/base_parameters", "the plant is not physical: " + why);
    e.plant.pi = model::standard_from_base(e.params.base, e.params.layout, e.plant.theta);
  }
  out.plant.relative_norm = (e.plant.theta - theta0).norm() / theta0.norm();

  // Integrator, duration, output.
  const auto& integ = doc["integrator"];
  e.ode.method = integ["method"] == "adams" ? sim::OdeMethod::Adams : sim::OdeMethod::Bdf;
  e.ode.rtol = integ["rtol"];
  e.ode.atol = integ["atol"];
  e.ode.max_step = integ["max_step_s"];
  e.ode.jacobian = integ["newton_jacobian"] == "difference_quotient"
                       ? sim::NewtonJacobian::DifferenceQuotient
                       : sim::NewtonJacobian::System;
  e.ode.max_steps_per_output = integ["max_steps_per_output"];
  e.bounds.max_abs_position = integ["max_abs_position"];
  e.bounds.max_abs_velocity = integ["max_abs_velocity"];
  e.bounds.max_kinetic_energy_J = integ["max_kinetic_energy_J"];
  e.duration_s = doc["duration_s"];
  e.output_rate_hz = doc["output"]["rate_hz"];
  if (e.duration_s * e.output_rate_hz > 1e8)
    throw UserError(file, "/output/rate_hz", "duration × rate gives more than 1e8 output samples",
                    "lower /output/rate_hz");
  e.impedance_fit_start_s = doc["output"]["impedance_fit_start_s"];
  if (e.n_impedance() > 0 && e.impedance_fit_start_s >= e.duration_s)
    out.warnings.push_back(
        "impedance_fit_start_s is not before the end of the run: no attained impedance");
  if (auto w = switching_aliasing_warning(e)) out.warnings.push_back(*w);
  out.write_timeseries = doc["output"]["timeseries"];

  out.checks = parse_checks(doc["checks"], file, "/checks");
  return out;
}

std::vector<Check> parse_checks(const nlohmann::json& list, const std::string& file,
                                const std::string& pointer) {
  std::vector<Check> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Check ch;
    ch.metric = list[i]["metric"];
    ch.name = list[i].value("name", ch.metric);
    ch.has_max = list[i].contains("max");
    ch.has_min = list[i].contains("min");
    if (ch.has_max) ch.max = list[i]["max"];
    if (ch.has_min) ch.min = list[i]["min"];
    if (!ch.has_max && !ch.has_min)
      throw UserError(file, pointer + "/" + std::to_string(i), "a check needs \"max\" or \"min\"");
    if (ch.has_max && ch.has_min && ch.min > ch.max)
      throw UserError(file, pointer + "/" + std::to_string(i),
                      "min " + list[i]["min"].dump() + " is above max " + list[i]["max"].dump(),
                      "no value can pass; swap them");
    out.push_back(ch);
  }
  return out;
}

namespace {

// A schema error inside a map keyed by joint name ("missing required key k" at
// /controller/impedance/kne) is often a misspelt joint: say that, if the model is readable and
// has no such joint; otherwise the schema's own error.
UserError misnamed_joint_error(const nlohmann::json& doc, const std::filesystem::path& path,
                               const UserError& e) {
  static const char* const kJointMaps[] = {"/controller/impedance/", "/reference/joints/",
                                           "/controller/schedule/impedance/"};
  for (const char* prefix : kJointMaps) {
    const std::string& p = e.pointer();
    if (p.rfind(prefix, 0) != 0) continue;
    const std::string name =
        p.substr(std::strlen(prefix), p.find('/', std::strlen(prefix)) - std::strlen(prefix));
    try {
      if (!doc.contains("model") || !doc["model"].is_string()) return e;
      const model::Model m =
          model::load_model_file(resolve(path.parent_path(), doc["model"].get<std::string>()));
      if (m.joint_index(name) >= 0) return e;
      std::vector<std::string> names;
      for (const auto& j : m.joints) names.push_back(j.name);
      return UserError(e.file(), prefix + name,
                       "no joint named \"" + name + "\" in model " + m.name,
                       name_hint(name, names, "joints"));
    } catch (const UserError&) {
      return e;  // the model's own trouble is reported where it is built
    }
  }
  return e;
}

}  // namespace

LoadedSpec load_experiment(const std::filesystem::path& path,
                           const std::vector<std::string>& overrides) {
  nlohmann::json doc = load_json_file(path);
  apply_overrides(doc, overrides, "--set");
  try {
    validate_against_schema(doc, "spec", path.string());
    LoadedSpec out = build_experiment(doc, path.string(), path.parent_path());
    out.path = path;
    out.overrides = overrides;
    return out;
  } catch (const UserError& e) {
    throw with_override_hint(misnamed_joint_error(doc, path, e), overrides);
  }
}

}  // namespace rpbc::spec
