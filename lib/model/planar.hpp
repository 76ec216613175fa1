#pragma once
// Planar chains: when every revolute axis is parallel to one plane normal n and every
// prismatic axis lies in the plane (the prosthesis test robot, the 2-link arm), every body's
// velocity stays in the 3-dimensional subspace (ω along n, v in the plane) and only the
// moment about n and the in-plane force reach the joints. The dynamics passes then run on
// 3-vectors, (ω, v_a, v_b) for motion and (μ, F_a, F_b) for force, in each body's plane frame
// (a_i, b_i, n_i): the same recursions as the spatial ones (spatial.hpp), at about a third of
// the arithmetic, and less again for the body force, whose closed form in the plane has four
// coefficients (BodyForceCoefficients). The contact points come from the plane-frame poses too
// (model::update_planar_kinematics); only the 3D passes and the regressor need the 3D kinematics.
#include <vector>

#include "model/spatial.hpp"

namespace rpbc::planar {

// Plain scalars rather than Eigen's 2- and 3-vectors: GCC packs those into SSE registers
// through the stack, and the store-to-load forwarding stalls cost more than the arithmetic.
struct Vec2 {
  double x = 0, y = 0;
};
inline double cross2(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;  // n·(a × b)
}

// (ω, v_a, v_b) for motion, (μ, F_a, F_b) for force.
struct Vec3p {
  double w = 0, x = 0, y = 0;
  static Vec3p Zero() { return {}; }
  Vec3p operator+(const Vec3p& o) const { return {w + o.w, x + o.x, y + o.y}; }
  Vec3p operator-(const Vec3p& o) const { return {w - o.w, x - o.x, y - o.y}; }
  Vec3p& operator+=(const Vec3p& o) {
    w += o.w, x += o.x, y += o.y;
    return *this;
  }
  double dot(const Vec3p& o) const { return w * o.w + x * o.x + y * o.y; }
};
inline Vec3p operator*(double s, const Vec3p& v) {
  return {s * v.w, s * v.x, s * v.y};
}
inline Vec3p operator*(const Vec3p& v, double s) {
  return s * v;
}

// A body's inertial parameters in its plane frame: m, h = m·c (in-plane), and I_n, the moment
// of inertia about the axis n through the body origin.
struct Params {
  double m = 0, hx = 0, hy = 0, I = 0;
  Params& operator+=(const Params& o) {
    m += o.m, hx += o.hx, hy += o.hy, I += o.I;
    return *this;
  }
  Params operator-(const Params& o) const { return {m - o.m, hx - o.hx, hy - o.hy, I - o.I}; }
};
inline Params operator*(double s, const Params& p) {
  return {s * p.m, s * p.hx, s * p.hy, s * p.I};
}
inline double dot(const Params& a, const Params& b) {
  return a.m * b.m + a.hx * b.hx + a.hy * b.hy + a.I * b.I;
}

// Parent → child: v_child = R (v + ω n×r) with r the child origin in the parent's plane frame.
struct Transform {
  double R00 = 1, R01 = 0, R10 = 0, R11 = 1;
  double rx = 0, ry = 0;

