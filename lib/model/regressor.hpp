#pragma once
// The Slotine–Li regressor Y(q, q̇, v, a) with Y·π = M(q)a + C(q,q̇)v + g(q) + τ_s(q) + R(q̇)
// (paper Section II, the linearity-in-parameters property used in Eq. 4 and Eq. 11). A joint
// spring's columns (k_s, k_s·q_rest) are (q_j, −1) in joint j's row.
#include "model/parameters.hpp"
#include "model/workspace.hpp"

namespace rpbc::model {

// Standard regressor (n × layout.size). Needs update_kinematics for q.
void standard_regressor(const Model& model, const ParameterLayout& layout, Workspace& ws,
                        const VectorN& qd, const VectorN& v, const VectorN& a, RegressorMatrix& Y);

// w = Y(q, q̇, v, a)ᵀ r for the standard regressor without forming Y, in O(n): with ν_i the
// body velocity that joint rates r would produce, body i's block is Φ_iᵀ ν_i. Needs
// reference_pass (dynamics.hpp) for the same q̇, v, a. The friction and spring entries are
// always included, as in the full regressor.
void regressor_transpose_times(const Model& model, const ParameterLayout& layout, Workspace& ws,
                               const VectorN& qd, const VectorN& r, ParamVector& w);

// w_base = Y_b(q, q̇, v, a)ᵀ r in base coordinates after reference_pass for the same q̇, v, a:
// regressor_transpose_times's independent entries. A planar chain (params.planar_ready())
// computes them from the bodies' planar gradients, without the standard vector.
void base_regressor_transpose_times(const Model& model, const Parameterization& params,
                                    Workspace& ws, const VectorN& qd, const VectorN& r,
                                    ParamVector& w_base);

// The base regressor Y_b(q, q̇, v, a) (n × base.size) after reference_pass for the same q̇, v,
// a, row by row as Yᵀe_j without forming the standard one: on a planar chain row j visits only
// the bodies from j on. joint_terms false leaves the friction and spring columns zero (the
// regressor of M(q)·a + C(q, q̇)·v + g(q)'s rigid-body part alone).
void base_regressor_rows(const Model& model, const Parameterization& params, Workspace& ws,
                         const VectorN& qd, bool joint_terms, RegressorMatrix& Y_base);

// Base regressor (n × base.size): the independent columns of the standard one.
void base_regressor(const Model& model, const Parameterization& params, Workspace& ws,
                    const VectorN& qd, const VectorN& v, const VectorN& a, RegressorMatrix& Y_std,
                    RegressorMatrix& Y_base);

}  // namespace rpbc::model
