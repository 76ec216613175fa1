#include "campaign/sample_draw.hpp"

#include <cmath>

#include "campaign/random.hpp"

namespace rpbc::campaign {

namespace {

enum class PhysicalKind { Mass, Com, SecondMoment, Viscous, Coulomb, SpringStiffness, SpringRest };

// A spring's rest position is perturbed absolutely (its nominal value is often 0): by
// p·ξ·scale with this scale, so p = 0.1 moves a revolute rest by up to ±0.1 rad (5.7°) and a
// prismatic one by up to ±10 mm.
constexpr double kSpringRestScaleRevolute_rad = 1.0;
constexpr double kSpringRestScalePrismatic_m = 0.1;

struct PhysicalFactor {
  int joint;
  PhysicalKind kind;
  int axis;  // x, y, z for Com and SecondMoment
};

// Σ = ½ tr(I)·1 − I: the body's second moments of mass about its COM. Σ ⪰ 0 is exactly
// physical consistency (it implies the triangle inequality), and I = tr(Σ)·1 − Σ.
Mat3 second_moments(const Mat3& I_com) {
  return 0.5 * I_com.trace() * Mat3::Identity() - I_com;
}

// The physical parameters that are perturbed: only those with a nominal value, since a
// relative deviation of zero is zero.
std::vector<PhysicalFactor> physical_factors(const model::Model& m, const PhysicalSelection& s) {
  std::vector<PhysicalFactor> out;
  for (int j = 0; j < m.dof(); ++j) {
    const auto& b = m.bodies[j];
    if (s.mass && b.mass > 0) out.push_back({j, PhysicalKind::Mass, 0});
    if (s.com)
      for (int k = 0; k < 3; ++k)
        if (b.com[k] != 0) out.push_back({j, PhysicalKind::Com, k});
    if (s.inertia) {
      const Mat3 sigma = second_moments(b.inertia_about_com);
      for (int k = 0; k < 3; ++k)
        if (sigma(k, k) > 0) out.push_back({j, PhysicalKind::SecondMoment, k});
    }
    const auto& f = m.friction[j];
    if (s.friction && f.has_viscous && f.viscous != 0) out.push_back({j, PhysicalKind::Viscous, 0});
    if (s.friction && f.has_coulomb && f.coulomb != 0) out.push_back({j, PhysicalKind::Coulomb, 0});
  }
  // Springs after every body and friction factor: the factor list, and so the draws, of a
  // model without springs are what they were before springs existed.
  if (s.spring) {
    for (int j = 0; j < m.dof() && j < static_cast<int>(m.springs.size()); ++j) {
      const auto& sp = m.springs[j];
      if (!sp.present || sp.stiffness == 0) continue;  // a zero spring has no rest to move
      out.push_back({j, PhysicalKind::SpringStiffness, 0});
      out.push_back({j, PhysicalKind::SpringRest, 0});
    }
  }
  return out;
}

std::string physical_factor_name(const model::Model& m, const PhysicalFactor& f) {
  static const char* axes[] = {"x", "y", "z"};
  const std::string& joint = m.joints[f.joint].name;
  switch (f.kind) {
    case PhysicalKind::Mass:
      return joint + "/mass";
    case PhysicalKind::Com:
      return joint + "/com_" + axes[f.axis];
    case PhysicalKind::SecondMoment:
      return joint + "/second_moment_" + axes[f.axis];
    case PhysicalKind::Viscous:
      return joint + "/viscous";
    case PhysicalKind::SpringStiffness:
      return joint + "/spring_stiffness";
    case PhysicalKind::SpringRest:
      return joint + "/spring_rest";
    default:
      return joint + "/coulomb";
  }
}

double draw_relative(RandomStream& rng, Distribution d, double p) {
  return p * (d == Distribution::Uniform ? rng.symmetric_uniform() : rng.normal());
}

// Applies relative deviations to a copy of the model; returns "" or why it is not physical.
std::string perturb_physical(const std::vector<PhysicalFactor>& factors,
                             const std::vector<double>& delta, model::Model& m) {
  std::vector<Vec3> sigma_scale(m.dof(), Vec3::Ones());
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const auto& f = factors[i];
    const double scale = 1.0 + delta[i];
    auto& b = m.bodies[f.joint];
    switch (f.kind) {
      case PhysicalKind::Mass:
        if (!(scale > 0)) return "non-positive mass of " + m.joints[f.joint].name;
        b.mass *= scale;
        break;
      case PhysicalKind::Com:
        b.com[f.axis] *= scale;
        break;
      case PhysicalKind::SecondMoment:
        if (!(scale > 0)) return "negative second moment of " + m.joints[f.joint].name;
        sigma_scale[f.joint][f.axis] = std::sqrt(scale);
        break;
      case PhysicalKind::Viscous:
        if (!(scale >= 0)) return "negative viscous friction at " + m.joints[f.joint].name;
        m.friction[f.joint].viscous *= scale;
        break;
      case PhysicalKind::Coulomb:
        if (!(scale >= 0)) return "negative Coulomb friction at " + m.joints[f.joint].name;
        m.friction[f.joint].coulomb *= scale;
        break;
      case PhysicalKind::SpringStiffness:
        if (!(scale >= 0)) return "negative spring stiffness at " + m.joints[f.joint].name;
        m.springs[f.joint].stiffness *= scale;
        break;
      case PhysicalKind::SpringRest:
        m.springs[f.joint].rest += delta[i] * (m.joints[f.joint].type == model::JointType::Revolute
                                                   ? kSpringRestScaleRevolute_rad
                                                   : kSpringRestScalePrismatic_m);
        break;
    }
  }
  for (int j = 0; j < m.dof(); ++j) {
    // Σ' = S Σ S stays positive semidefinite, so I' = tr(Σ')·1 − Σ' is a rigid body's.
    const Eigen::DiagonalMatrix<double, 3> S(sigma_scale[j]);
    const Mat3 sigma = S * second_moments(m.bodies[j].inertia_about_com) * S;
    m.bodies[j].inertia_about_com = sigma.trace() * Mat3::Identity() - sigma;
  }
  return "";
}

void draw_physical(const sim::Experiment& base, const Uncertainty& u, const ParamVector& theta0,
                   RandomStream& rng, SampleDraw& out) {
  const auto factors = physical_factors(base.model, u.physical);
  std::vector<double> delta(factors.size());
  for (int attempt = 0; attempt <= u.max_redraws; ++attempt) {
    for (auto& d : delta) d = draw_relative(rng, u.distribution, u.relative);
    model::Model m = base.model;
    std::string why = perturb_physical(factors, delta, m);
    if (why.empty()) {
      const ParamVector pi = model::standard_parameters(m, base.params.layout);
      const ParamVector theta = model::base_from_standard(base.params.base, pi);
      why = physical_violation(base.model, base.params, theta0, theta);
      if (why.empty()) {
        out.physical = true;
        out.redraws = attempt;
        out.plant = {theta, pi};
        out.factors = delta;
        return;
      }
    }
    out.rejection = why;
  }
  out.redraws = u.max_redraws;
}

void draw_base(const sim::Experiment& base, const Uncertainty& u, const ParamVector& theta0,
               RandomStream& rng, SampleDraw& out) {
  ParamVector theta;
  if (u.model == PerturbationModel::Paper) {
    PerturbationSpec ps;
    ps.direction = u.direction;
    ps.relative_norm = u.relative;
    ps.max_redraws = u.max_redraws;
    const PerturbedPlant drawn = draw_perturbed_plant(base.model, base.params, theta0, ps, rng);
    out.physical = drawn.physical;
    out.redraws = drawn.redraws;
    out.rejection = drawn.rejection;
    theta = drawn.theta;
  } else {
    for (int attempt = 0; attempt <= u.max_redraws; ++attempt) {
      theta = theta0;
      for (int k = 0; k < theta.size(); ++k)
        theta[k] *= 1.0 + draw_relative(rng, u.distribution, u.relative);
      const std::string why = physical_violation(base.model, base.params, theta0, theta);
      if (why.empty()) {
        out.physical = true;
        out.redraws = attempt;
        break;
      }
      out.rejection = why;
      out.redraws = u.max_redraws;
    }
  }
  if (!out.physical) return;
  out.plant = {theta, model::standard_from_base(base.params.base, base.params.layout, theta)};
  const double norm0 = theta0.norm();
  for (int k = 0; k < theta.size(); ++k) {
    const double scale = theta0[k] != 0 ? std::abs(theta0[k]) : norm0;
    out.factors.push_back((theta[k] - theta0[k]) / scale);
  }
}

}  // namespace

