#include "io/run_report.hpp"

#include "io/campaign_report.hpp"
#include "io/json_output.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"
#include "spec/error.hpp"
#include "spec/json_pointer_util.hpp"

namespace rpbc::io {

namespace {
nlohmann::json solver_json(const sim::OdeStatistics& s) {
  return {{"steps", s.steps},
          {"rhs_evals", s.rhs_evals},
          {"rhs_evals_jacobian", s.rhs_evals_jacobian},
          {"jacobian_evals", s.jacobian_evals},
          {"linear_setups", s.linear_setups},
          {"error_test_failures", s.error_test_failures},
          {"nonlinear_iterations", s.nonlinear_iterations},
          {"nonlinear_convergence_failures", s.nonlinear_convergence_failures},
          {"root_evals", s.root_evals},
          {"reinits", s.reinits},
          {"restarts", s.restarts}};
}

const char* law_name(control::RobustLaw law) {
  switch (law) {
    case control::RobustLaw::Deadzone:
      return "deadzone";
    case control::RobustLaw::Switching:
      return "switching";
    default:
      return "none";
  }
}
}  // namespace

nlohmann::json summary_json(const spec::LoadedSpec& spec, const sim::RunResult& r) {
  return summary_json(spec.experiment, spec.plant, r);
}

sim::RunResult skeleton_result(const sim::Experiment& e) {
  sim::RunResult skeleton;
  for (const auto& j : e.model.joints) skeleton.joints.push_back({j.name});
  for (int p : e.environment.points) skeleton.contacts.push_back({e.model.contact_points[p].name});
  const auto& schedule = e.controller.schedule;
  for (int p = 0; p < (schedule ? schedule->phases.size() : 1); ++p) {
    for (int j : e.controller.config.impedance_joints) {
      sim::ImpedanceFit f;
      f.joint = e.model.joints[j].name;
      if (schedule) f.phase = schedule->phases.names[p];
      skeleton.impedance.push_back(f);
    }
  }
  return skeleton;
}

nlohmann::json summary_json(const sim::Experiment& e, const spec::PlantInfo& plant,
                            const sim::RunResult& r) {
  nlohmann::json s;
  s["rpbc_summary"] = "1";
  s["name"] = e.name;
  s["status"] = r.status;
  s["reason"] = r.reason;
  s["failure"] = r.failure;
  s["end_time_s"] = finite_or_null(r.end_time_s);
  s["plant"] = {{"kind", plant.kind},
                {"seed", plant.seed},
                {"redraws", plant.redraws},
                {"relative_norm", finite_or_null(plant.relative_norm)}};
  nlohmann::json joints = nlohmann::json::object();
  for (const auto& j : r.joints)
    joints[j.name] = {{"mode", j.impedance_controlled ? "IC" : "MC"},
                      {"peak_square_error", finite_or_null(j.peak_square_error)},
                      {"rms_error", finite_or_null(j.rms_error)},
                      {"max_abs_error", finite_or_null(j.max_abs_error)},
                      {"max_abs_torque", finite_or_null(j.max_abs_torque)},
                      {"torque_total_variation", finite_or_null(j.torque_total_variation)},
                      {"ultimate_abs_error", finite_or_null(j.ultimate_abs_error)},
                      {"ultimate_abs_r", finite_or_null(j.ultimate_abs_r)},
                      {"saturation_fraction", finite_or_null(j.saturation_fraction)},
                      {"energy_consumed_J", finite_or_null(j.energy_consumed_J)},
                      {"energy_regenerated_J", finite_or_null(j.energy_regenerated_J)}};
  s["joints"] = joints;
  nlohmann::json contacts = nlohmann::json::object();
  for (const auto& c : r.contacts)
    contacts[c.name] = {{"peak_normal_force_N", finite_or_null(c.peak_normal_force_N)},
                        {"peak_tangential_force_N", finite_or_null(c.peak_tangential_force_N)},
                        {"touchdowns", c.touchdowns},
                        {"liftoffs", c.liftoffs}};
  s["contacts"] = contacts;
  nlohmann::json imp = nlohmann::json::object();
  for (const auto& f : r.impedance) {
    auto triple = [](const double* v) {
      return nlohmann::json{
          {"I", finite_or_null(v[0])}, {"b", finite_or_null(v[1])}, {"k", finite_or_null(v[2])}};
    };
    // A scheduled controller's fits are per phase: "knee@swing".
    imp[f.phase.empty() ? f.joint : f.joint + "@" + f.phase] = {
        {"target", triple(f.target)},
        {"attained", triple(f.attained)},
        {"relative_error", triple(f.relative_error)},
        {"fit_residual_rms", finite_or_null(f.fit_residual_rms)},
        {"samples", f.samples},
        {"identifiable", f.identifiable}};
  }
  s["impedance"] = imp;
  if (e.controller.schedule)
    s["schedule"] = {{"phases", e.controller.schedule->phases.names},
                     {"phase_changes", r.phase_changes}};
  s["energy_consumed_J"] = finite_or_null(r.energy_consumed_J);
  s["energy_regenerated_J"] = finite_or_null(r.energy_regenerated_J);
  s["peak_power_W"] = finite_or_null(r.peak_power_W);
  s["lyapunov"] = {{"initial", finite_or_null(r.lyapunov_initial)},
                   {"final", finite_or_null(r.lyapunov_final)},
                   {"max", finite_or_null(r.lyapunov_max)},
                   {"max_increase", finite_or_null(r.lyapunov_max_increase)}};
  const auto& cfg = e.controller.config;
  s["robust"] = {{"law", law_name(cfg.law)},
                 {"rho", finite_or_null(cfg.rho)},
                 {"epsilon", finite_or_null(cfg.epsilon)},
                 {"force_feedthrough",
                  cfg.feedthrough == control::ForceFeedthrough::Full ? "full" : "impedance_joints"},
                 {"deadzone_fraction", finite_or_null(r.deadzone_fraction)},
                 {"max_Ytr_norm", finite_or_null(r.max_Ytr_norm)},
                 {"max_robust_torque", finite_or_null(r.max_robust_torque)}};
  s["controller"] = {{"type", control::controller_kind_name(cfg.kind)},
                     {"digital", e.digital.enabled},
                     {"sample_rate_hz", e.digital.enabled ? e.digital.sample_rate_hz : 0.0},
                     {"control_steps", r.control_steps}};
  s["min_mass_matrix_eigenvalue"] = finite_or_null(r.min_mass_matrix_eigenvalue);
  s["max_kinetic_energy_J"] = finite_or_null(r.max_kinetic_energy_J);
  s["solver"] = solver_json(r.solver);
  s["samples"] = r.samples;
  s["warnings"] = r.warnings;
  s["checks"] = nlohmann::json::array();
  return s;
}

std::vector<CheckOutcome> evaluate_checks(nlohmann::json& summary,
                                          const std::vector<spec::Check>& checks) {
  std::vector<CheckOutcome> out;
  nlohmann::json list = nlohmann::json::array();
  // A run that failed has metrics of the stretch before it failed only: no check on it
  // passes, whatever the number. A campaign's summary (no status) is of its samples.
  const bool campaign = !summary.contains("status");
  const bool run_failed = !campaign && summary["status"] != "ok";
  const std::string until = summary.contains("end_time_s") && summary["end_time_s"].is_number()
                                ? summary["end_time_s"].dump()
                                : std::string("?");
  for (const auto& c : checks) {
    const nlohmann::json& v = summary.at(nlohmann::json::json_pointer(c.metric));
    const double value = v.is_number() ? v.get<double>() : NAN;
    // A check with both bounds is two test cases: their names differ, as JUnit readers
    // merge or drop cases of one name.
    const bool both = c.has_max && c.has_min;
    auto add = [&](const char* cmp, double bound, bool within) {
      const std::string name =
          both ? c.name + (std::string(cmp) == "<=" ? " (max)" : " (min)") : c.name;
      CheckOutcome o{name, c.metric, value, cmp, bound, within && !run_failed, "", ""};
      if (run_failed)
        o.message = v.is_number() ? "the run failed (" + summary.value("failure", std::string()) +
                                        "): the metric covers only t <= " + until + " s"
                                  : "the metric has no value (the run failed)";
      else if (!v.is_number())
        o.message = campaign ? "the metric has no value: no sample has one, or for a standard "
                               "deviation only one has (see its \"count\"; for an impedance "
                               "fit, the samples' \"identifiable\")"
                             : "the metric has no value in this run (for an impedance fit: not "
                               "identifiable, see its \"identifiable\" and \"samples\")";
      out.push_back(o);
      list.push_back({{"name", name},
                      {"metric", c.metric},
                      {"value", finite_or_null(value)},
                      {"comparison", cmp},
                      {"bound", bound},
                      {"passed", o.passed}});
    };
    if (c.has_max) add("<=", c.max, v.is_number() && value <= c.max);
    if (c.has_min) add(">=", c.min, v.is_number() && value >= c.min);
  }
  summary["checks"] = list;
  return out;
}

namespace {

// Throws unless `metric` points at a number of the run's summary.json `s`.
void check_summary_metric(const spec::LoadedSpec& spec, const nlohmann::json& s,
                          const std::string& metric, const std::string& where) {
  std::string problem = "no such metric in summary.json";
  try {
    if (s.at(nlohmann::json::json_pointer(metric)).is_number()) return;
    problem = "the metric is not a number";
  } catch (const std::exception&) {
  }
  throw UserError(spec.path.string(), where, problem + ": \"" + metric + "\"",
                  "metrics look like /joints/<joint>/peak_square_error, "
                  "/contacts/<point>/peak_normal_force_N, /energy_consumed_J");
}

// Every {"kind": "metric", "pointer": …} term under `node` (at JSON path `path`).
void check_metric_terms(const spec::LoadedSpec& spec, const nlohmann::json& s,
                        const nlohmann::json& node, const std::string& path) {
  if (node.is_object()) {
    const auto kind = node.find("kind"), pointer = node.find("pointer");
    if (kind != node.end() && *kind == "metric" && pointer != node.end() && pointer->is_string()) {
      const std::string metric = pointer->get<std::string>();
      // summary.json's /plant echoes which plant ran, not how the schedule did: the same for
      // every candidate, and an ensemble member's plant is not the one best.json reruns.
      if (metric.rfind("/plant/", 0) == 0)
        throw UserError(
            spec.path.string(), path + "/pointer",
            "\"" + metric + "\" describes the plant, not the run: no schedule changes it",
            "metric terms read results such as /joints/<joint>/rms_error");
      check_summary_metric(spec, s, metric, path + "/pointer");
    }
    for (const auto& [key, value] : node.items())
      check_metric_terms(spec, s, value, path + "/" + spec::escape_pointer_token(key));
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      check_metric_terms(spec, s, node[i], path + "/" + std::to_string(i));
  }
}

}  // namespace

void validate_check_metrics(const spec::LoadedSpec& spec) {
  // The summary's shape depends only on the experiment: joints, points, IC joints.
  const nlohmann::json s = summary_json(spec, skeleton_result(spec.experiment));
  for (std::size_t i = 0; i < spec.checks.size(); ++i)
    check_summary_metric(spec, s, spec.checks[i].metric,
                         "/checks/" + std::to_string(i) + "/metric");
  // rpbc optimize's metric terms read the same summary.
  if (const auto it = spec.resolved.find("optimize"); it != spec.resolved.end())
    check_metric_terms(spec, s, *it, "/optimize");
}

nlohmann::json manifest_json(const spec::LoadedSpec& spec, const sim::RunResult& r,
                             const std::string& started_utc,
                             const std::vector<WrittenFile>& files) {
  nlohmann::json m;
  m["rpbc_manifest"] = "1";
  m["spec_file"] = spec.path.string();
  m["set"] = spec.overrides;
  m["resolved_spec"] = spec.resolved;
  m["resolved_spec_sha256"] = sha256_hex(compact_json(spec.resolved));
  // What the spec's hash does not pin: the contents of the files it reads.
  m["inputs_sha256"] = input_file_hashes(spec.resolved, spec.path.parent_path());
  m["seed"] = spec.plant.seed;
  m["provenance"] = provenance();
  m["started_utc"] = started_utc;
  m["wall_time_s"] = r.wall_time_s;
  m["real_time_factor"] = r.wall_time_s > 0 ? r.end_time_s / r.wall_time_s : 0.0;
  m["solver"] = solver_json(r.solver);
  // The sampled law's cost per control step on this machine (not deterministic).
  if (r.control_steps > 0)
    m["control_law_ns_per_step"] = r.control_law_time_ns / static_cast<double>(r.control_steps);
  nlohmann::json f = nlohmann::json::object();
  for (const auto& w : files) f[w.name] = {{"sha256", w.sha256}};
  m["files"] = f;
  return m;
}

std::vector<std::filesystem::path> spec_input_files(const spec::LoadedSpec& spec) {
  std::vector<std::filesystem::path> inputs{spec.path};
  for (const auto& p : input_file_paths(spec.resolved, spec.path.parent_path()))
    inputs.push_back(p);
  return inputs;
}

}  // namespace rpbc::io
