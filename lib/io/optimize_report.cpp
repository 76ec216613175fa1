#include "io/optimize_report.hpp"

#include <cmath>
#include <sstream>

#include "io/csv_cells.hpp"
#include "io/json_output.hpp"

namespace rpbc::io {

namespace {

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nullptr;
}

}  // namespace

std::vector<std::string> history_columns(const optimize::OptimizationPlan& plan) {
  std::vector<std::string> c{"evaluation", "run", "status", "reason", "objective", "feasible", "J"};
  for (const auto& t : plan.terms) c.push_back("term/" + t.name);
  for (const auto& k : plan.constraints) c.push_back("constraint/" + k.term.name);
  if (plan.pareto)
    for (const auto& t : plan.pareto->objectives) c.push_back("pareto/" + t.name);
  for (const auto& v : plan.decision.variables) c.push_back("x/" + v.name);
  return c;
}

std::string history_csv(const optimize::OptimizationPlan& plan,
                        const std::vector<optimize::HistoryRow>& rows) {
  std::ostringstream os;
  const auto cols = history_columns(plan);
  // Term and variable names are the user's: a comma in one is quoted.
  for (std::size_t i = 0; i < cols.size(); ++i) os << (i ? "," : "") << text_cell(cols[i]);
  os << '\n';
  for (const auto& r : rows) {
    os << r.evaluation << ',' << r.run << ',' << r.status << ',' << text_cell(r.reason) << ','
       << number_cell(r.objective) << ',' << (r.feasible ? 1 : 0) << ','
       << number_cell(r.scored.objective);
    for (double v : r.scored.terms) os << ',' << number_cell(v);
    for (double v : r.scored.constraints) os << ',' << number_cell(v);
    for (double v : r.scored.pareto) os << ',' << number_cell(v);
    for (double v : r.values) os << ',' << number_cell(v);
    os << '\n';
  }
  return os.str();
}

std::string evaluation_line(const std::vector<double>& u, const optimize::CandidateOutcome& o) {
  nlohmann::json members = nlohmann::json::array();
  for (const auto& m : o) {
    if (m.ok)
      members.push_back({{"ok", true}, {"raw", m.raw}});
    else
      members.push_back({{"ok", false}, {"failure", m.failure}, {"reason", m.reason}});
  }
  return nlohmann::json{{"u", u}, {"members", members}}.dump() + "\n";
}

bool parse_evaluation_line(std::string_view line, const optimize::OptimizationPlan& plan,
                           std::vector<double>& u, optimize::CandidateOutcome& o) {
  const auto doc = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object() || !doc.contains("u") || !doc.contains("members")) return false;
  try {
    u = doc["u"].get<std::vector<double>>();
    if (static_cast<int>(u.size()) != plan.decision.size()) return false;
    const auto& members = doc["members"];
    if (members.size() != plan.members.size()) return false;
    const std::size_t n_raw = optimize::all_terms(plan).size();
    o.assign(members.size(), {});
    for (std::size_t i = 0; i < members.size(); ++i) {
      o[i].ok = members[i].at("ok").get<bool>();
      if (o[i].ok) {
        o[i].raw = members[i].at("raw").get<std::vector<double>>();
        if (o[i].raw.size() != n_raw) return false;
      } else {
        o[i].failure = members[i].at("failure").get<std::string>();
        o[i].reason = members[i].at("reason").get<std::string>();
      }
    }
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return true;
}

std::string pareto_csv(const optimize::OptimizationPlan& plan, const optimize::ParetoResult& r) {
  std::ostringstream os;
  os << "point,knee,evaluation";
  for (const auto& t : plan.pareto->objectives) os << ',' << text_cell("f/" + t.name);
  for (const auto& v : plan.decision.variables) os << ',' << text_cell("x/" + v.name);
  os << '\n';
  for (std::size_t i = 0; i < r.front.size(); ++i) {
    const auto& p = r.front[i];
    os << i << ',' << (static_cast<int>(i) == r.knee ? 1 : 0) << ',' << p.evaluation;
    for (double v : p.f) os << ',' << number_cell(v);
    for (double v : p.values) os << ',' << number_cell(v);
    os << '\n';
  }
  return os.str();
}

