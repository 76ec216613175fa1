#pragma once
// The contact-consistent hip reference (model card "Reference gait", the option that is not the
// default): through the data's stance (heel contact at phase 0 to toe-off) q1_d follows the
// stance-leg kinematics so that the lowest contact point stays at depth δ; in swing it follows
// h(t) − mean(h) plus a matching offset; the two are joined C² at both ends and the result is
// Fourier-fitted like every other channel, so q1_d, q̇1_d, q̈1_d stay exact derivatives of one
// function.
//
// The joins lie inside stance, where the gait data has its double support: weight acceptance
// over [0, blend] (loading response) and unloading over [stance_end − blend, stance_end]
// (pre-swing); the swing [stance_end, 1) is the hip-height shape itself.
#include <string>
#include <vector>

#include "contact/belt.hpp"
#include "model/chain.hpp"
#include "reference/fourier_series.hpp"
#include "reference/trajectory.hpp"

namespace rpbc::spec {

// Rounding of the lowest-point minimum where the lowest point changes (heel to toe at foot
// flat): a log-sum-exp minimum with this length keeps the stance segment C² there and holds the
// points at most σ·ln(points) shallower than δ (0.69 mm for heel and toe), never deeper.
inline constexpr double kFootFlatRounding_m = 1e-3;

struct ContactConsistentOptions {
  double preload_m = 0.032;          // δ: depth of the lowest contact point in stance
  double stance_end = 0.61;          // toe-off, as a stride fraction; stance starts at phase 0
  double blend = 0.10;               // width of each C² join, inside stance
  double swing_clearance_m = 0.005;  // the swing keeps every point at least this far above
  int harmonics = 8;
  double period_s = 1.1;
  int samples = 2000;  // dense stride samples for the solve and the fit
};

// The pre-fit samples and the fit, kept for reports and tests. Heights are q1 [m].
struct ContactConsistentHip {
  std::vector<double> phase;    // i / samples, i = 0 .. samples−1
  std::vector<double> stance;   // q1 putting the lowest contact point at depth δ
  std::vector<double> swing;    // scale·(h − mean(h)) + swing_offset
  std::vector<double> weight;   // stance weight of the join: 0 in swing, 1 in mid-stance, C²
  std::vector<double> samples;  // swing + weight·(stance − swing): the signal that is fitted
  double swing_offset = 0;
  double matching_offset = 0;  // the swing offset that matches the stance at both joins on average
  double clearing_offset = 0;  // the least swing offset that keeps swing_clearance_m
  // ∂gap/∂q1, the same for every point (a rigid translation along the slide's axis).
  double gap_slope = 0;
  reference::FourierSeries series;  // fit of `samples` with options.harmonics harmonics
  double fit_max_error = 0;         // max |series − samples| over the samples [m]
  // Depth of the lowest contact point with the fitted series over [blend, stance_end − blend],
  // where the samples hold it at δ (up to the foot-flat rounding) [m].
  double fitted_depth_min = 0, fitted_depth_max = 0;
};

// The C² stance weight at stride phase φ (any real φ; period 1): 0 on [stance_end, 1], 1 on
// [blend, stance_end − blend], and the quintic smootherstep 6u⁵ − 15u⁴ + 10u³ across each join,
// whose first two derivatives vanish at both ends of the join.
double stance_weight(double phase, double stance_end, double blend);

// Builds the contact-consistent hip channel's samples and fit. `reference` holds the channels of
// every joint (the hip's only for its mean-removed shape). `joint` must be the model's first
// joint, prismatic, with a component along the belt normal. UserErrors name `file` and
// `pointer` (the "contact_consistent" block).
ContactConsistentHip contact_consistent_hip(const model::Model& model,
                                            const contact::Environment& env,
                                            const reference::Reference& reference, int joint,
                                            const ContactConsistentOptions& options,
                                            const std::string& file, const std::string& pointer);

}  // namespace rpbc::spec
