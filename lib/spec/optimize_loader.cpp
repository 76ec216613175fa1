#include "spec/optimize_loader.hpp"

#include <algorithm>
#include <set>
#include <sstream>

#include "campaign/sample_draw.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/error.hpp"
#include "spec/name_hint.hpp"

namespace rpbc::spec {

namespace {

std::vector<int> joints_of(const nlohmann::json& list, const sim::Experiment& e,
                           const std::string& file, const std::string& pointer) {
  std::vector<int> out;
  std::vector<std::string> names;
  for (const auto& j : e.model.joints) names.push_back(j.name);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string name = list[i];
    const int j = e.model.joint_index(name);
    if (j < 0)
      throw UserError(file, pointer + "/" + std::to_string(i), "no joint named \"" + name + "\"",
                      name_hint(name, names, "joints"));
    out.push_back(j);
  }
  return out;
}

const char* kind_name(optimize::TermKind k) {
  using K = optimize::TermKind;
  switch (k) {
    case K::PeakContactForce:
      return "peak_contact_force";
    case K::TrackingError:
      return "tracking_error";
    case K::EnergyConsumed:
      return "energy_consumed";
    case K::PeakPower:
      return "peak_power";
    case K::EnergyRegenerated:
      return "energy_regenerated";
    case K::PeakTorque:
      return "peak_torque";
    default:
      return "metric";
  }
}

void require_distinct_names(const std::vector<optimize::Term>& terms, const std::string& file,
                            const std::string& pointer) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < terms.size(); ++i)
    if (!seen.insert(terms[i].name).second)
      throw UserError(file, pointer + "/" + std::to_string(i),
                      "two terms are named \"" + terms[i].name + "\"", "give each a \"name\"");
}

}  // namespace

namespace {
// NLopt's settings for a run that hands it n_constraints constraints, refused at their pointer.
void validate_solver(const optimize::OptimizationPlan& plan, const std::string& file,
                     int n_constraints) {
  try {
    optimize::validate(plan.solver, plan.decision.size(), n_constraints);
  } catch (const std::invalid_argument& ex) {
    // The solver names its field first ("algorithm: …"): that is the pointer, not the message.
    std::string what = ex.what();
    std::string field = "algorithm";
    const std::size_t colon = what.find(": ");
    if (colon != std::string::npos && what.find(' ') > colon) {
      field = what.substr(0, colon);
      what.erase(0, colon + 2);
    } else if (what.find("local") != std::string::npos) {
      field = "local_algorithm";
    }
    throw UserError(file, "/optimize/" + field, what);
  }
}
}  // namespace

optimize::Term parse_term(const nlohmann::json& doc, const sim::Experiment& e,
                          const std::string& file, const std::string& pointer) {
  using K = optimize::TermKind;
  optimize::Term t;
  const std::string kind = doc["kind"];
  const std::pair<const char*, K> kinds[] = {{"peak_contact_force", K::PeakContactForce},
                                             {"tracking_error", K::TrackingError},
                                             {"energy_consumed", K::EnergyConsumed},
                                             {"peak_power", K::PeakPower},
                                             {"energy_regenerated", K::EnergyRegenerated},
                                             {"peak_torque", K::PeakTorque},
                                             {"metric", K::Metric}};
  for (const auto& [name, k] : kinds)
    if (kind == name) t.kind = k;
  const std::string measure = doc.value("measure", "peak_square");
  t.measure = measure == "rms"       ? optimize::ErrorMeasure::Rms
              : measure == "max_abs" ? optimize::ErrorMeasure::MaxAbs
                                     : optimize::ErrorMeasure::PeakSquare;
  t.weight = doc.value("weight", 1.0);
  t.scale = doc.contains("scale") ? doc["scale"].get<double>() : NAN;
  std::string name = kind_name(t.kind);
  if (doc.contains("joints")) {
    t.joints = joints_of(doc["joints"], e, file, pointer + "/joints");
    for (int j : t.joints) name += "_" + e.model.joints[j].name;
  } else if (t.kind == K::TrackingError) {
    t.joints = e.controller.config.impedance_joints;
    if (t.joints.empty())
      throw UserError(file, pointer, "no impedance-controlled joints to take the error of",
                      "list \"joints\"");
  } else if (t.kind == K::PeakTorque || t.kind == K::EnergyConsumed ||
             t.kind == K::EnergyRegenerated) {
    for (int j = 0; j < e.dof(); ++j) t.joints.push_back(j);
  }
  if (t.kind == K::Metric) {
    if (!doc.contains("pointer"))
      throw UserError(file, pointer, "kind metric needs a \"pointer\" into summary.json");
    t.pointer = doc["pointer"];
    try {
      (void)nlohmann::json::json_pointer(t.pointer);
    } catch (const nlohmann::json::exception&) {
      throw UserError(file, pointer + "/pointer", "\"" + t.pointer + "\" is not a JSON pointer",
                      "escape ~ as ~0 and / inside a key as ~1");
    }
    name = t.pointer.substr(1);
    std::replace(name.begin(), name.end(), '/', '.');
  }
  t.name = doc.value("name", name);
  return t;
}