nlohmann::json pareto_summary(const optimize::OptimizationPlan& plan,
                              const optimize::ParetoResult& r) {
  const auto& pp = *plan.pareto;
  nlohmann::json objectives = nlohmann::json::array();
  for (const auto& t : pp.objectives)
    objectives.push_back({{"name", t.name}, {"scale", json_number(t.scale)}});
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t i = 0; i < r.runs.size(); ++i)
    runs.push_back({{"run", r.problems[i].run},
                    {"problem", r.problems[i].label},
                    {"nlopt_result", r.runs[i].solver.code_name},
                    {"evaluations", r.runs[i].solver.evaluations},
                    {"best_evaluation", r.runs[i].best.evaluation}});
  auto vec = [](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(json_number(x));
    return a;
  };
  return {{"method",
           pp.method == optimize::ParetoMethod::Chebyshev ? "chebyshev" : "epsilon_constraint"},
          {"objectives", objectives},
          {"note", "objectives are normalised by their scale and aggregated over the ensemble"},
          {"front_size", r.front.size()},
          {"ideal", vec(r.ideal)},
          {"nadir", vec(r.nadir)},
          {"reference", vec(r.reference)},
          {"hypervolume", json_number(r.hypervolume)},
          {"knee", r.knee >= 0 ? nlohmann::json(r.knee) : nlohmann::json(nullptr)},
          {"knee_evaluation",
           r.knee >= 0 ? nlohmann::json(r.front[r.knee].evaluation) : nlohmann::json(nullptr)},
          {"runs", runs},
          {"interrupted", r.interrupted}};
}

nlohmann::json scored_json(const optimize::OptimizationPlan& plan,
                           const optimize::HistoryRow& row) {
  nlohmann::json terms = nlohmann::json::object();
  for (std::size_t k = 0; k < plan.terms.size(); ++k)
    terms[plan.terms[k].name] = {{"normalised", json_number(row.scored.terms[k])},
                                 {"value", json_number(row.scored.terms_raw[k])},
                                 {"scale", json_number(plan.terms[k].scale)},
                                 {"weight", plan.terms[k].weight}};
  nlohmann::json cons = nlohmann::json::object();
  for (std::size_t k = 0; k < plan.constraints.size(); ++k)
    cons[plan.constraints[k].term.name] = {
        {"normalised", json_number(row.scored.constraints[k])},
        {"max", plan.constraints[k].max},
        {"satisfied", plan.satisfied(row.scored.constraints[k])}};
  nlohmann::json values = nlohmann::json::object();
  for (int i = 0; i < plan.decision.size(); ++i)
    values[plan.decision.variables[i].name] = json_number(row.values[i]);
  return {{"evaluation", row.evaluation},
          {"objective", json_number(row.scored.objective)},
          {"status", row.status},
          {"failed_members", row.scored.failed_members},
          {"feasible", row.scored.feasible},
          {"terms", terms},
          {"constraints", cons},
          {"values", values}};
}

nlohmann::json best_spec(const nlohmann::json& resolved, const optimize::OptimizationPlan& plan,
                         const std::vector<double>& values, const std::filesystem::path& spec_dir,
                         const std::filesystem::path& out_dir) {
  nlohmann::json doc = resolved;
  const auto& schedule = *plan.base.controller.schedule;
  const auto& ic = plan.base.controller.config.impedance_joints;
  for (int i = 0; i < plan.decision.size(); ++i) {
    const auto& v = plan.decision.variables[i];
    const std::string joint = plan.base.model.joints[ic[v.slot]].name;
    const char* field = optimize::field_name(v.field);
    doc["controller"]["schedule"]["impedance"][joint][schedule.phases.names[v.phase]][field] =
        values[i];
  }
  auto& terms = doc["optimize"]["objective"]["terms"];
  for (std::size_t k = 0; k < plan.terms.size(); ++k) terms[k]["scale"] = plan.terms[k].scale;
  if (plan.pareto)
    for (std::size_t k = 0; k < plan.pareto->objectives.size(); ++k)
      doc["optimize"]["pareto"]["objectives"][k]["scale"] = plan.pareto->objectives[k].scale;
  auto rebase = [&](nlohmann::json& field) {
    const std::filesystem::path p(field.get<std::string>());
    if (p.is_absolute()) return;
    const auto target = std::filesystem::weakly_canonical(std::filesystem::absolute(spec_dir / p));
    const auto base = std::filesystem::weakly_canonical(std::filesystem::absolute(out_dir));
    field = std::filesystem::relative(target, base).generic_string();
  };
  rebase(doc["model"]);
  if (doc["reference"].contains("gait_csv")) rebase(doc["reference"]["gait_csv"]);
  doc["description"] =
      doc.value("description", std::string()) + " [schedule chosen by rpbc optimize]";
  return doc;
}

nlohmann::json run_objective_json(const std::vector<optimize::Term>& terms,
                                  const sim::Experiment& experiment, const sim::RunResult& run,
                                  const nlohmann::json& summary) {
  nlohmann::json report = nlohmann::json::object();
  std::vector<double> raw;
  bool scaled = true;
  for (const auto& t : terms) {
    raw.push_back(run.ok ? optimize::term_value(t, experiment, run, &summary) : NAN);
    scaled = scaled && std::isfinite(t.scale);
    report[t.name] = {{"value", finite_or_null(raw.back())},
                      {"scale", finite_or_null(t.scale)},
                      {"weight", t.weight}};
  }
  const double J = optimize::member_objective(terms, raw.data());
  return {{"value", scaled ? finite_or_null(J) : nlohmann::json(nullptr)}, {"terms", report}};
}

}  // namespace rpbc::io
