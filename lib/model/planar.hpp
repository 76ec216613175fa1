#pragma once
// Planar chains: when every revolute axis is parallel to one plane normal n and every
// prismatic axis lies in the plane (the prosthesis test robot, the 2-link arm), every body's
// velocity stays in the 3-dimensional subspace (ω along n, v in the plane) and only the
// moment about n and the in-plane force reach the joints. The dynamics passes then run on
// 3-vectors, (ω, v_a, v_b) for motion and (μ, F_a, F_b) for force, in each body's plane frame
// (a_i, b_i, n_i): the same recursions as the spatial ones (spatial.hpp), term by term, at about
// a third of the arithmetic. The 3D kinematics (contacts, outputs) are unchanged.
#include <vector>

#include "model/spatial.hpp"

namespace rpbc::planar {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Vec3p = Eigen::Vector3d;  // (ω, v_a, v_b) or (μ, F_a, F_b)
// A body's inertial parameters in its plane frame: (m, h_a, h_b, I_n), h = m·c, I_n the
// moment of inertia about the axis n through the body origin.
using Params = Eigen::Vector4d;

inline Vec2 perp(const Vec2& v) {
  return Vec2(-v.y(), v.x());  // n × v
}
inline double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();  // n·(a × b)
}

// Parent → child: v_child = R (v + ω n×r) with r the child origin in the parent's plane frame.
struct Transform {
  Mat2 R = Mat2::Identity();
  Vec2 r = Vec2::Zero();

  Vec3p apply_motion(const Vec3p& m) const {
    Vec3p out;
    out[0] = m[0];
    out.tail<2>() = R * (m.tail<2>() + m[0] * perp(r));
    return out;
  }
  Vec3p apply_transpose_force(const Vec3p& f) const {
    Vec3p out;
    const Vec2 F = R.transpose() * f.tail<2>();
    out[0] = f[0] + cross2(r, F);
    out.tail<2>() = F;
    return out;
  }
};

inline Vec3p cross_motion(const Vec3p& a, const Vec3p& b) {
  Vec3p out;
  out[0] = 0;
  out.tail<2>() = a[0] * perp(b.tail<2>()) - b[0] * perp(a.tail<2>());
  return out;
}
inline Vec3p cross_force(const Vec3p& m, const Vec3p& f) {
  Vec3p out;
  out[0] = cross2(m.tail<2>(), f.tail<2>());
  out.tail<2>() = m[0] * perp(f.tail<2>());
  return out;
}
// I·V: (I_n ω + h × v, m v − h × ω).
inline Vec3p inertia_times(const Params& p, const Vec3p& m) {
  const Vec2 h = p.segment<2>(1);
  Vec3p out;
  out[0] = p[3] * m[0] + cross2(h, m.tail<2>());
  out.tail<2>() = p[0] * m.tail<2>() + m[0] * perp(h);
  return out;
}
// A child's parameters in the parent's plane frame (the planar Xᵀ I X).
inline Params to_parent(const Transform& X, const Params& p) {
  const Vec2 hr = X.R.transpose() * p.segment<2>(1);
  Params out;
  out[0] = p[0];
  out.segment<2>(1) = p[0] * X.r + hr;
  out[3] = p[3] + p[0] * X.r.squaredNorm() + 2 * X.r.dot(hr);
  return out;
}
// g(β, γ) with β·(I γ) = g(β, γ)·p.
inline Params inertia_bilinear_gradient(const Vec3p& b, const Vec3p& g) {
  Params out;
  out[0] = b[1] * g[1] + b[2] * g[2];
  out[1] = b[0] * g[2] + g[0] * b[2];
  out[2] = -(b[0] * g[1] + g[0] * b[1]);
  out[3] = b[0] * g[0];
  return out;
}

// The plane of a planar chain, fixed at model load (model::detect_planar_structure).
struct Structure {
  bool enabled = false;
  Vec3 normal_world = Vec3::Zero();  // n in the base frame
  Eigen::Matrix<double, 3, 2> basis_world = Eigen::Matrix<double, 3, 2>::Zero();  // (a, b)
  Vec2 gravity = Vec2::Zero();  // the in-plane gravity (its n component reaches no joint)
  // Per body, in body coordinates: the plane frame (a_i, b_i) and n_i, and the joint's motion
  // subspace in that frame ((±1, 0, 0) for a revolute joint, (0, a·u, b·u) for a prismatic one).
  std::vector<Eigen::Matrix<double, 3, 2>> basis;
  std::vector<Vec3> normal;
  std::vector<Vec3p> S;

  // The body's planar parameters from its 10 standard ones (spatial::BodyParams).
  Params reduce(int i, const spatial::BodyParams& p) const {
    const Vec3 h = p.segment<3>(1);
    const Vec3& n = normal[static_cast<std::size_t>(i)];
    const auto& B = basis[static_cast<std::size_t>(i)];
    Params out;
    out[0] = p[0];
    out[1] = B.col(0).dot(h);
    out[2] = B.col(1).dot(h);
    out[3] = n.x() * n.x() * p[4] + 2 * n.x() * n.y() * p[5] + 2 * n.x() * n.z() * p[6] +
             n.y() * n.y() * p[7] + 2 * n.y() * n.z() * p[8] + n.z() * n.z() * p[9];
    return out;
  }
  // The gradient in the 10 standard parameters of a function whose planar gradient is g.
  spatial::BodyParams expand_gradient(int i, const Params& g) const {
    const Vec3& n = normal[static_cast<std::size_t>(i)];
    const auto& B = basis[static_cast<std::size_t>(i)];
    spatial::BodyParams out;
    out[0] = g[0];
    out.segment<3>(1) = B.col(0) * g[1] + B.col(1) * g[2];
    out[4] = n.x() * n.x() * g[3];
    out[5] = 2 * n.x() * n.y() * g[3];
    out[6] = 2 * n.x() * n.z() * g[3];
    out[7] = n.y() * n.y() * g[3];
    out[8] = 2 * n.y() * n.z() * g[3];
    out[9] = n.z() * n.z() * g[3];
    return out;
  }
};

}  // namespace rpbc::planar
