#pragma once
// Dynamics terms of M(q)q̈ + C(q,q̇)q̇ + g(q) + R(q̇) + T_e = u (paper Eq. 1) as free
// functions over an immutable model, a parameter vector π (standard set) and a workspace.
// All need update_kinematics(model, ws, q) to have been called for the same q.
//
// Parallel joint springs τ_s(q) = k_s (q − q_rest) (chain.hpp) are a potential force like
// gravity: wherever g(q) is included below, "g" means the whole potential term g(q) + τ_s(q),
// so Eq. 1 reads M q̈ + C q̇ + g + τ_s + R + T_e = u. spring_torque gives τ_s alone.
#include <array>

#include "model/parameters.hpp"
#include "model/workspace.hpp"

namespace rpbc::model {

struct TorqueTerms {
  bool gravity = true;  // the potential forces: gravity g(q) and the joint springs τ_s(q)
  bool friction = true;
};

// τ = M(q)a + C(q,q̇)v + g(q) + τ_s(q) + R(q̇): the Slotine–Li recursive Newton–Euler pass. C is the
// Christoffel-consistent Coriolis matrix (Ṁ − 2C skew-symmetric), so this is exactly the
// regressor product Y(q,q̇,v,a)·π of paper Eq. 4.
void slotine_li_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                       Workspace& ws, const VectorN& qd, const VectorN& v, const VectorN& a,
                       VectorN& tau, TorqueTerms terms = {});

// The two halves of slotine_li_torque, for callers that reuse one forward pass (the control
// law computes Yᵀr and Y·Θ̂ from the same pass): reference_pass fills ws.V, ws.Vr, ws.Ar (on a
// planar chain ws.pV and ws.pG); torque_from_pass runs the backward pass with parameters
// π. standard_regressor runs its own spatial pass and does not count as one.
void reference_pass(const Model& model, Workspace& ws, const VectorN& qd, const VectorN& v,
                    const VectorN& a, bool gravity = true);
void torque_from_pass(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                      Workspace& ws, const VectorN& qd, VectorN& tau, TorqueTerms terms = {});

// τ = Y_b(q, q̇, v, a)·θ for base parameters θ after reference_pass: torque_from_pass of
// standard_from_base(θ), to the bit. A planar chain (params.planar_ready()) sums θ straight
// into the bodies' planar parameters, without the standard vector.
void base_torque_from_pass(const Model& model, const Parameterization& params,
                           const ParamVector& theta, Workspace& ws, const VectorN& qd, VectorN& tau,
                           TorqueTerms terms = {});

// M(q) by the composite-rigid-body algorithm.
void mass_matrix(const Model& model, const ParamVector& pi, Workspace& ws, MatrixN& M);
// M(q) of base parameters θ: mass_matrix of standard_from_base(θ), to the bit for finite θ up
// to the sign of a zero entry (a planar chain sums θ straight into the bodies' planar
// parameters from +0, as base_torque_from_pass).
void base_mass_matrix(const Model& model, const Parameterization& params, const ParamVector& theta,
                      Workspace& ws, MatrixN& M);

// A parameter vector's per-body form for repeated use: on a planar chain each body's planar
// parameters (planar::Structure::reduce), computed once; elsewhere nothing. The closed loop's
// plant evaluates M and the bias of one π at every right-hand side.
struct ReducedParameters {
  bool planar = false;
  std::array<planar::Params, kMaxDof> bodies{};
};
ReducedParameters reduce_parameters(const Model& model, const ParamVector& pi);
// mass_matrix and bias_torque with `reduced` = reduce_parameters(model, pi): the same bits.
void mass_matrix(const Model& model, const ParamVector& pi, const ReducedParameters& reduced,
                 Workspace& ws, MatrixN& M);
void bias_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                 const ReducedParameters& reduced, Workspace& ws, const VectorN& qd, VectorN& tau);

// C(q,q̇), column by column from the Slotine–Li pass (n passes; for inspection and tests).
void coriolis_matrix(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                     Workspace& ws, const VectorN& qd, MatrixN& C);

// g(q) + τ_s(q), the whole potential force (gravity alone for a model without springs).
void gravity_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                    Workspace& ws, VectorN& g);

// τ_s(q) = k_s (q − q_rest) = k_s·q − (k_s·q_rest) per joint with a spring, zero elsewhere: the
// generalized force the joint needs to hold the spring at q (the spring itself pushes with
// −τ_s, towards q_rest).
void spring_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                   const Workspace& ws, VectorN& tau_s);

// R(q̇) = f_v q̇ + f_c tanh(q̇ / v_c).
void friction_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                     const VectorN& qd, VectorN& R);

// C(q,q̇)q̇ + g(q) + τ_s(q) + R(q̇) by the plain recursive Newton–Euler pass (the Slotine–Li pass with
// v = q̇, a = 0, at less cost). Body velocities that a reference_pass (or bias_torque) of the
// same q and q̇ left in ws (Workspace::velocities_are) are reused: one velocity recursion less.
void bias_torque(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                 Workspace& ws, const VectorN& qd, VectorN& tau);

// The same, always reusing the body velocities (ws.V or ws.pV) that a reference_pass for the
// same q and q̇ left (std::logic_error if ws holds none of this q̇).
void bias_torque_after_pass(const Model& model, const ParameterLayout& layout,
                            const ParamVector& pi, Workspace& ws, const VectorN& qd, VectorN& tau);

// q̈ = M⁻¹(u − T_e − C q̇ − g − τ_s − R).
void forward_dynamics(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                      Workspace& ws, const VectorN& qd, const VectorN& u_minus_Te, VectorN& qdd);

// ½ q̇ᵀ M q̇ and the potential energy (gravity plus ½k_s(q − q_rest)² per spring), for energy
// checks. The overload without a layout derives it from the model (allocates: not for hot
// paths).
double kinetic_energy(const Model& model, const ParamVector& pi, Workspace& ws, const VectorN& qd);
double potential_energy(const Model& model, const ParamVector& pi, const Workspace& ws);
double potential_energy(const Model& model, const ParameterLayout& layout, const ParamVector& pi,
                        const Workspace& ws);

}  // namespace rpbc::model
