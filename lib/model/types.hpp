#pragma once
// Bounded-size Eigen types for the hot path: a chain has a few dozen joints at most, so every
// per-joint vector and matrix has a compile-time maximum size and never allocates.
#include <Eigen/Core>

namespace rpbc {

inline constexpr int kMaxDof = 32;
inline constexpr int kParamsPerBody = 10;       // m, m*c (3), inertia about the body origin (6)
inline constexpr int kMaxFrictionPerJoint = 2;  // viscous, Coulomb
inline constexpr int kMaxSpringPerJoint = 2;    // stiffness k_s, preload k_s·q_rest
inline constexpr int kMaxStandardParams =
    kMaxDof * (kParamsPerBody + kMaxFrictionPerJoint + kMaxSpringPerJoint);
inline constexpr int kMaxContactPoints = 16;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

using VectorN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using MatrixN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
using Jacobian3 = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof>;
using ParamVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStandardParams, 1>;
using RegressorMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxStandardParams>;

// xᵀ A x for a square A (kinetic energies ½q̇ᵀMq̇, the Lyapunov function's ½rᵀMr): a plain
// loop, which at a few joints costs under half of Eigen's general matrix-vector product.
inline double quadratic_form(const MatrixN& A, const VectorN& x) {
  const Eigen::Index n = x.size();
  double sum = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double column = 0;
    for (Eigen::Index i = 0; i < n; ++i) column += A(i, j) * x[i];
    sum += column * x[j];
  }
  return sum;
}

}  // namespace rpbc
