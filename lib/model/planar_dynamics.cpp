#include "model/planar_dynamics.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "model/kinematics.hpp"

namespace rpbc::model {

namespace {

// Axes within this angle (rad) of parallel (revolute) or perpendicular (prismatic) to the plane
// normal count as exact: MDH angles of 90° and 180° leave rounding of order 1e-16.
constexpr double kPlanarTolerance = 1e-9;

// The plane-frame basis of the parent of body i.
const Eigen::Matrix<double, 3, 2>& parent_basis(const planar::Structure& ps, int i) {
  return i == 0 ? ps.basis_world : ps.basis[static_cast<std::size_t>(i - 1)];
}

// The products with a joint's motion subspace S_i, less the terms of its zero entries: S_i is
// (σ, 0, 0) for a revolute joint (σ ≠ 0), (0, S_x, S_y) for a prismatic one. The sums are those
// of the full products, so the results are the same but for the sign of a zero (and for a
// non-finite input, where the full product's 0·∞ is NaN; a run stops at a non-finite state).
[[gnu::always_inline]] inline bool is_revolute(const planar::Structure& ps, int i) {
  return ps.sigma[static_cast<std::size_t>(i)] != 0;
}
// S_iᵀ f.
[[gnu::always_inline]] inline double subspace_dot(const planar::Structure& ps, int i,
                                                  const planar::Vec3p& f) {
  const planar::Vec3p& S = ps.S[static_cast<std::size_t>(i)];
  return is_revolute(ps, i) ? S.w * f.w : S.x * f.x + S.y * f.y;
}
// m + S_i s.
[[gnu::always_inline]] inline planar::Vec3p plus_subspace(const planar::Structure& ps, int i,
                                                          const planar::Vec3p& m, double s) {
  const planar::Vec3p& S = ps.S[static_cast<std::size_t>(i)];
  if (is_revolute(ps, i)) return {m.w + S.w * s, m.x, m.y};
  return {m.w, m.x + S.x * s, m.y + S.y * s};
}
// m × (S_i s), planar::cross_motion.
[[gnu::always_inline]] inline planar::Vec3p cross_subspace(const planar::Structure& ps, int i,
                                                           const planar::Vec3p& m, double s) {
  const planar::Vec3p& S = ps.S[static_cast<std::size_t>(i)];
  if (is_revolute(ps, i)) {
    const double w = S.w * s;
    return {0.0, w * m.y, -(w * m.x)};
  }
  return {0.0, -m.w * (S.y * s), m.w * (S.x * s)};
}
// I S_i, planar::inertia_times.
[[gnu::always_inline]] inline planar::Vec3p inertia_times_subspace(const planar::Structure& ps,
                                                                   int i, const planar::Params& p) {
  const planar::Vec3p& S = ps.S[static_cast<std::size_t>(i)];
  if (is_revolute(ps, i)) return {p.I * S.w, -(S.w * p.hy), S.w * p.hx};
  return {planar::cross2(p.hx, p.hy, S.x, S.y), p.m * S.x, p.m * S.y};
}

}  // namespace

void detect_planar_structure(Model& model) {
  planar::Structure ps;
  model.planar = ps;  // disabled while the 3D kinematics below run
  const int n = model.dof();
  int first_revolute = -1;
  for (int i = 0; i < n && first_revolute < 0; ++i)
    if (model.joints[i].type == JointType::Revolute) first_revolute = i;
  if (first_revolute < 0) return;
  Workspace ws(model);
  update_kinematics(model, ws, VectorN::Zero(n));
  ps.normal_world = (ws.R_world[first_revolute] * model.joints[first_revolute].axis).normalized();
  // In-plane axes: the base axis least aligned with n, made orthogonal to it; b = n × a.
  Eigen::Index k = 0;
  ps.normal_world.cwiseAbs().minCoeff(&k);
  Vec3 a = Vec3::Unit(k) - ps.normal_world[k] * ps.normal_world;
  a.normalize();
  ps.basis_world.col(0) = a;
  ps.basis_world.col(1) = ps.normal_world.cross(a);
  ps.gravity = {ps.basis_world.col(0).dot(model.gravity), ps.basis_world.col(1).dot(model.gravity)};
  ps.basis.resize(n);
  ps.normal.resize(n);
  ps.S.resize(n);
  ps.sigma.assign(n, 0.0);
  ps.r0.resize(n);
  ps.dr.resize(n);
  ps.offset_n.resize(n);
  Vec3 n_parent = ps.normal_world;
  for (int i = 0; i < n; ++i) {
    // Carried into body i at q = 0; a joint about / along its own axis keeps n_i for any q.
    const Mat3& E = ws.X[i].E;
    ps.basis[i] = E * parent_basis(ps, i);
    ps.normal[i] = E * n_parent;
    n_parent = ps.normal[i];
    ps.offset_n[i] = ps.normal_world.dot(ws.p_world[i]);
    const Joint& joint = model.joints[i];
    const double along = joint.axis.dot(ps.normal[i]);
    const auto& B_parent = parent_basis(ps, i);
    const Vec3 moved = joint.placement_rotation * joint.axis;  // r's direction, prismatic
    ps.r0[i] = {B_parent.col(0).dot(joint.placement_translation),
                B_parent.col(1).dot(joint.placement_translation)};
    if (joint.type == JointType::Prismatic)
      ps.dr[i] = {B_parent.col(0).dot(moved), B_parent.col(1).dot(moved)};
    if (joint.type == JointType::Revolute) {
      if (joint.axis.cross(ps.normal[i]).norm() > kPlanarTolerance) return;
      ps.sigma[i] = along > 0 ? 1.0 : -1.0;
      ps.S[i] = {ps.sigma[i], 0, 0};
    } else {
      if (std::abs(along) > kPlanarTolerance) return;
      ps.S[i] = {0, ps.basis[i].col(0).dot(joint.axis), ps.basis[i].col(1).dot(joint.axis)};
    }
  }
  ps.enabled = true;
  model.planar = std::move(ps);
}

void update_planar_transforms(const Model& model, Workspace& ws) {
  // From the joint angles alone (planar.hpp, Structure::sigma): no 3D products.
  ws.planar_valid = true;
  const planar::Structure& ps = model.planar;
  planar::WorldPose parent;  // the base's plane frame
  for (int i = 0; i < model.dof(); ++i) {
    planar::Transform& X = ws.pX[i];
    if (model.joints[i].type == JointType::Revolute) {
      const double c = ws.joint_cos[i], s = ps.sigma[i] * ws.joint_sin[i];
      X.R00 = c, X.R01 = s, X.R10 = -s, X.R11 = c;
      X.rx = ps.r0[i].x, X.ry = ps.r0[i].y;
    } else {
      X.R00 = 1, X.R01 = 0, X.R10 = 0, X.R11 = 1;
      X.rx = ps.r0[i].x + ps.dr[i].x * ws.q[i];
      X.ry = ps.r0[i].y + ps.dr[i].y * ws.q[i];
    }
    planar::WorldPose& P = ws.pW[i];
    P.ox = parent.ox + parent.W00 * X.rx + parent.W01 * X.ry;
    P.oy = parent.oy + parent.W10 * X.rx + parent.W11 * X.ry;
    P.W00 = parent.W00 * X.R00 + parent.W01 * X.R01;  // W Rᵀ
    P.W01 = parent.W00 * X.R10 + parent.W01 * X.R11;
    P.W10 = parent.W10 * X.R00 + parent.W11 * X.R01;
    P.W11 = parent.W10 * X.R10 + parent.W11 * X.R11;
    parent = P;
  }
}

namespace planar_pass {

void reference_pass(const Model& model, Workspace& ws, const VectorN& qd, const VectorN& v,
                    const VectorN& a, bool gravity) {
  const planar::Structure& ps = model.planar;
  planar::Vec3p V_parent = planar::Vec3p::Zero(), Vr_parent = V_parent, Ar_parent = V_parent;
  if (gravity) Ar_parent = {0, -ps.gravity.x, -ps.gravity.y};
  for (int i = 0; i < model.dof(); ++i) {
    const planar::Transform& X = ws.pX[i];
    const planar::Vec3p Vr_carried = X.apply_motion(Vr_parent);
    ws.pV[i] = plus_subspace(ps, i, X.apply_motion(V_parent), qd[i]);
    const planar::Vec3p Vr = plus_subspace(ps, i, Vr_carried, v[i]);
    const planar::Vec3p Ar = plus_subspace(ps, i, X.apply_motion(Ar_parent), a[i]) +
                             cross_subspace(ps, i, Vr_carried, qd[i]);
    ws.pG[i] = planar::body_force_coefficients(ws.pV[i], Vr, Ar);
    V_parent = ws.pV[i];
    Vr_parent = Vr;
    Ar_parent = Ar;
  }
}

void reduce_bodies(const Model& model, const ParamVector& pi, planar::Params* p) {
  for (int i = 0; i < model.dof(); ++i)
    p[i] = model.planar.reduce(i, pi.data() + kParamsPerBody * i);
}

void body_torque(const Model& model, const ParamVector& pi, Workspace& ws, VectorN& tau) {
  std::array<planar::Params, kMaxDof> p;
  reduce_bodies(model, pi, p.data());
  body_torque(model, p.data(), ws, tau);
}

void body_torque(const Model& model, const planar::Params* p, Workspace& ws, VectorN& tau) {
  const planar::Structure& ps = model.planar;
  const int n = model.dof();
  tau.resize(n);
  // One backward sweep: body i's Slotine–Li force (recursion.hpp), f = G p, plus what its child
  // passes on.
  planar::Vec3p carried = planar::Vec3p::Zero();
  for (int i = n - 1; i >= 0; --i) {
    planar::Vec3p f = planar::body_force(ws.pG[i], p[i]);
    if (i < n - 1) f += carried;
    tau[i] = subspace_dot(ps, i, f);
    if (i > 0) carried = ws.pX[i].apply_transpose_force(f);
  }
}

void base_body_params(const Model& model, const Parameterization& params, const double* theta,
                      planar::Params* p) {
  const auto& begin = params.planar_body_begin;
  const PlanarBaseColumn* columns = params.planar_columns.data();
  for (int i = 0; i < model.dof(); ++i) {
    // reduce's sums in its order; the zero entries of the units (and of the standard vector,
    // left out here) add nothing. (A switch on the column's slot, to add to its entries only,
    // costs more than the four products.)
    planar::Params b;
    for (int k = begin[i]; k < begin[i + 1]; ++k) b += theta[k] * columns[k].unit;
    p[i] = b;
  }
}

void body_bias(const Model& model, const ParamVector& pi, Workspace& ws, const VectorN& qd,
               bool velocities_ready, VectorN& tau) {
  std::array<planar::Params, kMaxDof> p;
  reduce_bodies(model, pi, p.data());
  body_bias(model, p.data(), ws, qd, velocities_ready, tau);
}

void body_bias(const Model& model, const planar::Params* p, Workspace& ws, const VectorN& qd,
               bool velocities_ready, VectorN& tau) {
  const planar::Structure& ps = model.planar;
  const int n = model.dof();
  planar::Vec3p V_parent = planar::Vec3p::Zero(), A_parent = {0, -ps.gravity.x, -ps.gravity.y};
  for (int i = 0; i < n; ++i) {
    const planar::Transform& X = ws.pX[i];
    planar::Vec3p V_carried;
    if (velocities_ready) {
      V_carried = ws.pV[i] - ps.S[i] * qd[i];
    } else {
      V_carried = X.apply_motion(V_parent);
      ws.pV[i] = plus_subspace(ps, i, V_carried, qd[i]);
      V_parent = ws.pV[i];
    }
    const planar::Vec3p A = X.apply_motion(A_parent) + cross_subspace(ps, i, V_carried, qd[i]);
    // I A + V×*(I V): the Slotine–Li force with Vr = V, Ar = A.
    ws.pf[i] = planar::body_force(planar::body_force_coefficients(ws.pV[i], ws.pV[i], A), p[i]);
    A_parent = A;
  }
  tau.resize(n);
  for (int i = n - 1; i >= 0; --i) {
    tau[i] = subspace_dot(ps, i, ws.pf[i]);
    if (i > 0) ws.pf[i - 1] += ws.pX[i].apply_transpose_force(ws.pf[i]);
  }
}

void mass_matrix(const Model& model, const ParamVector& pi, Workspace& ws, MatrixN& M) {
  std::array<planar::Params, kMaxDof> p;
  reduce_bodies(model, pi, p.data());
  mass_matrix(model, p.data(), ws, M);
}

void mass_matrix(const Model& model, const planar::Params* p, Workspace& ws, MatrixN& M) {
  const planar::Structure& ps = model.planar;
  const int n = model.dof();
  M.resize(n, n);
  if (n == 0) return;
  // Column i needs body i's composite inertia only: one backward sweep carries it.
  planar::Params Ic = p[n - 1];
  for (int i = n - 1; i >= 0; --i) {
    planar::Vec3p F = inertia_times_subspace(ps, i, Ic);
    M(i, i) = subspace_dot(ps, i, F);
    for (int j = i; j > 0; --j) {
      F = ws.pX[j].apply_transpose_force(F);
      M(i, j - 1) = M(j - 1, i) = subspace_dot(ps, j - 1, F);
    }
    if (i > 0) {
      const planar::Params carried = planar::to_parent(ws.pX[i], Ic);
      Ic = p[i - 1];
      Ic += carried;
    }
  }
}

namespace {

// Body i's planar gradient of ν·f_i (f_i the Slotine–Li body force) after reference_pass.
[[gnu::always_inline]] inline planar::Params body_force_gradient(const Workspace& ws, int i,
                                                                 const planar::Vec3p& nu) {
  return planar::body_force_gradient(ws.pG[i], nu);
}

// Base column c's entry of a body gradient g: expand_gradient's entry for its standard index
// (the unit's zeros add nothing, so only the entries of its slot are read).
[[gnu::always_inline]] inline double column_gradient(const PlanarBaseColumn& c,
                                                     const planar::Params& g) {
  switch (c.slot) {
    case PlanarBaseColumn::Slot::Mass:
      return c.unit.m * g.m;
    case PlanarBaseColumn::Slot::FirstMoment:
      return c.unit.hx * g.hx + c.unit.hy * g.hy;
    default:  // Inertia: a body column has no other slot
      return c.unit.I * g.I;
  }
}

}  // namespace

void regressor_transpose_bodies(const Model& model, const ParameterLayout& layout, Workspace& ws,
                                const VectorN& r, ParamVector& w) {
  const planar::Structure& ps = model.planar;
  w.setZero(layout.size);
  planar::Vec3p nu = planar::Vec3p::Zero();
  for (int i = 0; i < model.dof(); ++i) {
    nu = plus_subspace(ps, i, ws.pX[i].apply_motion(nu), r[i]);
    ps.expand_gradient(i, body_force_gradient(ws, i, nu), w.data() + kParamsPerBody * i);
  }
}

void base_regressor_transpose_bodies(const Model& model, const Parameterization& params,
                                     Workspace& ws, const VectorN& r, ParamVector& w_base) {
  const planar::Structure& ps = model.planar;
  const auto& begin = params.planar_body_begin;
  planar::Vec3p nu = planar::Vec3p::Zero();
  for (int i = 0; i < model.dof(); ++i) {
    nu = plus_subspace(ps, i, ws.pX[i].apply_motion(nu), r[i]);
    if (begin[i] == begin[i + 1]) continue;
    const planar::Params g = body_force_gradient(ws, i, nu);
    for (int k = begin[i]; k < begin[i + 1]; ++k)
      w_base[k] = column_gradient(params.planar_columns[static_cast<std::size_t>(k)], g);
  }
}

void base_regressor_body_rows(const Model& model, const Parameterization& params, Workspace& ws,
                              RegressorMatrix& Y_base) {
  const planar::Structure& ps = model.planar;
  const int n = model.dof();
  const auto& begin = params.planar_body_begin;
  Y_base.setZero(n, params.base.size());
  // Row j is base_regressor_transpose_bodies of r = e_j: ν = 0 on the bodies before j, S_j at j.
  for (int j = 0; j < n; ++j) {
    planar::Vec3p nu = ps.S[j];
    for (int i = j; i < n; ++i) {
      if (i > j) nu = ws.pX[i].apply_motion(nu);
      if (begin[i] == begin[i + 1]) continue;
      const planar::Params g = body_force_gradient(ws, i, nu);
      for (int k = begin[i]; k < begin[i + 1]; ++k)
        Y_base(j, k) = column_gradient(params.planar_columns[static_cast<std::size_t>(k)], g);
    }
  }
}

}  // namespace planar_pass
}  // namespace rpbc::model
