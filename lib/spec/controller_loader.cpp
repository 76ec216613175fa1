#include "spec/controller_loader.hpp"

#include <cmath>
#include <optional>
#include <set>
#include <vector>

#include "spec/error.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/schedule_loader.hpp"
#include "spec/spec_inputs.hpp"

namespace rpbc::spec {

void build_controller(const nlohmann::json& doc, const std::string& file, const ParamVector& theta0,
                      sim::Experiment& e) {
  const model::Model& m = e.model;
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
}

}  // namespace rpbc::spec
