#include "spec/schedule_loader.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "spec/error.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/name_hint.hpp"

namespace rpbc::spec {

namespace {

int contact_slot(const model::Model& m, const contact::Environment& env, const std::string& name,
                 const std::string& file, const std::string& pointer) {
  std::vector<std::string> names;
  for (int p : env.points) {
    if (m.contact_points[p].name == name) return static_cast<int>(names.size());
    names.push_back(m.contact_points[p].name);
  }
  throw UserError(file, pointer, "no contact point \"" + name + "\" touches the belt",
                  name_hint(name, names, "contact points in /environment"));
}

}  // namespace

std::optional<control::ImpedanceSchedule> build_schedule(
    const nlohmann::json& controller, double stride_period_s, const model::Model& m,
    const contact::Environment& env, const std::vector<int>& impedance_joints,
    const std::vector<std::optional<control::TargetImpedance>>& constant, const std::string& file,
    bool inertia_required) {
  if (!controller.contains("schedule")) return std::nullopt;
  const auto& doc = controller["schedule"];
  const std::string base = "/controller/schedule";
  control::ImpedanceSchedule schedule;
  control::PhaseModel& ph = schedule.phases;
  const auto& phases = doc["phases"];
  ph.period_s = stride_period_s;
  schedule.blend_s = doc["blend_s"];
  if (phases["source"] == "contact_events") {
    ph.source = control::PhaseSource::ContactEvents;
    ph.names = control::contact_event_phase_names();
    if (phases["names"].get<std::vector<std::string>>() != ph.names)
      throw UserError(file, base + "/phases/names",
                      "contact-event phases have fixed names: loading_response, stance, "
                      "pre_swing, swing",
                      "leave names out, or use source gait_fraction");
    ph.heel_slot = contact_slot(m, env, phases["heel"], file, base + "/phases/heel");
    ph.toe_slot = contact_slot(m, env, phases["toe"], file, base + "/phases/toe");
    if (ph.heel_slot == ph.toe_slot)
      throw UserError(file, base + "/phases/toe", "the heel and the toe are the same point");
  } else {
    ph.source = control::PhaseSource::GaitFraction;
    ph.names = phases["names"].get<std::vector<std::string>>();
    ph.boundaries = phases["boundaries"].get<std::vector<double>>();
    if (ph.boundaries.size() != ph.names.size()) {
      throw UserError(file, base + "/phases/boundaries",
                      std::to_string(ph.boundaries.size()) + " boundaries for " +
                          std::to_string(ph.names.size()) + " phase names",
                      "give one start fraction per phase");
    }
    double shortest = 1;
    for (std::size_t p = 0; p < ph.boundaries.size(); ++p) {
      const double next =
          p + 1 < ph.boundaries.size() ? ph.boundaries[p + 1] : 1 + ph.boundaries.front();
      if (!(next > ph.boundaries[p]))
        throw UserError(file, base + "/phases/boundaries/" + std::to_string(p + 1),
                        "boundaries must increase strictly");
      shortest = std::min(shortest, next - ph.boundaries[p]);
    }
    if (schedule.blend_s >= shortest * stride_period_s) {
      std::ostringstream os;
      os << "blend_s = " << schedule.blend_s << " s is not shorter than the shortest phase ("
         << shortest * stride_period_s << " s)";
      throw UserError(file, base + "/blend_s", os.str(), "shorten the blend or widen the phase");
    }
  }
  std::set<std::string> unique(ph.names.begin(), ph.names.end());
  if (unique.size() != ph.names.size())
    throw UserError(file, base + "/phases/names", "phase names must be distinct");

  const auto& imp = doc["impedance"];
  const int m_ic = static_cast<int>(impedance_joints.size());
  for (auto it = imp.begin(); it != imp.end(); ++it) {
    const int j = m.joint_index(it.key());
    const bool ic =
        std::find(impedance_joints.begin(), impedance_joints.end(), j) != impedance_joints.end();
    if (!ic) {
      std::vector<std::string> names;
      for (int k : impedance_joints) names.push_back(m.joints[k].name);
      throw UserError(file, base + "/impedance/" + escape_pointer_token(it.key()),
                      "\"" + it.key() + "\" is not an impedance-controlled joint",
                      name_hint(it.key(), names, "IC joints"));
    }
    for (auto ph_it = it.value().begin(); ph_it != it.value().end(); ++ph_it)
      if (!unique.count(ph_it.key()))
        throw UserError(file,
                        base + "/impedance/" + escape_pointer_token(it.key()) + "/" +
                            escape_pointer_token(ph_it.key()),
                        "no phase named \"" + ph_it.key() + "\"",
                        name_hint(ph_it.key(), ph.names, "phases"));
  }
  schedule.targets.assign(ph.size(), std::vector<control::TargetImpedance>(m_ic));
  for (int s = 0; s < m_ic; ++s) {
    const std::string& joint = m.joints[impedance_joints[s]].name;
    for (int p = 0; p < ph.size(); ++p) {
      const std::string ptr = base + "/impedance/" + escape_pointer_token(joint) + "/" +
                              escape_pointer_token(ph.names[p]);
      const nlohmann::json entry = imp.contains(joint) && imp[joint].contains(ph.names[p])
                                       ? imp[joint][ph.names[p]]
                                       : nlohmann::json::object();
      // I, b, k, q0, f; q0 and f default to 0, and I to 1 where the law has no inertia term.
      double value[5];
      const char* keys[5] = {"I", "b", "k", "q0", "f"};
      for (int f = 0; f < 5; ++f) {
        if (entry.contains(keys[f])) {
          value[f] = entry[keys[f]].get<double>();
        } else if (constant[s] && !std::isnan(f == 0 ? constant[s]->inertia : 0.0)) {
          const auto& c = *constant[s];
          const double fields[5] = {c.inertia, c.damping, c.stiffness, c.equilibrium, c.force};
          value[f] = fields[f];
        } else if (f >= 3 || (f == 0 && !inertia_required)) {
          value[f] = f == 0 ? 1.0 : 0.0;
        } else {
          throw UserError(file, ptr, std::string("no value for ") + keys[f],
                          "give it here or in /controller/impedance/" + joint);
        }
      }
      schedule.targets[p][s] =
          control::TargetImpedance{value[0], value[1], value[2], value[3], value[4]};
    }
  }
  return schedule;
}

}  // namespace rpbc::spec