  Vec3p apply_motion(const Vec3p& m) const {
    const double vx = m.x - m.w * ry, vy = m.y + m.w * rx;  // v + ω n×r
    return {m.w, R00 * vx + R01 * vy, R10 * vx + R11 * vy};
  }
  Vec3p apply_transpose_force(const Vec3p& f) const {
    const double Fx = R00 * f.x + R10 * f.y, Fy = R01 * f.x + R11 * f.y;
    return {f.w + cross2(rx, ry, Fx, Fy), Fx, Fy};
  }
};

inline Vec3p cross_motion(const Vec3p& a, const Vec3p& b) {
  // (0, ω_a n×v_b − ω_b n×v_a), n×v = (−v_y, v_x)
  return {0.0, -a.w * b.y + b.w * a.y, a.w * b.x - b.w * a.x};
}
inline Vec3p cross_force(const Vec3p& m, const Vec3p& f) {
  return {cross2(m.x, m.y, f.x, f.y), -m.w * f.y, m.w * f.x};
}
// I·V: (I_n ω + h × v, m v − h × ω).
inline Vec3p inertia_times(const Params& p, const Vec3p& v) {
  return {p.I * v.w + cross2(p.hx, p.hy, v.x, v.y), p.m * v.x - v.w * p.hy, p.m * v.y + v.w * p.hx};
}
// The Slotine–Li body force f = I(Ar + ½V×Vr) + ½(V×*(I Vr) + Vr×*(I V)) (recursion.hpp) is
// linear in the planar parameters p = (m, h_x, h_y, I_n), f = G p, and in the plane G has four
// distinct entries: with ω = V_ω,
//   G = [[0, α, −β, γ], [β, δ, −γ, 0], [α, γ, δ, 0]],
//   α = Ar_y + ω Vr_x,  β = Ar_x − ω Vr_y,  γ = Ar_ω,  δ = −ω Vr_ω,
// since the terms of ½V×Vr and of the two ½(·×*·) cancel in pairs. With Vr = V and Ar = A it is
// the Newton–Euler force I A + V×*(I V).
struct BodyForceCoefficients {
  double alpha = 0, beta = 0, gamma = 0, delta = 0;
};
inline BodyForceCoefficients body_force_coefficients(const Vec3p& V, const Vec3p& Vr,
                                                     const Vec3p& Ar) {
  return {Ar.y + V.w * Vr.x, Ar.x - V.w * Vr.y, Ar.w, -V.w * Vr.w};
}
// f = G p.
inline Vec3p body_force(const BodyForceCoefficients& c, const Params& p) {
  return {c.alpha * p.hx - c.beta * p.hy + c.gamma * p.I,
          c.beta * p.m + c.delta * p.hx - c.gamma * p.hy,
          c.alpha * p.m + c.gamma * p.hx + c.delta * p.hy};
}
// Gᵀν, the planar gradient of ν·f.
inline Params body_force_gradient(const BodyForceCoefficients& c, const Vec3p& nu) {
  return {c.beta * nu.x + c.alpha * nu.y, c.alpha * nu.w + c.delta * nu.x + c.gamma * nu.y,
          -c.beta * nu.w - c.gamma * nu.x + c.delta * nu.y, c.gamma * nu.w};
}
// A child's parameters in the parent's plane frame (the planar Xᵀ I X).
inline Params to_parent(const Transform& X, const Params& p) {
  const double hx = X.R00 * p.hx + X.R10 * p.hy, hy = X.R01 * p.hx + X.R11 * p.hy;  // Rᵀh
  return {p.m, p.m * X.rx + hx, p.m * X.ry + hy,
          p.I + p.m * (X.rx * X.rx + X.ry * X.ry) + 2 * (X.rx * hx + X.ry * hy)};
}

// A body's plane frame in the base's: W maps the body's plane coordinates to the base's, o is
// the body origin in base plane coordinates (W_i = W_{i−1} R_iᵀ, o_i = o_{i−1} + W_{i−1} r_i).
struct WorldPose {
  double W00 = 1, W01 = 0, W10 = 0, W11 = 1;
  double ox = 0, oy = 0;
};

// The plane of a planar chain, fixed at model load (model::detect_planar_structure).
struct Structure {
  bool enabled = false;
  Vec3 normal_world = Vec3::Zero();  // n in the base frame
  Eigen::Matrix<double, 3, 2> basis_world = Eigen::Matrix<double, 3, 2>::Zero();  // (a, b)
  Vec2 gravity;  // the in-plane gravity (its n component reaches no joint)
  // Per body, in body coordinates: the plane frame (a_i, b_i) and n_i, and the joint's motion
  // subspace in that frame ((±1, 0, 0) for a revolute joint, (0, a·u, b·u) for a prismatic one).
  std::vector<Eigen::Matrix<double, 3, 2>> basis;
  std::vector<Vec3> normal;
  std::vector<Vec3p> S;
  // Per joint, the plane-frame transform's constants: a revolute joint turns the plane frame
  // by −σq (σ = ±1, its axis along ±n), R = [[c, σs], [−σs, c]], about a fixed offset r0; a
  // prismatic one keeps R = 1 and moves r = r0 + dr·q.
  std::vector<double> sigma;
  std::vector<Vec2> r0, dr;
  // Per body, its origin's coordinate along n: fixed, since no joint moves a body along n.
  std::vector<double> offset_n;

  // The body's planar parameters from its 10 standard ones (spatial::BodyParams order), read
  // as scalars: a copy into an Eigen 10-vector re-read as 3-vectors stalls store forwarding.
  Params reduce(int i, const double* p) const {
    const Vec3& n = normal[static_cast<std::size_t>(i)];
    const auto& B = basis[static_cast<std::size_t>(i)];
    const double nx = n.x(), ny = n.y(), nz = n.z();
    return {p[0], B(0, 0) * p[1] + B(1, 0) * p[2] + B(2, 0) * p[3],
            B(0, 1) * p[1] + B(1, 1) * p[2] + B(2, 1) * p[3],
            nx * nx * p[4] + 2 * nx * ny * p[5] + 2 * nx * nz * p[6] + ny * ny * p[7] +
                2 * ny * nz * p[8] + nz * nz * p[9]};
  }
  // Writes the gradient in the 10 standard parameters of a function whose planar gradient is
  // g to out[0..9].
  void expand_gradient(int i, const Params& g, double* out) const {
    const Vec3& n = normal[static_cast<std::size_t>(i)];
    const auto& B = basis[static_cast<std::size_t>(i)];
    out[0] = g.m;
    for (int k = 0; k < 3; ++k) out[1 + k] = B(k, 0) * g.hx + B(k, 1) * g.hy;
    out[4] = n.x() * n.x() * g.I;
    out[5] = 2 * n.x() * n.y() * g.I;
    out[6] = 2 * n.x() * n.z() * g.I;
    out[7] = n.y() * n.y() * g.I;
    out[8] = 2 * n.y() * n.z() * g.I;
    out[9] = n.z() * n.z() * g.I;
  }
};

}  // namespace rpbc::planar
