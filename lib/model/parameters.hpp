#pragma once
// Parameter sets of the linear parameterization Y(q, q̇, v, a)·Θ (paper Section II).
//
// Standard set π: per body (m, m·c, inertia about the body origin: Ixx Ixy Ixz Iyy Iyz Izz),
// then per joint the declared friction terms (viscous, Coulomb), then per joint with a
// parallel spring its stiffness k_s ("ks") and preload k_s·q_rest ("ks_qrest"): the spring
// torque τ_s = k_s·q − k_s·q_rest has regressor columns q_j and −1 in joint j's row. A model
// without springs has exactly the parameters it had before springs existed. Base set Θ_b: the
// identifiable combinations, Θ_b = K·π, with Y_b = the standard regressor's independent
// columns, so that Y_b·Θ_b = Y·π for every π. Found numerically (rank-revealing, in order):
// a column is kept when it is independent of the ones kept before it, so dependent
// parameters of distal bodies are lumped into proximal ones, as in the model card. The spring
// columns come last, so should one of them depend on the rigid-body or friction columns (the
// constant −1 column could only match a configuration- and acceleration-independent torque,
// which the Slotine–Li regressor does not have; in practice both are always kept) it is lumped
// into those, and the rigid-body base set of a model never changes when springs are added.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/chain.hpp"

namespace rpbc::model {

struct ParameterLayout {
  int n_bodies = 0;
  int size = 0;                    // number of standard parameters
  std::vector<int> viscous_index;  // per joint, index in π or -1
  std::vector<int> coulomb_index;  // per joint, index in π or -1
  std::vector<int> spring_index;   // per joint, index of k_s in π (k_s·q_rest follows) or -1
  int n_springs = 0;               // joints with a spring
  std::vector<std::string> names;  // "thigh.m", …, "knee.fv", "knee.fc", "knee.ks", "knee.ks_qrest"
  // The bodies' inertial parameters come first; friction and spring ones after them.
  bool is_body_parameter(int standard_index) const {
    return standard_index < kParamsPerBody * n_bodies;
  }
};

struct BaseParameters {
  std::vector<int> independent;          // standard index of each base column, ascending
  Eigen::MatrixXd K;                     // n_base × n_standard: Θ_b = K·π
  std::vector<std::string> names;        // name of the independent standard parameter
  std::vector<std::string> expressions;  // e.g. "thigh.mx + 0.448*knee.m + 0.448*ankle.m"
  int size() const { return static_cast<int>(independent.size()); }
};

// What one base column is on a planar chain (planar.hpp): a body parameter feeds one of its
// body's four planar parameters (m, h_a, h_b, I_n) with the coefficients of
// planar::Structure::reduce, term by term; a joint parameter is a friction or spring term.
// Y_bᵀr and Y_b·Θ then run on the bodies' planar gradients and parameters, without the
// 10-per-body standard vectors (model::base_regressor_transpose_times, base_torque_from_pass).
struct PlanarBaseColumn {
  enum class Slot : unsigned char {
    Mass,
    FirstMoment,
    Inertia,
    Viscous,
    Coulomb,
    Stiffness,
    Preload
  };
  Slot slot = Slot::Mass;
  int standard = -1;  // the standard index it was made for (BaseParameters::independent[k])
  int index = 0;      // the body (m, h, I) or the joint (friction, spring terms)
  // A body column's unit value in its body's planar parameters: reduce's coefficients, zero in
  // the other three (a FirstMoment column feeds h_a and h_b, the others one entry).
  planar::Params unit;
};

struct Parameterization {
  ParameterLayout layout;
  BaseParameters base;
  // On a planar chain (make_parameterization fills them; empty otherwise): each base column's
  // PlanarBaseColumn, and body i's columns [planar_body_begin[i], planar_body_begin[i + 1]),
  // the joint columns after planar_body_begin[n_bodies] (independent is ascending).
  std::vector<PlanarBaseColumn> planar_columns;
  std::vector<int> planar_body_begin;
  // The columns are derived from the base set: after editing it, call make_planar_base_columns
  // again. Until then a base set of another size or other end columns takes the general
  // route. (O(1) on purpose: the products ask at every evaluation, and comparing every column
  // there cost about 2 % of a run.)
  bool planar_ready() const {
    const std::size_t p = planar_columns.size();
    return p != 0 && p == base.independent.size() &&
           planar_columns.front().standard == base.independent.front() &&
           planar_columns.back().standard == base.independent.back();
  }
};

ParameterLayout make_parameter_layout(const Model& model);

// π from the model's physical data (inertia shifted from the COM to the body origin; a spring
// gives k_s and k_s·q_rest).
ParamVector standard_parameters(const Model& model, const ParameterLayout& layout);

// Identifies the base set from the regressor at `samples` seeded random states.
BaseParameters identify_base_parameters(const Model& model, const ParameterLayout& layout,
                                        int samples = 0, unsigned seed = 20240607u);

Parameterization make_parameterization(const Model& model);
// Fills params.planar_columns and planar_body_begin for a planar chain (clears them otherwise).
void make_planar_base_columns(const Model& model, Parameterization& params);

// Θ_b = K·π.
ParamVector base_from_standard(const BaseParameters& base, const ParamVector& pi);
// The physical spring of joint j from π: k_s and q_rest = (k_s·q_rest)/k_s (q_rest = 0 when
// k_s = 0). Requires layout.spring_index[j] >= 0.
Spring spring_from_standard(const ParameterLayout& layout, const ParamVector& pi, int j);
// A standard vector with the same dynamics as Θ_b: π_independent = Θ_b, all others zero.
// Not physically meaningful per body, but Y·π = Y_b·Θ_b, so M, C, g, R agree.
ParamVector standard_from_base(const BaseParameters& base, const ParameterLayout& layout,
                               const ParamVector& theta_base);

}  // namespace rpbc::model
