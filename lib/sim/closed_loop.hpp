#pragma once
// The closed loop of paper Sections II–III as an ODE over x = (q, q̇, z):
//   q̈ = M⁻¹(u − T_e − C q̇ − g − R)  with the plant's parameters Θ,
//   ż  from the compensator (Eq. 3),  u from the control law (Eq. 4) with the estimate Θ₀.
#include <array>
#include <cmath>
#include <vector>

#include "model/dynamics.hpp"
#include "sim/digital_controller.hpp"
#include "sim/experiment.hpp"

namespace rpbc::sim {

// Per-thread mutable state of one closed-loop evaluation.
struct ClosedLoopWorkspace {
  explicit ClosedLoopWorkspace(const Experiment& experiment);

  model::Workspace model_ws;
  control::ControlSignals signals;
  std::vector<contact::PointContact> contacts;
  VectorN q, qd, z, q_d, qd_d, qdd_d, T_e, qdd;
  // The plant's π per body (model::reduce_parameters), from the experiment at construction:
  // its M(q) and Newton–Euler bias read it at every evaluation.
  model::ReducedParameters plant_reduced;
  bool mass_matrix_ok = true;
  // The first time the plant's M(q) failed its Cholesky factorisation (a solver failure then
  // says why), and the smallest diagonal pivot's joint.
  double mass_matrix_failure_t = NAN;
  // Kinematics, the plant's M(q) and its Cholesky depend on q alone, the reference on t alone:
  // both are reused while q (bitwise) and t repeat, as in the difference-quotient Jacobian's
  // q̇ and z columns and the Newton iterations of one step. Anything else that writes model_ws
  // must clear kinematics_valid.
  VectorN kinematics_q;
  bool kinematics_valid = false;
  double reference_t = NAN;
  // Set by an output that takes q̈ from the integrator's interpolant: a diagnostics call
  // (xdot null) then skips M's factor, the plant's Newton–Euler pass and solve, and leaves qdd
  // and mass_matrix_ok alone.
  bool plant_acceleration_given = false;
  // The sampled switching law's δΘ, set by the driver at each hold instant.
  bool hold_robust_term = false;
  ParamVector held_delta_theta;
  // A scheduled controller's phase (contact events: set by the driver at touchdown/lift-off).
  control::ScheduleState schedule_state;
  // The sampled controller's state (used when experiment.digital.enabled).
  DigitalControllerState digital;
  // The state of the last successful closed_loop_rhs call, while the workspace still holds
  // everything it computed (any other evaluation, root or control step clears it): the
  // Newton-matrix Jacobian, which CVODE asks for right after f at the same state, reuses it.
  bool rhs_state_valid = false;
  double rhs_state_t = NAN;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3 * kMaxDof, 1> rhs_state;
  // Scratch of newton_jacobian (sim/newton_jacobian.hpp): derivatives along the states, one row
  // per joint (or IC joint) and one column per state, column-major.
  struct JacobianScratch {
    using StateRows =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, 3 * kMaxDof>;
    StateRows dT_e, dzdot, da, dr, du;
    MatrixN M_hat, robust_gain, robust_acceleration_gain;
    ParamVector pi_hat;      // the standard vector of a passivity-based law's Θ̂
    RegressorMatrix Y, W_a;  // rows of the base regressor Y and of Y_M(q, r)
    VectorN Yw, Wa_w, solved;
    Jacobian3 J_point, dF_dq, dF_dqd;  // a contact point's J, ∂F/∂q and ∂F/∂q̇
    std::array<Vec3, kMaxDof> axes;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3 * kMaxDof, 1> xdot;
  } jacobian;
};

// Evaluates everything at (t, x) and writes ẋ (with a digital controller: the plant under the
// held u, ż = 0, the compensator advancing at the samples); with xdot null it computes the
// diagnostics too (regressor, robust torque) for outputs and metrics. After the call the workspace
// holds the signals (u, r, contact forces, q̈, plant M in model_ws.M).
void evaluate_closed_loop(const Experiment& experiment, ClosedLoopWorkspace& ws, double t,
                          const double* x, double* xdot);

// The initial state of the paper: on the reference, z = 0.
void initial_state(const Experiment& experiment, double* x0);

// The kinematics the loop needs at q, into ws.model_ws: a planar chain's plane-frame ones (the
// contact points and the planar passes read nothing else), unless the law is to form its
// regressor, a 3D pass. Leaves ws's cache of M's factor alone (the caller invalidates it).
void update_loop_kinematics(const Experiment& experiment, ClosedLoopWorkspace& ws,
                            const VectorN& q);

// CVODE callbacks; context points to a ClosedLoopContext.
struct ClosedLoopContext {
  const Experiment* experiment;
  ClosedLoopWorkspace* workspace;
};
int closed_loop_rhs(double t, const double* x, double* xdot, void* context);
int closed_loop_roots(double t, const double* x, double* g, void* context);

}  // namespace rpbc::sim
