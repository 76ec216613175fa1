#pragma once
// Plant parameter perturbations as in the paper's study (Section IV): Θ = Θ₀ + Θ̃ with
// ‖Θ̃‖ = p·‖Θ₀‖ exactly, in a seeded random direction, redrawn while the plant is not physical.
#include <cstdint>
#include <string>

#include "campaign/random.hpp"
#include "model/chain.hpp"
#include "model/parameters.hpp"

namespace rpbc::campaign {

enum class PerturbationDirection {
  ScaledGaussian,  // Θ̃ᵢ ∝ Θ₀ᵢ ξᵢ, ξ ~ N(0, 1): relative to each parameter, zeros stay zero
  Sphere,          // Θ̃/‖Θ̃‖ uniform on the unit sphere (the literal reading of the paper)
};

struct PerturbationSpec {
  PerturbationDirection direction = PerturbationDirection::ScaledGaussian;
  double relative_norm = 0.1;  // p
  std::uint64_t seed = 1;
  int max_redraws = 1000;
};

struct PerturbedPlant {
  ParamVector theta;      // Θ
  int redraws = 0;        // non-physical draws rejected before this one
  bool physical = false;  // false only when max_redraws was exhausted
  std::string rejection;  // why the last rejected draw was not physical
};

// Physical plausibility of base parameters Θ: friction coefficients and spring stiffnesses
// non-negative, lumped
// masses and diagonal inertias that are positive in Θ₀ stay positive, and M(q) positive
// definite at 64 fixed pseudo-random configurations. Returns "" or the reason.
std::string physical_violation(const model::Model& model, const model::Parameterization& params,
                               const ParamVector& theta0, const ParamVector& theta);

// Draws from RandomStream(spec.seed).
PerturbedPlant draw_perturbed_plant(const model::Model& model,
                                    const model::Parameterization& params,
                                    const ParamVector& theta0, const PerturbationSpec& spec);
// Draws from `rng` (spec.seed unused), as a campaign sample does from its own stream.
PerturbedPlant draw_perturbed_plant(const model::Model& model,
                                    const model::Parameterization& params,
                                    const ParamVector& theta0, const PerturbationSpec& spec,
                                    RandomStream& rng);

}  // namespace rpbc::campaign
