#pragma once
// Spatial (6D) algebra in Featherstone's convention, in body coordinates.
// Motion vectors are (angular, linear) = (ω, v); force vectors are (moment, force) = (n, f).
#include <Eigen/Geometry>
#include <cmath>

#include "model/types.hpp"

namespace rpbc::spatial {

inline Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

// A rigid transform from a parent frame to a child frame: E rotates parent coordinates into
// child coordinates, r is the child origin in parent coordinates.
struct Transform {
  Mat3 E = Mat3::Identity();
  Vec3 r = Vec3::Zero();

  // X·m: a parent-frame motion vector expressed in the child frame.
  Vec6 apply_motion(const Vec6& m) const {
    Vec6 out;
    out.head<3>() = E * m.head<3>();
    out.tail<3>() = E * (m.tail<3>() - r.cross(m.head<3>()));
    return out;
  }
  // Xᵀ·f: a child-frame force expressed in the parent frame (moment about the parent origin).
  Vec6 apply_transpose_force(const Vec6& f) const {
    Vec6 out;
    const Vec3 f_lin = E.transpose() * f.tail<3>();
    out.head<3>() = E.transpose() * f.head<3>() + r.cross(f_lin);
    out.tail<3>() = f_lin;
    return out;
  }
  Mat6 motion_matrix() const {
    Mat6 X = Mat6::Zero();
    X.topLeftCorner<3, 3>() = E;
    X.bottomRightCorner<3, 3>() = E;
    X.bottomLeftCorner<3, 3>() = -E * skew(r);
    return X;
  }
};

// m1 × m2 (motion cross motion).
inline Vec6 cross_motion(const Vec6& a, const Vec6& b) {
  Vec6 out;
  out.head<3>() = a.head<3>().cross(b.head<3>());
  out.tail<3>() = a.head<3>().cross(b.tail<3>()) + a.tail<3>().cross(b.head<3>());
  return out;
}
// m × f (motion cross force), the ×* operator.
inline Vec6 cross_force(const Vec6& a, const Vec6& f) {
  Vec6 out;
  out.head<3>() = a.head<3>().cross(f.head<3>()) + a.tail<3>().cross(f.tail<3>());
  out.tail<3>() = a.head<3>().cross(f.tail<3>());
  return out;
}
inline Mat6 cross_force_matrix(const Vec6& a) {
  Mat6 X = Mat6::Zero();
  X.topLeftCorner<3, 3>() = skew(a.head<3>());
  X.topRightCorner<3, 3>() = skew(a.tail<3>());
  X.bottomRightCorner<3, 3>() = skew(a.head<3>());
  return X;
}

// The 10 standard inertial parameters of one body, about the body-frame origin:
// π = (m, hx, hy, hz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz) with h = m·c.
using BodyParams = Eigen::Matrix<double, 10, 1>;

inline Mat3 rotational_inertia(const BodyParams& p) {
  Mat3 I;
  I << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
  return I;
}

// I·V for the spatial inertia with parameters p: (I_o ω + h × v, m v − h × ω).
inline Vec6 inertia_times(const BodyParams& p, const Vec6& V) {
  const Vec3 w = V.head<3>(), v = V.tail<3>();
  const Vec3 h = p.segment<3>(1);
  Vec6 out;
  out[0] = p[4] * w[0] + p[5] * w[1] + p[6] * w[2];
  out[1] = p[5] * w[0] + p[7] * w[1] + p[8] * w[2];
  out[2] = p[6] * w[0] + p[8] * w[1] + p[9] * w[2];
  out.head<3>() += h.cross(v);
  out.tail<3>() = p[0] * v - h.cross(w);
  return out;
}

inline Mat6 inertia_matrix(const BodyParams& p) {
  Mat6 I = Mat6::Zero();
  I.topLeftCorner<3, 3>() = rotational_inertia(p);
  const Mat3 hx = skew(p.segment<3>(1));
  I.topRightCorner<3, 3>() = hx;
  I.bottomLeftCorner<3, 3>() = -hx;
  I.bottomRightCorner<3, 3>() = p[0] * Mat3::Identity();
  return I;
}

// The parameters of a child body's inertia expressed in its parent's frame (Xᵀ I X), with
// X the parent→child transform: h' = m r + Eᵀh, I' = Eᵀ I_o E + m(|r|²1 − r rᵀ)
// + 2(r·h')1 − r h'ᵀ − h' rᵀ with h' here the rotated first moment Eᵀh (no division by m).
inline BodyParams to_parent(const Transform& X, const BodyParams& p) {
  const double m = p[0];
  const Vec3 hr = X.E.transpose() * p.segment<3>(1);
  const Mat3 Ir = X.E.transpose() * rotational_inertia(p) * X.E;
  const Vec3& r = X.r;
  const Mat3 shift = m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose()) +
                     2 * r.dot(hr) * Mat3::Identity() - r * hr.transpose() - hr * r.transpose();
  const Mat3 I = Ir + shift;
  BodyParams out;
  out[0] = m;
  out.segment<3>(1) = m * r + hr;
  out[4] = I(0, 0), out[5] = I(0, 1), out[6] = I(0, 2);
  out[7] = I(1, 1), out[8] = I(1, 2), out[9] = I(2, 2);
  return out;
}

