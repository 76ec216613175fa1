#pragma once
// The mixed robust tracking/impedance controller of paper Section II.
#include <array>
#include <optional>
#include <vector>

#include "control/impedance.hpp"
#include "control/impedance_schedule.hpp"
#include "control/robust_term.hpp"
#include "model/parameters.hpp"
#include "model/workspace.hpp"

namespace rpbc::control {

// Which measured interaction torque the control law feeds through. The paper's Eq. 4 writes
// +T_I (only the impedance-controlled rows); its Eq. 11 holds only when the whole measured
// T_e is compensated, so Full is the default.
enum class ForceFeedthrough { Full, ImpedanceJoints };

struct ControllerConfig {
  std::vector<int> impedance_joints;    // joint indices of the IC set, in joint order
  VectorN K;                            // diag K, per joint
  VectorN Lambda;                       // diag Λ = diag(Λ_M, Λ_I), per joint
  std::vector<TargetImpedance> target;  // per IC joint
  VectorN A;                            // diag A (Hurwitz: every entry < 0), per IC joint
  RobustLaw law = RobustLaw::Deadzone;
  double rho = 0;        // bound on ‖Θ − Θ₀‖ (base parameters)
  double epsilon = 100;  // deadzone width on ‖Yᵀr‖
  // Switching law only: δΘ is evaluated every switching_hold_s seconds and held in between
  // (a sampled implementation; the exact law's chattering at r = 0 would stall any
  // error-controlled integrator). 0 evaluates it continuously.
  double switching_hold_s = 1e-5;
  ForceFeedthrough feedthrough = ForceFeedthrough::Full;
};

// Immutable controller: configuration, derived gains and the nominal model estimate Θ₀.
struct Controller {
  ControllerConfig config;
  CompensatorGains gains;
  std::vector<int> ic_slot;  // per joint: index into the IC arrays, or -1 for an MC joint
  ParamVector theta0;        // nominal base parameters Θ₀
  // Target impedance per gait phase; without one, config.target holds at all times.
  std::optional<ImpedanceSchedule> schedule;
};

Controller make_controller(const ControllerConfig& config, int dof, const ParamVector& theta0);

// Everything the law computes at one instant (kept for outputs and metrics).
struct ControlSignals {
  VectorN tracking_error, tracking_error_rate;  // q̃, q̃̇
  VectorN v, a, r;                              // paper Eqs. 5–10
  VectorN compensator_rate;                     // ż (Eq. 3), per IC joint
  VectorN u;                                    // control torque (Eq. 4)
  ParamVector Ytr, delta_theta;                 // Yᵀr and δΘ (base parameters)
  double Ytr_norm = 0;
  bool in_deadzone = false;
  // Diagnostics, filled only when asked (not needed to integrate): the base regressor and the
  // robust term's torque Y·δΘ.
  bool want_regressor = false;  // set to also form Y (inspection, tests)
  RegressorMatrix Y_std, Y;
  VectorN robust_torque;
  // Scratch for the O(n) path.
  ParamVector Ytr_std, pi_hat;
  // A scheduled controller's target at the current instant, its rate, and the gains they give
  // (update_scheduled_gains); F_r_rate = d/dt I⁻¹ enters a = v̇.
  std::array<TargetImpedance, kMaxDof> target_now, target_rate;
  CompensatorGains scheduled_gains;
  VectorN F_r_rate;
};

// A scheduled controller: the target impedance and compensator gains at time t.
void update_scheduled_gains(const Controller& controller, const ScheduleState& state, double t,
                            ControlSignals& signals);

// Evaluates the law at (q, q̇, z) with the measured T_e and reference (q_d, q̇_d, q̈_d). Needs
// update_kinematics(model, ws, q), and update_scheduled_gains first for a scheduled controller.
void evaluate_control_law(const model::Model& model, const model::Parameterization& params,
                          const Controller& controller, model::Workspace& ws, const VectorN& q,
                          const VectorN& qd, const VectorN& z, const VectorN& T_e,
                          const VectorN& q_d, const VectorN& qd_d, const VectorN& qdd_d,
                          ControlSignals& out, const ParamVector* held_delta_theta = nullptr,
                          bool diagnostics = false);

// V = ½ rᵀ M r + q̃_MCᵀ Λ K q̃_MC (the paper's Lyapunov function), with M the plant's.
double lyapunov_function(const Controller& controller, const MatrixN& M, const ControlSignals& s);

}  // namespace rpbc::control
