#pragma once
// The mixed robust tracking/impedance controller of paper Section II, and the controllers it is
// compared with (issue 6; docs/controllers.md): the same robot, reference and sensing, one
// law selected per experiment.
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

// Which control law closes the loop.
enum class ControllerKind {
  RobustPassivity,       // paper Eq. 4 with δΘ by the robust law (Eq. 13)
  Passivity,             // paper Eq. 4 with δΘ = 0: the non-robust passivity-based law
  ComputedTorque,        // inverse dynamics with Θ₀, PD on the error
  PdGravity,             // PD plus the nominal gravity torque
  FiniteStateImpedance,  // per-phase spring-damper of today's prostheses
};

// The spec's names of the kinds (/controller/type), in enum order.
inline constexpr const char* kControllerKindNames[] = {
    "robust_passivity", "passivity", "computed_torque", "pd_gravity", "finite_state_impedance"};
inline const char* controller_kind_name(ControllerKind kind) {
  return kControllerKindNames[static_cast<int>(kind)];
}

struct ControllerConfig {
  ControllerKind kind = ControllerKind::RobustPassivity;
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
  // Computed torque: q̈_d − K_d q̃̇ − K_p q̃ is the commanded acceleration [1/s², 1/s].
  VectorN ct_K_p, ct_K_d;
  // PD with gravity compensation (and the finite-state law's motion-controlled joints)
  // [N·m/rad or N/m, N·m·s/rad or N·s/m].
  VectorN pd_K_p, pd_K_d;
  // Actuator limits |u_j| ≤ torque_limit_j [N·m or N], applied to every law's output (a
  // saturating actuator); empty for none, +∞ for a joint without a limit.
  VectorN torque_limit;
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

// Builds the controller; gains a law needs but the config leaves empty take their defaults:
// computed torque K_p = Λ², K_d = 2Λ (the error's poles at −Λ, those of the sliding surface
// r = q̃̇ + Λ q̃), PD K_p = K Λ, K_d = K (the PD part −K r of Eq. 4).
Controller make_controller(const ControllerConfig& config, int dof, const ParamVector& theta0);

// Everything the law computes at one instant (kept for outputs and metrics).
struct ControlSignals {
  VectorN tracking_error, tracking_error_rate;  // q̃, q̃̇
  VectorN v, a, r;                              // paper Eqs. 5–10
  VectorN compensator_rate;                     // ż (Eq. 3), per IC joint
  VectorN u;                                    // control torque (Eq. 4), after saturation
  VectorN u_command;                            // before saturation (only with limits)
  ParamVector Ytr, delta_theta;                 // Yᵀr and δΘ (base parameters)
  double Ytr_norm = 0;
  bool in_deadzone = false;
  // Diagnostics, filled only when asked (not needed to integrate): the base regressor and the
  // robust term's torque Y·δΘ.
  bool want_regressor = false;  // set to also form Y (inspection, tests)
  RegressorMatrix Y_std, Y;
  VectorN robust_torque;
  // Θ̂ = Θ₀ + δΘ of the passivity-based laws (base parameters), and the standard estimate of the
  // comparison laws.
  ParamVector theta_hat, pi_hat;
  // A scheduled controller's target at the current instant, its rate, and the gains they give
  // (update_scheduled_gains); F_r_rate = d/dt I⁻¹ enters a = v̇.
  std::array<TargetImpedance, kMaxDof> target_now, target_rate;
  CompensatorGains scheduled_gains;
  VectorN F_r_rate;
  // Scratch of the comparison laws: the commanded acceleration and the nominal g(q).
  VectorN commanded_acceleration, gravity;
};

// A scheduled controller: the target impedance and compensator gains at time t.
void update_scheduled_gains(const Controller& controller, const ScheduleState& state, double t,
                            ControlSignals& signals);

// The target in force for IC slot c: the schedule's at this instant, else the constant one.
inline const TargetImpedance& target_in_force(const Controller& controller, const ControlSignals& s,
                                              int c) {
  return controller.schedule ? s.target_now[c] : controller.config.target[c];
}

// Evaluates the selected law at (q, q̇, z) with the measured T_e and reference (q_d, q̇_d, q̈_d).
// Needs update_kinematics(model, ws, q), and update_scheduled_gains first for a scheduled
// controller.
void evaluate_control_law(const model::Model& model, const model::Parameterization& params,
                          const Controller& controller, model::Workspace& ws, const VectorN& q,
                          const VectorN& qd, const VectorN& z, const VectorN& T_e,
                          const VectorN& q_d, const VectorN& qd_d, const VectorN& qdd_d,
                          ControlSignals& out, const ParamVector* held_delta_theta = nullptr,
                          bool diagnostics = false);

// V = ½ rᵀ M r + q̃_MCᵀ Λ K q̃_MC (the paper's Lyapunov function), with M the plant's.
double lyapunov_function(const Controller& controller, const MatrixN& M, const ControlSignals& s);

}  // namespace rpbc::control
