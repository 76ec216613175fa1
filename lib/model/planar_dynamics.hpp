#pragma once
// The dynamics passes of dynamics.hpp and regressor.hpp on a planar chain (planar.hpp). The
// public functions there dispatch here when model.planar.enabled; each computes the body
// (rigid-body) part, the joint terms (friction, springs) stay with the caller.
#include "model/parameters.hpp"
#include "model/workspace.hpp"

namespace rpbc::model {

// Finds the plane of a chain whose revolute axes are all parallel and whose prismatic axes lie
// in the plane they define, and fills model.planar (left disabled otherwise). Called once by the
// model loader; the geometry must be final.
void detect_planar_structure(Model& model);

// The plane-frame transforms of the current kinematics (update_kinematics calls it).
void update_planar_transforms(const Model& model, Workspace& ws);

namespace planar_pass {

void reference_pass(const Model& model, Workspace& ws, const VectorN& qd, const VectorN& v,
                    const VectorN& a, bool gravity);
// Each body's planar parameters p[0..n) of π (planar::Structure::reduce).
void reduce_bodies(const Model& model, const ParamVector& pi, planar::Params* p);
// τ_body = the rigid-body part of Y(q, q̇, v, a)·π after reference_pass.
void body_torque(const Model& model, const ParamVector& pi, Workspace& ws, VectorN& tau);
// The same from each body's planar parameters p[0..n) (planar::Structure::reduce of π).
void body_torque(const Model& model, const planar::Params* p, Workspace& ws, VectorN& tau);
// Each body's planar parameters p[0..n) of the standard vector standard_from_base(θ), from the
// base parameters directly (params.planar_ready()): the same sums as reduce, less its zeros.
void base_body_params(const Model& model, const Parameterization& params, const double* theta,
                      planar::Params* p);
// The body columns of Y_bᵀr (base coordinates, params.planar_ready()) after reference_pass:
// w_base[k] for k < params.planar_body_begin[n]; the joint columns are left to the caller.
void base_regressor_transpose_bodies(const Model& model, const Parameterization& params,
                                     Workspace& ws, const VectorN& r, ParamVector& w_base);
// The rigid-body part of C q̇ + g; with velocities_ready the body velocities of a
// reference_pass for the same q̇ are reused.
void body_bias(const Model& model, const ParamVector& pi, Workspace& ws, const VectorN& qd,
               bool velocities_ready, VectorN& tau);
void mass_matrix(const Model& model, const ParamVector& pi, Workspace& ws, MatrixN& M);
// The same two from each body's planar parameters p[0..n) (reduce of π).
void body_bias(const Model& model, const planar::Params* p, Workspace& ws, const VectorN& qd,
               bool velocities_ready, VectorN& tau);
void mass_matrix(const Model& model, const planar::Params* p, Workspace& ws, MatrixN& M);
// The body blocks of Yᵀr (standard parameters) after reference_pass; w is zeroed first.
void regressor_transpose_bodies(const Model& model, const ParameterLayout& layout, Workspace& ws,
                                const VectorN& r, ParamVector& w);

// The body columns of the base regressor Y_b after reference_pass (params.planar_ready()), row
// j = the body part of Yᵀe_j (standard index independent[k] → column k); the others are zero.
void base_regressor_body_rows(const Model& model, const Parameterization& params, Workspace& ws,
                              RegressorMatrix& Y_base);
}  // namespace planar_pass
}  // namespace rpbc::model
