#pragma once
// The uncertainty a Monte Carlo campaign samples (spec block /campaign): how plant parameters
// and the environment differ from the controller's nominal model. Plain data, built from the
// spec by spec/campaign_loader.hpp.
#include "campaign/perturbation.hpp"

namespace rpbc::campaign {

enum class PerturbationModel {
  Paper,  // Θ = Θ₀ + Θ̃, ‖Θ̃‖ = p‖Θ₀‖ exactly, random direction (paper Section IV)
  Base,      // each base parameter independently: Θ_k = Θ₀_k (1 + p ξ_k)
  Physical,  // masses, COM, second moments of mass, friction, spring stiffness, each (1 + p ξ),
             // spring rest positions + p ξ·(1 rad or 0.1 m); Θ follows
};

enum class Distribution {
  Uniform,   // ξ uniform in (−1, 1): a relative deviation within ±p
  Gaussian,  // ξ standard normal: a relative deviation with standard deviation p
};

// Which physical parameters the Physical model perturbs. `spring` (joint spring stiffness and
// rest position) has no switch in the experiment spec yet: declared springs are always
// perturbed there.
struct PhysicalSelection {
  bool mass = true, com = true, inertia = true, friction = true, spring = true;
};

// Relative, uniform ±p perturbations of the belt (0: not perturbed).
struct EnvironmentUncertainty {
  double stiffness_relative = 0;
  double friction_relative = 0;
  double belt_speed_relative = 0;
};

struct Uncertainty {
  PerturbationModel model = PerturbationModel::Paper;
  double relative = 0.1;                                                    // p
  PerturbationDirection direction = PerturbationDirection::ScaledGaussian;  // Paper only
  Distribution distribution = Distribution::Uniform;                        // Base, Physical
  PhysicalSelection physical;
  int max_redraws = 1000;  // non-physical draws rejected per sample before it fails
  EnvironmentUncertainty environment;
};

}  // namespace rpbc::campaign