// g(β, γ) with β·(I γ) = g(β, γ)·π: the gradient of the inertia bilinear form in π.
inline BodyParams inertia_bilinear_gradient(const Vec6& beta, const Vec6& gamma) {
  const Vec3 bw = beta.head<3>(), bv = beta.tail<3>(), gw = gamma.head<3>(), gv = gamma.tail<3>();
  BodyParams g;
  g[0] = bv.dot(gv);
  g.segment<3>(1) = gv.cross(bw) - gw.cross(bv);
  g[4] = bw[0] * gw[0];
  g[5] = bw[0] * gw[1] + bw[1] * gw[0];
  g[6] = bw[0] * gw[2] + bw[2] * gw[0];
  g[7] = bw[1] * gw[1];
  g[8] = bw[1] * gw[2] + bw[2] * gw[1];
  g[9] = bw[2] * gw[2];
  return g;
}

// Φ(V) with I·V = Φ(V)·π: the 6×10 matrix that makes the product linear in the parameters.
using BodyRegressor = Eigen::Matrix<double, 6, 10>;
inline BodyRegressor inertia_regressor(const Vec6& V) {
  const Vec3 w = V.head<3>(), v = V.tail<3>();
  BodyRegressor Phi = BodyRegressor::Zero();
  Phi.block<3, 3>(0, 1) = -skew(v);  // h × v = −v × h
  Phi(0, 4) = w[0], Phi(0, 5) = w[1], Phi(0, 6) = w[2];
  Phi(1, 5) = w[0], Phi(1, 7) = w[1], Phi(1, 8) = w[2];
  Phi(2, 6) = w[0], Phi(2, 8) = w[1], Phi(2, 9) = w[2];
  Phi.block<3, 1>(3, 0) = v;
  Phi.block<3, 3>(3, 1) = skew(w);  // −h × ω = ω × h
  return Phi;
}

// Rotation about a unit axis (Rodrigues) given the angle's cosine and sine.
inline Mat3 axis_rotation(const Vec3& axis, double c, double s) {
  const double t = 1 - c;
  const double x = axis.x(), y = axis.y(), z = axis.z();
  Mat3 R;
  R << t * x * x + c, t * x * y - s * z, t * x * z + s * y,  //
      t * x * y + s * z, t * y * y + c, t * y * z - s * x,   //
      t * x * z - s * y, t * y * z + s * x, t * z * z + c;
  return R;
}
inline Mat3 axis_rotation(const Vec3& axis, double angle) {
  return axis_rotation(axis, std::cos(angle), std::sin(angle));
}

}  // namespace rpbc::spatial
