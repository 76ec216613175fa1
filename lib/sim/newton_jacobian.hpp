#pragma once
// An analytic approximation of the closed loop's Jacobian ∂ẋ/∂x for CVODE's Newton matrix
// I − γJ, in place of its difference quotient (one right-hand side per state, 10 on the
// prosthesis robot). The Newton iteration only needs a matrix close enough to converge: every
// step passes the same local error test whatever J is, so J sets the cost and, through the
// step sequence, which of the tolerance-sized global errors a run has. BDF already reuses a
// Jacobian for up to 5 steps.
//
// Kept (docs/integrator.md): the law's feedback through q̃, q̃̇, z (Eqs. 3–10) and its force
// feed-through; the robust term through w = Yᵀr and a (Eq. 13); the belt's forces (Eqs. 14–15),
// exactly; joint friction and springs of the plant and the estimate; the plant's M(q)⁻¹.
// Dropped: the derivatives of M, C and g times accelerations and velocities, ∂Y times δΘ, and
// w's terms in q and v, small against the gains, the robust term and the belt.
#include "sim/closed_loop.hpp"

namespace rpbc::sim {

// J at (t, x) into `J`, column-major with leading dimension n_states. Evaluates the closed loop
// at (t, x) first. Returns as closed_loop_rhs: 0, or −1 when the plant's M is not positive
// definite; 1 when J is not finite (CVODE then retries with a smaller step).
int newton_jacobian(const Experiment& experiment, ClosedLoopWorkspace& ws, double t,
                    const double* x, double* J);

// ∂T_e/∂x of the belt (Eqs. 14–15), exactly, into ws.jacobian.dT_e (dof × n_states, zero z
// columns), at the state ws was last evaluated at (its kinematics and contact forces).
void contact_force_jacobian(const Experiment& experiment, ClosedLoopWorkspace& ws);

// CVODE callback; context points to a ClosedLoopContext.
int closed_loop_jacobian(double t, const double* x, double* J, void* context);

}  // namespace rpbc::sim
