#include "spec/contact_consistent_hip.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model/kinematics.hpp"
#include "spec/error.hpp"

namespace rpbc::spec {

namespace {

// 6u⁵ − 15u⁴ + 10u³: 0 → 1 on [0, 1] with zero first and second derivatives at both ends.
double smootherstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (u * (6 * u - 15) + 10);
}

// −σ·ln Σ exp(−g_k/σ): a smooth lower bound of min_k g_k, within σ·ln(n) of it.
double smooth_min(const std::vector<double>& g, double sigma) {
  const double lowest = *std::min_element(g.begin(), g.end());
  double sum = 0;
  for (const double x : g) sum += std::exp(-(x - lowest) / sigma);
  return lowest - sigma * std::log(sum);
}

std::string number(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

double stance_weight(double phase, double stance_end, double blend) {
  phase -= std::floor(phase);
  if (phase >= stance_end) return 0.0;                    // swing
  if (phase < blend) return smootherstep(phase / blend);  // loading response
  if (phase > stance_end - blend) return smootherstep((stance_end - phase) / blend);  // pre-swing
  return 1.0;
}

ContactConsistentHip contact_consistent_hip(const model::Model& m, const contact::Environment& env,
                                            const reference::Reference& ref, int joint,
                                            const ContactConsistentOptions& o,
                                            const std::string& file, const std::string& pointer) {
  if (env.points.empty())
    throw UserError(file, pointer, "the contact-consistent hip needs contact points on a belt",
                    "add a belt environment with contact points, or remove \"contact_consistent\"");
  if (m.joints[joint].type != model::JointType::Prismatic)
    throw UserError(file, pointer,
                    "the contact-consistent hip needs a prismatic joint (the hip slide); joint \"" +
                        m.joints[joint].name + "\" is revolute",
                    "put \"contact_consistent\" on the hip slide's reference");
  if (joint != 0)
    throw UserError(file, pointer,
                    "the contact-consistent hip needs the model's first joint (the hip slide), "
                    "not joint \"" +
                        m.joints[joint].name + "\"",
                    "put \"contact_consistent\" on joint \"" + m.joints[0].name + "\"'s reference");
  if (!(o.blend > 0 && 2 * o.blend <= o.stance_end))
    throw UserError(file, pointer + "/blend",
                    "the two joins of " + number(o.blend) +
                        " of the stride each do not fit in the stance of " + number(o.stance_end),
                    "use a blend of at most half the stance (stance_end / 2)");

  ContactConsistentHip out;
  const int n = o.samples;
  const std::size_t np = env.points.size();
  model::Workspace ws(m);
  VectorN q(m.dof()), qd(m.dof()), qdd(m.dof());
  std::vector<double> g0(np), g1(np);
  // Per sample, in heights z = slope·q1 along the belt normal: the lowest gap at q1 = 0
  // (smoothed at foot flat, and exact) and the hip-height shape.
  std::vector<double> low_smooth, low_exact, shape;
  for (int s = 0; s < n; ++s) {
    const double phase = static_cast<double>(s) / n;
    const double t = phase * o.period_s;
    ref.evaluate(t, q, qd, qdd);
    // Every point lies beyond the slide, so gap(q1) = gap(0) + q1·slope exactly up to rounding,
    // with one slope (the slide's axis · the belt normal) for all points: the idea of the
    // preload bisection's StrideGaps (hip_offset.cpp), solved here in closed form per sample.
    q[joint] = 0.0;
    model::update_kinematics(m, ws, q);
    contact::contact_gaps(m, ws, env, g0.data());
    q[joint] = 1.0;
    model::update_kinematics(m, ws, q);
    contact::contact_gaps(m, ws, env, g1.data());
    const double slope = g1[0] - g0[0];
    for (std::size_t k = 0; k < np; ++k)
      if (!(std::abs(slope) > 1e-6) || std::abs((g1[k] - g0[k]) - slope) > 1e-9)
        throw UserError(file, pointer,
                        "joint \"" + m.joints[joint].name +
                            "\" does not raise the contact points: its axis is parallel to the "
                            "belt",
                        "use the vertical hip slide, or remove \"contact_consistent\"");
    out.gap_slope = slope;
    double h, hd, hdd;
    ref.mean_removed(joint, t, h, hd, hdd);  // scale·(h − mean(h))
    out.phase.push_back(phase);
    out.weight.push_back(stance_weight(phase, o.stance_end, o.blend));
    low_smooth.push_back(smooth_min(g0, kFootFlatRounding_m));
    low_exact.push_back(*std::min_element(g0.begin(), g0.end()));
    shape.push_back(slope * h);
  }
  const double slope = out.gap_slope;

  // Stance: the lowest contact point at depth δ, z_st = −δ − min_k gap_k(q1 = 0).
  std::vector<double> z_stance(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < z_stance.size(); ++i) z_stance[i] = -o.preload_m - low_smooth[i];

  // Swing: the hip-height shape plus one offset. Matching: the stance solution's mismatch at
  // heel contact and at toe-off, averaged (the joins take up the rest); raised where that would
  // bring a point closer to the belt than the clearance anywhere in the swing.
  const auto toe_off = std::min(static_cast<std::size_t>(std::ceil(o.stance_end * n)),
                                static_cast<std::size_t>(n - 1));
  const double z_match = 0.5 * ((z_stance[0] - shape[0]) + (z_stance[toe_off] - shape[toe_off]));
  double z_clear = -INFINITY;
  for (std::size_t i = toe_off; i < z_stance.size(); ++i)
    z_clear = std::max(z_clear, o.swing_clearance_m - low_exact[i] - shape[i]);
  const double z_swing = std::max(z_match, z_clear);
  out.matching_offset = z_match / slope;
  out.clearing_offset = z_clear / slope;
  out.swing_offset = z_swing / slope;

  for (std::size_t i = 0; i < z_stance.size(); ++i) {
    const double zw = shape[i] + z_swing;
    out.stance.push_back(z_stance[i] / slope);
    out.swing.push_back(zw / slope);
    out.samples.push_back((zw + out.weight[i] * (z_stance[i] - zw)) / slope);
  }

  // Fourier-fitted like the other channels (the spec's harmonics), so q1_d and its derivatives
  // are one periodic function.
  out.series = reference::fit_fourier_series(out.phase, out.samples, o.harmonics, o.period_s);
  out.fitted_depth_min = INFINITY;
  out.fitted_depth_max = -INFINITY;
  for (std::size_t i = 0; i < out.samples.size(); ++i) {
    const double fitted = out.series.value(out.phase[i] * o.period_s);
    out.fit_max_error = std::max(out.fit_max_error, std::abs(fitted - out.samples[i]));
    if (out.weight[i] == 1.0) {
      const double depth = -(low_exact[i] + slope * fitted);
      out.fitted_depth_min = std::min(out.fitted_depth_min, depth);
      out.fitted_depth_max = std::max(out.fitted_depth_max, depth);
    }
  }
  return out;
}

}  // namespace rpbc::spec
