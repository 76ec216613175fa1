#pragma once
// Drawing sample i of a campaign: its plant (Θ and a standard π with the same dynamics) and
// its environment, from the random stream of (master seed, i) alone. The same draw serves
// `rpbc montecarlo` and `rpbc simulate --sample i`, so a replayed sample is the same plant.
#include <cstdint>
#include <string>
#include <vector>

#include "campaign/uncertainty.hpp"
#include "sim/experiment.hpp"

namespace rpbc::campaign {

struct SampleDraw {
  long index = 0;
  std::uint64_t seed = 0;  // RandomStream::sample_seed(master, index)
  bool physical = false;   // false: max_redraws exhausted; the sample fails
  int redraws = 0;         // non-physical draws rejected before the accepted one
  std::string rejection;   // why the last rejected draw was not physical
  sim::Plant plant;
  contact::BeltParameters belt;
  // Relative deviation of each sensitivity factor (factor_names order), e.g. Θ_k/Θ₀_k − 1.
  std::vector<double> factors;
};

// The perturbed quantities, as "theta/<base parameter>" (Paper, Base), "<joint>/mass",
// "<joint>/com_x", "<joint>/second_moment_x", "<joint>/viscous" (Physical), then
// "environment/stiffness", "environment/friction", "environment/belt_speed" when perturbed.
std::vector<std::string> factor_names(const sim::Experiment& base, const Uncertainty& u);

SampleDraw draw_sample(const sim::Experiment& base, const Uncertainty& u, std::uint64_t master_seed,
                       long index);

// The nominal experiment with the sample's plant and belt.
sim::Experiment sample_experiment(const sim::Experiment& base, const SampleDraw& draw);

}  // namespace rpbc::campaign
