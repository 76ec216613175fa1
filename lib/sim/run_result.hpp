#pragma once
// What one closed-loop run produced: its status and every summary metric (issue: simulate
// outputs). Plain data; summary_json.hpp turns it into summary.json.
#include <string>
#include <vector>

#include "sim/ode_integrator.hpp"

namespace rpbc::sim {

struct JointMetrics {
  std::string name;
  bool impedance_controlled = false;
  double peak_square_error = 0;  // max_t q̃², the paper's metric [rad² or m²]
  double rms_error = 0;
  double max_abs_error = 0;
  double max_abs_torque = 0;          // max_t |u| [N·m or N]
  double torque_total_variation = 0;  // Σ |u(t_k) − u(t_{k−1})| over output samples: chattering
  // After the start transient (t ≥ impedance_fit_start_s): the ultimate bounds max |q̃| and
  // max |r| (r of Eqs. 7, 10), and the share of samples where the actuator saturated.
  double ultimate_abs_error = 0;
  double ultimate_abs_r = 0;
  double saturation_fraction = 0;
  double energy_consumed_J = 0;     // ∫ max(0, u q̇) dt of this joint's actuator
  double energy_regenerated_J = 0;  // ∫ max(0, −u q̇) dt
};

struct ContactMetrics {
  std::string name;
  double peak_normal_force_N = 0;
  double peak_tangential_force_N = 0;  // max |F_x|
  int touchdowns = 0;
  int liftoffs = 0;
};

// Target impedance against the one attained: (I, b, k) fitted by least squares to
// I q̃̈ + b q̃̇ + k q̃ = w − T_I (w = f + k q₀, the target's offsets) over the samples at
// t ≥ impedance_fit_start_s.
// A scheduled controller has one fit per joint and phase, over the samples outside transitions.
struct ImpedanceFit {
  std::string joint;
  std::string phase;             // empty without a schedule
  double target[3] = {0, 0, 0};  // I, b, k
  // NaN after a run that could not fit them (identifiable false); 0 in a skeleton result.
  double attained[3] = {0, 0, 0};
  double relative_error[3] = {0, 0, 0};
  double fit_residual_rms = 0;  // N·m
  int samples = 0;
  // False for a law without a target impedance, fewer than 10 samples after the start
  // transient, or a T_I that never excited the joint.
  bool identifiable = false;
};

struct RunResult {
  bool ok = true;
  std::string status = "ok";  // "ok", "failed", or "cancelled" (stopped from outside)
  std::string reason;         // why a run failed: what, when, where
  // A failed run's category, for counting failures: "too_much_work", "non_finite",
  // "solver_error", "non_finite_state", "diverged"; empty when ok.
  std::string failure;
  double end_time_s = 0;
  std::vector<JointMetrics> joints;
  std::vector<ContactMetrics> contacts;
  std::vector<ImpedanceFit> impedance;
  double energy_consumed_J = 0;     // ∫ Σ_j max(0, u_j q̇_j) dt
  double energy_regenerated_J = 0;  // ∫ Σ_j max(0, −u_j q̇_j) dt
  double peak_power_W = 0;          // max_t Σ_j u_j q̇_j
  double lyapunov_initial = 0, lyapunov_final = 0, lyapunov_max = 0;
  double lyapunov_max_increase = 0;  // largest V(t_k) − V(t_{k−1}) between output samples
  double deadzone_fraction = 0;      // share of samples with ‖Yᵀr‖ ≤ ε
  double max_Ytr_norm = 0;
  double max_robust_torque = 0;  // max_t ‖Y δΘ‖∞ [N·m]
  double min_mass_matrix_eigenvalue = 0;
  double max_kinetic_energy_J = 0;  // max over output samples of ½ q̇ᵀ M q̇ (plant)
  long phase_changes = 0;  // scheduled controllers: changes of phase between output samples
  long samples = 0;
  OdeStatistics solver;
  long control_steps = 0;  // a digital controller's samples
  // Wall time inside its control law, summed over the steps [ns] (manifest only).
  double control_law_time_ns = 0;
  double wall_time_s = 0;  // not deterministic: reported in the manifest, not the summary
  std::vector<std::string> warnings;
};

}  // namespace rpbc::sim
