#include "campaign/perturbation.hpp"

#include <Eigen/Eigenvalues>

#include "campaign/random.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"

namespace rpbc::campaign {

namespace {
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

std::string physical_violation(const model::Model& model, const model::Parameterization& params,
                               const ParamVector& theta0, const ParamVector& theta) {
  const auto& base = params.base;
  for (int k = 0; k < base.size(); ++k) {
    const std::string& name = base.names[k];
    // A joint spring's stiffness is a coefficient like friction: it stores energy, never
    // supplies it. Its preload ks_qrest may have either sign.
    const bool friction = ends_with(name, ".fv") || ends_with(name, ".fc");
    const bool stiffness = ends_with(name, ".ks");
    const bool positive = ends_with(name, ".m") || ends_with(name, ".Ixx") ||
                          ends_with(name, ".Iyy") || ends_with(name, ".Izz");
    if (friction && theta[k] < 0) return "negative friction coefficient " + name;
    if (stiffness && theta[k] < 0) return "negative spring stiffness " + name;
    if (positive && theta0[k] > 0 && !(theta[k] > 0)) return "non-positive " + name;
  }
  const ParamVector pi = model::standard_from_base(base, params.layout, theta);
  model::Workspace ws(model);
  RandomStream rng(0x5eed);
  VectorN q(model.dof());
  MatrixN M;
  for (int s = 0; s < 64; ++s) {
    for (int i = 0; i < model.dof(); ++i)
      q[i] = model.joints[i].type == model::JointType::Revolute ? M_PI * (2 * rng.uniform() - 1)
                                                                : 2 * rng.uniform() - 1;
    model::update_kinematics(model, ws, q);
    model::mass_matrix(model, pi, ws, M);
    const Eigen::SelfAdjointEigenSolver<MatrixN> eig(M, Eigen::EigenvaluesOnly);
    if (!(eig.eigenvalues().minCoeff() > 0)) return "mass matrix not positive definite";
  }
  return "";
}

PerturbedPlant draw_perturbed_plant(const model::Model& model,
                                    const model::Parameterization& params,
                                    const ParamVector& theta0, const PerturbationSpec& spec) {
  RandomStream rng(spec.seed);
  return draw_perturbed_plant(model, params, theta0, spec, rng);
}

PerturbedPlant draw_perturbed_plant(const model::Model& model,
                                    const model::Parameterization& params,
                                    const ParamVector& theta0, const PerturbationSpec& spec,
                                    RandomStream& rng) {
  const int nb = theta0.size();
  const double target_norm = spec.relative_norm * theta0.norm();
  PerturbedPlant out;
  for (int attempt = 0; attempt <= spec.max_redraws; ++attempt) {
    ParamVector d(nb);
    for (int k = 0; k < nb; ++k) {
      const double xi = rng.normal();
      d[k] = spec.direction == PerturbationDirection::ScaledGaussian ? theta0[k] * xi : xi;
    }
    const double dn = d.norm();
    if (!(dn > 0)) continue;
    out.theta = theta0 + (target_norm / dn) * d;
    const std::string why = physical_violation(model, params, theta0, out.theta);
    if (why.empty()) {
      out.physical = true;
      out.redraws = attempt;
      return out;
    }
    out.rejection = why;
  }
  out.redraws = spec.max_redraws;
  return out;
}

}  // namespace rpbc::campaign
