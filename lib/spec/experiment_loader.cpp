#include "spec/experiment_loader.hpp"

#include <cstring>
#include <optional>
#include <sstream>

#include "model/model_loader.hpp"
#include "spec/controller_loader.hpp"
#include "spec/environment_loader.hpp"
#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "spec/overrides.hpp"
#include "spec/plant_loader.hpp"
#include "spec/reference_loader.hpp"
#include "spec/schema.hpp"
#include "spec/spec_inputs.hpp"

namespace rpbc::spec {

namespace {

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

  e.environment = build_environment(doc["environment"], m, file);
  build_controller(doc, file, theta0, e);

  // Reference (needs the environment for the hip preload).
  warn_unused_reference_fields(raw, out.warnings);
  warn_unused_plant_fields(raw, out.warnings);
  e.reference = build_reference(doc["reference"], m, e.environment, file, base_dir, out.warnings);
  out.plant = build_plant(doc["plant"], file, theta0, pi0, e);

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

UserError with_joint_name_hint(const nlohmann::json& doc, const std::filesystem::path& path,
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
      return unknown_joint_error(m, name, e.file(), prefix + name);
    } catch (const UserError&) {
      return e;  // the model's own trouble is reported where it is built
    }
  }
  return e;
}

LoadedSpec build_checked_experiment(const nlohmann::json& doc, const std::filesystem::path& path) {
  try {
    validate_against_schema(doc, "spec", path.string());
    return build_experiment(doc, path.string(), path.parent_path());
  } catch (const UserError& e) {
    throw with_joint_name_hint(doc, path, e);
  }
}

LoadedSpec load_experiment(const std::filesystem::path& path,
                           const std::vector<std::string>& overrides) {
  nlohmann::json doc = load_json_file(path);
  apply_overrides(doc, overrides, "--set");
  try {
    LoadedSpec out = build_checked_experiment(doc, path);
    out.path = path;
    out.overrides = overrides;
    return out;
  } catch (const UserError& e) {
    throw with_override_hint(e, overrides);
  }
}

}  // namespace rpbc::spec
