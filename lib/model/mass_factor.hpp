#pragma once
// Cholesky factor M = L Lᵀ of the mass matrix, for the small dense M of a chain (n ≤ kMaxDof):
// plain loops, no blocking, no allocation. Eigen's LLT costs about three times as much at
// n = 4 (the right-hand side factors M once per new q and solves once per call).
#include <cmath>
#include <cstddef>

#include "model/types.hpp"

namespace rpbc::model {

class MassMatrixFactor {
 public:
  MassMatrixFactor() = default;
  explicit MassMatrixFactor(int n) : L_(n, n), inv_diag_(n) {}

  // Factors M (its lower triangle is read). Returns false when a pivot is ≤ 0, i.e. M is not
  // positive definite; a NaN in M propagates into the factor instead, as with Eigen's LLT.
  bool compute(const MatrixN& M) {
    const int n = static_cast<int>(M.rows());
    L_.resize(n, n);
    inv_diag_.resize(n);
    ok_ = true;
    for (int j = 0; j < n; ++j) {
      double d = M(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (d <= 0) {
        ok_ = false;
        return false;
      }
      // One division per column: the substitutions multiply by the reciprocal (a chain of
      // divisions would set their latency).
      const double l_jj = std::sqrt(d), inv = 1.0 / l_jj;
      L_(j, j) = l_jj;
      inv_diag_[j] = inv;
      for (int i = j + 1; i < n; ++i) {
        double s = M(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s * inv;
      }
    }
    return true;
  }

  bool ok() const { return ok_; }

  // x = M⁻¹ b by forward and back substitution (x may alias b).
  void solve(const VectorN& b, VectorN& x) const {
    x = b;
    substitute(x.data());
  }

  // B = M⁻¹ B for `cols` columns stored column-major with leading dimension n, in place.
  void solve_columns(double* B, int cols) const {
    const auto n = static_cast<std::ptrdiff_t>(L_.rows());
    for (int c = 0; c < cols; ++c) substitute(B + c * n);
  }

  const MatrixN& lower() const { return L_; }

 private:
  // x = M⁻¹ x: L y = x, then Lᵀ x = y.
  void substitute(double* x) const {
    const int n = static_cast<int>(L_.rows());
    const double* L = L_.data();  // column-major, leading dimension n
    for (int i = 0; i < n; ++i) {
      double s = x[i];
      for (int k = 0; k < i; ++k) s -= L[i + k * n] * x[k];
      x[i] = s * inv_diag_[i];
    }
    for (int i = n - 1; i >= 0; --i) {
      double s = x[i];
      for (int k = i + 1; k < n; ++k) s -= L[k + i * n] * x[k];
      x[i] = s * inv_diag_[i];
    }
  }

  MatrixN L_;
  VectorN inv_diag_;
  bool ok_ = false;
};

}  // namespace rpbc::model