std::vector<std::string> factor_names(const sim::Experiment& base, const Uncertainty& u) {
  std::vector<std::string> names;
  if (u.model == PerturbationModel::Physical) {
    for (const auto& f : physical_factors(base.model, u.physical))
      names.push_back(physical_factor_name(base.model, f));
  } else {
    for (const auto& b : base.params.base.names) names.push_back("theta/" + b);
  }
  if (u.environment.stiffness_relative > 0) names.push_back("environment/stiffness");
  if (u.environment.friction_relative > 0) names.push_back("environment/friction");
  if (u.environment.belt_speed_relative > 0) names.push_back("environment/belt_speed");
  return names;
}

SampleDraw draw_sample(const sim::Experiment& base, const Uncertainty& u, std::uint64_t master_seed,
                       long index) {
  SampleDraw out;
  out.index = index;
  out.seed = RandomStream::sample_seed(master_seed, static_cast<std::uint64_t>(index));
  out.belt = base.environment.belt;
  RandomStream rng(out.seed);
  const ParamVector theta0 = base.controller.theta0;
  if (u.model == PerturbationModel::Physical)
    draw_physical(base, u, theta0, rng, out);
  else
    draw_base(base, u, theta0, rng, out);
  if (!out.physical) return out;
  // The environment after the plant, from the same stream, uniform within ±p each.
  const auto& env = u.environment;
  auto perturb = [&](double p, double& value) {
    const double d = p * rng.symmetric_uniform();
    value *= 1.0 + d;
    out.factors.push_back(d);
  };
  if (env.stiffness_relative > 0) perturb(env.stiffness_relative, out.belt.stiffness_N_per_m);
  if (env.friction_relative > 0) perturb(env.friction_relative, out.belt.friction_coefficient);
  if (env.belt_speed_relative > 0) perturb(env.belt_speed_relative, out.belt.belt_speed_m_per_s);
  return out;
}

sim::Experiment sample_experiment(const sim::Experiment& base, const SampleDraw& draw) {
  sim::Experiment e = base;
  e.plant = draw.plant;
  e.environment.belt = draw.belt;
  // Each sample's sensor noise is its own stream, a function of (noise seed, index) alone.
  // (Domain-separated from the plant's stream, which a noise seed equal to the campaign's
  // would otherwise repeat.)
  e.digital.noise_seed =
      RandomStream::sample_seed(base.digital.noise_seed ^ 0x6E6F6973655F7264ULL, draw.index);
  return e;
}

}  // namespace rpbc::campaign
