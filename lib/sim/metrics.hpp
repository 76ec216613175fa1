#pragma once
// Accumulates the summary metrics of a run from its output samples.
#include <Eigen/Core>
#include <vector>

#include "sim/closed_loop.hpp"
#include "sim/run_result.hpp"

namespace rpbc::sim {

class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(const Experiment& experiment);

  // Records the sample at time t; ws holds the closed loop evaluated at (t, x), with V and the
  // plant's kinetic energy ½ q̇ᵀM q̇ [J] computed from it.
  void add_sample(const Experiment& experiment, const ClosedLoopWorkspace& ws, double t,
                  double lyapunov, double kinetic_energy_J);
  void add_contact_event(int point, int direction);  // direction −1 touchdown, +1 lift-off
  void finish(const Experiment& experiment, RunResult& result) const;

  // The result of a run that never started (a Monte Carlo sample with no physical plant): every
  // metric NaN (null in summary.json), the targets set, status "failed" with `failure` and
  // `reason`.
  static RunResult never_run(const Experiment& experiment, const std::string& failure,
                             const std::string& reason);

 private:
  RunResult partial_;
  std::vector<double> sum_square_error_;
  VectorN previous_joint_power_;
  VectorN previous_u_;
  double previous_t_ = 0, previous_power_pos_ = 0, previous_power_neg_ = 0, previous_V_ = 0;
  long deadzone_samples_ = 0;
  std::vector<long> saturated_samples_;  // per joint
  long ultimate_samples_ = 0;            // samples after the start transient
  int previous_phase_ = -1;
  bool first_ = true;
  // Normal equations of the impedance fit, per (phase, IC joint) at phase·m + joint:
  // φ = (q̃̈, q̃̇, q̃), y = w − T_I with the target's offset w = f + k q₀.
  std::vector<Eigen::Matrix3d> fit_AtA_;
  std::vector<Eigen::Vector3d> fit_Aty_;
  std::vector<double> fit_yty_;
  std::vector<int> fit_samples_;
};

}  // namespace rpbc::sim
