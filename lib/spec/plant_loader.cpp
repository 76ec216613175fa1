#include "spec/plant_loader.hpp"

#include <algorithm>
#include <map>

#include "campaign/perturbation.hpp"
#include "spec/error.hpp"
#include "spec/name_hint.hpp"
#include "spec/schema.hpp"
#include "spec/spec_inputs.hpp"

namespace rpbc::spec {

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

PlantInfo build_plant(const nlohmann::json& plant, const std::string& file,
                      const ParamVector& theta0, const ParamVector& pi0, sim::Experiment& e) {
  const model::Model& m = e.model;
  PlantInfo info;
  info.kind = plant["kind"];
  e.plant.theta = theta0;
  e.plant.pi = pi0;
  if (info.kind == "perturbed") {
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
    info.seed = ps.seed;
    info.redraws = drawn.redraws;
  } else if (info.kind == "explicit") {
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
  info.relative_norm = (e.plant.theta - theta0).norm() / theta0.norm();
  return info;
}

}  // namespace rpbc::spec
