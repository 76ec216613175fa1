#include "spec/hip_offset.hpp"

#include <cmath>
#include <sstream>

#include "model/kinematics.hpp"
#include "spec/error.hpp"

namespace rpbc::spec {

namespace {

constexpr int kStrideSamples = 2000;

// The gaps of every point at every stride sample, as an affine function of the offset o of a
// prismatic joint: moving along the joint's axis translates everything beyond it by o times
// the axis (whose direction depends on the joints before it only), so
// gap(o) = gap(0) + o·(gap(1) − gap(0)) exactly up to rounding. Two kinematics passes per
// sample then serve every bisection step.
struct StrideGaps {
  std::vector<double> at_zero, slope;
  double lowest(double o) const {
    double lowest = INFINITY;
    for (std::size_t k = 0; k < at_zero.size(); ++k)
      lowest = std::min(lowest, at_zero[k] + o * slope[k]);
    return lowest;
  }
};

StrideGaps stride_gaps(const model::Model& m, const contact::Environment& env,
                       const reference::Reference& reference, int joint, double period) {
  StrideGaps out;
  model::Workspace ws(m);
  VectorN q(m.dof()), qd(m.dof()), qdd(m.dof());
  std::vector<double> g0(env.points.size()), g1(env.points.size());
  reference::Reference ref = reference;
  for (int s = 0; s < kStrideSamples; ++s) {
    for (const double o : {0.0, 1.0}) {
      ref.set_offset(joint, o);
      ref.evaluate(period * s / kStrideSamples, q, qd, qdd);
      model::update_kinematics(m, ws, q);
      contact::contact_gaps(m, ws, env, o == 0.0 ? g0.data() : g1.data());
    }
    for (std::size_t p = 0; p < g0.size(); ++p) {
      out.at_zero.push_back(g0[p]);
      out.slope.push_back(g1[p] - g0[p]);
    }
  }
  return out;
}

}  // namespace

double solve_preload_offset(const model::Model& m, const contact::Environment& env,
                            const reference::Reference& ref, int joint, double preload_m,
                            double period, const std::string& file, const std::string& pointer) {
  if (env.points.empty())
    throw UserError(file, pointer, "a preload needs contact points on a belt",
                    "give the offset directly with \"offset\"");
  if (m.joints[joint].type != model::JointType::Prismatic)
    throw UserError(file, pointer, "a preload offset needs a prismatic joint (the hip slide)",
                    "give the offset of joint \"" + m.joints[joint].name + "\" directly");
  const StrideGaps gaps = stride_gaps(m, env, ref, joint, period);
  double lo = -10.0, hi = 10.0;
  double g_lo = gaps.lowest(lo) + preload_m;
  double g_hi = gaps.lowest(hi) + preload_m;
  if (g_lo > 0 && g_hi < 0) {  // the slide's axis points down: raising o lowers the foot
    std::swap(lo, hi);
    std::swap(g_lo, g_hi);
  }
  if (!(g_lo < 0 && g_hi > 0)) {
    const std::string joint_name = "\"" + m.joints[joint].name + "\"";
    // Whether the slide moves the points at all tells a wrong joint from a wrong magnitude.
    if (!(std::abs(g_hi - g_lo) > 1e-9))
      throw UserError(file, pointer,
                      "no offset of joint " + joint_name +
                          " gives this preload: the joint does not raise the contact points",
                      "use the preload on the vertical hip joint, or give the offset directly");
    std::ostringstream os;
    os << "no offset of joint " << joint_name
       << " within ±10 m gives this preload: at offset 0 the stride's lowest contact point is "
       << gaps.lowest(0.0) << " m above the belt";
    throw UserError(file, pointer, os.str(),
                    "check the units of the gait's hip heights (m), the belt's surface height "
                    "and the contact points, or give the offset directly");
  }
  for (int it = 0; it < 200 && std::abs(hi - lo) > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double g = gaps.lowest(mid) + preload_m;
    (g < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<std::string> reference_contact_warnings(const model::Model& m,
                                                    const contact::Environment& env,
                                                    const reference::Reference& ref, double period,
                                                    double stance_fraction, bool preload_solved) {
  std::vector<std::string> warnings;
  model::Workspace ws(m);
  VectorN q(m.dof()), qd(m.dof()), qdd(m.dof());
  const std::size_t np = env.points.size();
  std::vector<double> gaps(np), deepest_stance(np, INFINITY), deepest_swing(np, INFINITY);
  for (int s = 0; s < kStrideSamples; ++s) {
    const double phase = static_cast<double>(s) / kStrideSamples;
    ref.evaluate(period * phase, q, qd, qdd);
    model::update_kinematics(m, ws, q);
    contact::contact_gaps(m, ws, env, gaps.data());
    for (std::size_t k = 0; k < np; ++k) {
      if (s == 0 && gaps[k] < 0) {
        std::ostringstream os;
        os << "contact point " << m.contact_points[env.points[k]].name
           << " starts inside the belt (" << -gaps[k] * 1000 << " mm deep at t = 0)";
        warnings.push_back(os.str());
      }
      // Mid-swing: away from both ends of the swing, where contact is not expected.
      const double swing_margin = 0.1 * (1 - stance_fraction);
      const bool mid_swing = phase > stance_fraction + swing_margin && phase < 1 - swing_margin;
      double& deepest = phase < stance_fraction ? deepest_stance[k] : deepest_swing[k];
      if (phase < stance_fraction || mid_swing) deepest = std::min(deepest, gaps[k]);
    }
  }
  for (std::size_t k = 0; k < np; ++k) {
    const std::string& name = m.contact_points[env.points[k]].name;
    if (deepest_swing[k] < 0) {
      std::ostringstream os;
      os << "contact point " << name << " scuffs the belt in mid-swing ("
         << -deepest_swing[k] * 1000 << " mm deep)"
         << (preload_solved ? ": the preload is too large" : "");
      warnings.push_back(os.str());
    }
    if (deepest_stance[k] >= 0) {
      std::ostringstream os;
      os << "contact point " << name << " never touches the belt in stance ("
         << deepest_stance[k] * 1000 << " mm above at best)"
         << (preload_solved ? ": the preload is too small"
                            : ": no joint's offset is solved from a preload (the paper's specs "
                              "give the hip \"offset\": {\"preload_m\": 0.032})");
      warnings.push_back(os.str());
    }
  }
  return warnings;
}

}  // namespace rpbc::spec
