#pragma once
// Cholesky factor M = L Lᵀ of the mass matrix, for the small dense M of a chain (n ≤ kMaxDof):
// plain loops, no blocking, no allocation, unrolled for the common sizes (mass_factor.cpp).
// Eigen's LLT costs about three times as much at n = 4 (the right-hand side factors M once per
// new q and solves once per call).
#include "model/types.hpp"

namespace rpbc::model {

class MassMatrixFactor {
 public:
  MassMatrixFactor() = default;
  explicit MassMatrixFactor(int n) : L_(n, n), inv_diag_(n) {}

  // Factors M (its lower triangle is read). Returns false when a pivot is ≤ 0, i.e. M is not
  // positive definite; a NaN in M propagates into the factor instead, as with Eigen's LLT.
  bool compute(const MatrixN& M);

  bool ok() const { return ok_; }

  // x = M⁻¹ b by forward and back substitution (x may alias b).
  void solve(const VectorN& b, VectorN& x) const {
    x = b;
    solve_columns(x.data(), 1);
  }

  // B = M⁻¹ B for `cols` columns stored column-major with leading dimension n, in place.
  void solve_columns(double* B, int cols) const;

  const MatrixN& lower() const { return L_; }

 private:
  MatrixN L_;
  VectorN inv_diag_;
  bool ok_ = false;
};

// True when A − shift·1 is positive definite (the lower triangle of the symmetric A is read):
// a Cholesky that stops at the first pivot that is not > 0 (NaN included).
bool positive_definite_above(const MatrixN& A, double shift);

}  // namespace rpbc::model
