#include "spec/environment_loader.hpp"

#include <algorithm>
#include <vector>

#include "spec/error.hpp"
#include "spec/name_hint.hpp"

namespace rpbc::spec {

contact::Environment build_environment(const nlohmann::json& env, const model::Model& m,
                                       const std::string& file) {
  contact::Environment out;
  if (env["kind"] == "belt") {
    auto& b = out.belt;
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
        if (std::find(out.points.begin(), out.points.end(), idx) != out.points.end())
          throw UserError(file, "/environment/contact_points/" + std::to_string(i),
                          "contact point \"" + pts[i].get<std::string>() + "\" is listed twice");
        out.points.push_back(idx);
      }
    } else {
      for (int i = 0; i < static_cast<int>(m.contact_points.size()); ++i) out.points.push_back(i);
    }
  }
  return out;
}

}  // namespace rpbc::spec