std::vector<optimize::Term> parse_objective_terms(const LoadedSpec& spec) {
  std::vector<optimize::Term> out;
  const auto& terms = spec.resolved.at("optimize").at("objective").at("terms");
  for (std::size_t i = 0; i < terms.size(); ++i)
    out.push_back(parse_term(terms[i], spec.experiment, spec.path.string(),
                             "/optimize/objective/terms/" + std::to_string(i)));
  return out;
}

optimize::OptimizationPlan build_optimization(const LoadedSpec& spec) {
  const std::string file = spec.path.string();
  if (!spec.resolved.contains("optimize"))
    throw UserError(file, "", "no /optimize block", "see docs/optimize.md");
  const nlohmann::json& o = spec.resolved["optimize"];
  const sim::Experiment& e = spec.experiment;
  if (!e.controller.schedule)
    throw UserError(file, "/controller", "rpbc optimize chooses a schedule: there is none",
                    "add /controller/schedule (docs/schedules.md); a constant one is "
                    "{\"impedance\": {\"knee\": {}, …}}");
  optimize::OptimizationPlan plan;
  plan.base = e;
  const auto& schedule = *e.controller.schedule;
  const auto& phase_names = schedule.phases.names;
  const auto& ic = e.controller.config.impedance_joints;

  // Decision variables.
  std::set<std::tuple<int, int, int>> seen;
  const auto& groups = o["variables"];
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::string ptr = "/optimize/variables/" + std::to_string(g);
    const auto& grp = groups[g];
    const double lower = grp["lower"], upper = grp["upper"];
    const bool log = grp["scale"] == "log";
    if (!(lower < upper)) throw UserError(file, ptr + "/upper", "upper must exceed lower");
    if (log && !(lower > 0))
      throw UserError(file, ptr + "/lower", "a log-scaled variable needs a positive lower bound");
    std::vector<int> phases;
    if (grp.contains("phases")) {
      for (std::size_t i = 0; i < grp["phases"].size(); ++i) {
        const std::string name = grp["phases"][i];
        const auto it = std::find(phase_names.begin(), phase_names.end(), name);
        if (it == phase_names.end())
          throw UserError(file, ptr + "/phases/" + std::to_string(i),
                          "no phase named \"" + name + "\"",
                          name_hint(name, phase_names, "phases"));
        phases.push_back(static_cast<int>(it - phase_names.begin()));
      }
    } else {
      for (int p = 0; p < static_cast<int>(phase_names.size()); ++p) phases.push_back(p);
    }
    const auto joints = joints_of(grp["joints"], e, file, ptr + "/joints");
    for (std::size_t ji = 0; ji < joints.size(); ++ji) {
      const auto slot_it = std::find(ic.begin(), ic.end(), joints[ji]);
      if (slot_it == ic.end())
        throw UserError(file, ptr + "/joints/" + std::to_string(ji),
                        "\"" + e.model.joints[joints[ji]].name +
                            "\" is motion-controlled: it has no target impedance");
      const int slot = static_cast<int>(slot_it - ic.begin());
      for (int p : phases) {
        for (std::size_t f = 0; f < grp["fields"].size(); ++f) {
          const std::string field = grp["fields"][f];
          optimize::Variable v;
          v.phase = p, v.slot = slot;
          for (int k = 0; k < 5; ++k)
            if (field == optimize::field_name(static_cast<optimize::Field>(k)))
              v.field = static_cast<optimize::Field>(k);
          v.lower = lower, v.upper = upper, v.log_scale = log;
          v.name = e.model.joints[joints[ji]].name + "/" + phase_names[p] + "/" + field;
          if (!seen.insert({p, slot, static_cast<int>(v.field)}).second)
            throw UserError(file, ptr, "variable " + v.name + " is listed twice");
          if (v.field == optimize::Field::Inertia && !(v.lower > 0))
            throw UserError(file, ptr + "/lower", "the inertia I must stay positive");
          control::TargetImpedance t = schedule.targets[p][slot];
          const double value = optimize::field_of(t, v.field);
          if (value < v.lower || value > v.upper) {
            std::ostringstream os;
            os << "the spec's value of " << v.name << " (" << value << ") lies outside [" << v.lower
               << ", " << v.upper << "]";
            throw UserError(file, ptr, os.str(), "the optimisation starts from the spec's values");
          }
          plan.decision.variables.push_back(v);
        }
      }
    }
  }
  if (plan.decision.size() > 1000)
    throw UserError(file, "/optimize/variables", "more than 1000 decision variables");

  // Objective, constraints, Pareto objectives.
  plan.terms = parse_objective_terms(spec);
  require_distinct_names(plan.terms, file, "/optimize/objective/terms");
  const auto& obj = o["objective"];
  const std::string agg = obj["aggregate"];
  plan.aggregate = agg == "worst"  ? optimize::Aggregate::Worst
                   : agg == "cvar" ? optimize::Aggregate::Cvar
                                   : optimize::Aggregate::Mean;
  plan.cvar_level = obj["cvar_level"];
  const auto& cons = o["constraints"];
  for (std::size_t i = 0; i < cons.size(); ++i) {
    const std::string ptr = "/optimize/constraints/" + std::to_string(i);
    optimize::Constraint c;
    c.term = parse_term(cons[i]["term"], e, file, ptr + "/term");
    c.max = cons[i]["max"];
    plan.constraints.push_back(c);
  }
  plan.failure_penalty = o["failure_penalty"];

  // Solver.
  optimize::SolverOptions& s = plan.solver;
  s.algorithm = o["algorithm"];
  s.local_algorithm = o["local_algorithm"];
  s.max_evaluations = o["max_evaluations"];
  s.max_time_s = o["max_time_s"];
  s.ftol_rel = o["ftol_rel"];
  s.xtol_rel = o["xtol_rel"];
  s.initial_step = o["initial_step"];
  s.seed = o["seed"].get<std::uint64_t>();
  s.population = o["population"].get<unsigned>();
  // What every run needs (a Pareto sweep's own constraints: validate_for_run).
  validate_solver(plan, file, static_cast<int>(plan.constraints.size()));

  if (o.contains("pareto")) {
    const auto& p = o["pareto"];
    optimize::ParetoPlan pp;
    for (std::size_t i = 0; i < p["objectives"].size(); ++i) {
      const std::string ptr = "/optimize/pareto/objectives/" + std::to_string(i);
      pp.objectives.push_back(parse_term(p["objectives"][i], e, file, ptr));
      if (pp.objectives.back().credit())
        throw UserError(file, ptr + "/kind",
                        "a Pareto objective is minimised: a credit cannot be one",
                        "use energy_consumed, or put the credit into the objective terms");
    }
    require_distinct_names(pp.objectives, file, "/optimize/pareto/objectives");
    pp.method = p["method"] == "chebyshev" ? optimize::ParetoMethod::Chebyshev
                                           : optimize::ParetoMethod::EpsilonConstraint;
    pp.points = p["points"];
    pp.max_evaluations = p.value("max_evaluations", s.max_evaluations);
    plan.pareto = pp;
  }

  // The ensemble: campaign samples 0…N−1 (common random numbers), or the spec's plant.
  const long members = o["ensemble"]["members"];
  if (members == 0) {
    plan.members.push_back(e);
    plan.member_failures.push_back("");
  } else {
    const LoadedCampaign campaign = build_campaign(spec);
    const auto& cp = campaign.plan;
    for (long i = 0; i < members; ++i) {
      const auto draw = campaign::draw_sample(cp.base, cp.uncertainty, cp.seed, i);
      plan.member_samples.push_back(i);
      if (draw.physical) {
        plan.members.push_back(campaign::sample_experiment(cp.base, draw));
        plan.member_failures.push_back("");
      } else {
        plan.members.push_back(cp.base);
        plan.member_failures.push_back("no physical plant in " + std::to_string(draw.redraws + 1) +
                                       " draws");
      }
    }
  }
  return plan;
}

void validate_for_run(const optimize::OptimizationPlan& plan, const std::string& file) {
  if (plan.pareto) {
    // An ε-constraint sweep adds m − 1 level constraints, which NLopt must take.
    const int levels = plan.pareto->method == optimize::ParetoMethod::EpsilonConstraint
                           ? static_cast<int>(plan.pareto->objectives.size()) - 1
                           : 0;
    validate_solver(plan, file, static_cast<int>(plan.constraints.size()) + levels);
  } else if (std::all_of(plan.terms.begin(), plan.terms.end(),
                         [](const optimize::Term& t) { return t.weight == 0; })) {
    throw UserError(file, "/optimize/objective/terms",
                    "every term has weight 0: J would be 0 for any schedule",
                    "give at least one term a positive weight");
  }
}

}  // namespace rpbc::spec
