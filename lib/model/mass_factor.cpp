#include "model/mass_factor.hpp"

#include <cmath>
#include <cstddef>
#include <type_traits>

namespace rpbc::model {

namespace {

// Calls f(std::integral_constant<int, n>) for the sizes worth unrolling, f(integral_constant<0>)
// (runtime n) otherwise. The kernels below do the same operations in the same order for every
// size, so the unrolled ones give the bits of the general one.
template <class F>
decltype(auto) with_fixed_size(int n, F&& f) {
  switch (n) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 5:
      return f(std::integral_constant<int, 5>{});
    case 6:
      return f(std::integral_constant<int, 6>{});
    case 7:
      return f(std::integral_constant<int, 7>{});
    case 8:
      return f(std::integral_constant<int, 8>{});
    default:
      return f(std::integral_constant<int, 0>{});
  }
}

// L Lᵀ = A (column-major, leading dimension n; A's lower triangle read) with the pivots'
// reciprocals: one division per column, since the substitutions multiply by them (a chain of
// divisions would set their latency). False at a pivot ≤ 0.
template <int kN>
bool factor(const double* A, int n_runtime, double* L, double* inv_diag) {
  const int n = kN > 0 ? kN : n_runtime;
  for (int j = 0; j < n; ++j) {
    double d = A[j + j * n];
    for (int k = 0; k < j; ++k) d -= L[j + k * n] * L[j + k * n];
    if (d <= 0) return false;
    const double l_jj = std::sqrt(d), inv = 1.0 / l_jj;
    L[j + j * n] = l_jj;
    inv_diag[j] = inv;
    for (int i = j + 1; i < n; ++i) {
      double s = A[i + j * n];
      for (int k = 0; k < j; ++k) s -= L[i + k * n] * L[j + k * n];
      L[i + j * n] = s * inv;
    }
  }
  return true;
}

// x = (L Lᵀ)⁻¹ x for `cols` columns of leading dimension n: L y = x, then Lᵀ x = y.
template <int kN>
void substitute(const double* L, const double* inv_diag, int n_runtime, double* B, int cols) {
  const int n = kN > 0 ? kN : n_runtime;
  for (int c = 0; c < cols; ++c) {
    double* x = B + static_cast<std::ptrdiff_t>(c) * n;
    for (int i = 0; i < n; ++i) {
      double s = x[i];
      for (int k = 0; k < i; ++k) s -= L[i + k * n] * x[k];
      x[i] = s * inv_diag[i];
    }
    for (int i = n - 1; i >= 0; --i) {
      double s = x[i];
      for (int k = i + 1; k < n; ++k) s -= L[k + i * n] * x[k];
      x[i] = s * inv_diag[i];
    }
  }
}

// The Cholesky of A − shift·1 into a local triangle, stopping at a pivot that is not > 0.
template <int kN>
bool shifted_factor_exists(const double* A, int n_runtime, double shift) {
  const int n = kN > 0 ? kN : n_runtime;
  double L[kMaxDof][kMaxDof];
  for (int j = 0; j < n; ++j) {
    double d = A[j + j * n] - shift;
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > 0)) return false;
    L[j][j] = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double s = A[i + j * n];
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      L[i][j] = s / L[j][j];
    }
  }
  return true;
}

}  // namespace

bool MassMatrixFactor::compute(const MatrixN& M) {
  const int n = static_cast<int>(M.rows());
  L_.resize(n, n);
  inv_diag_.resize(n);
  ok_ = with_fixed_size(n, [&](auto size) {
    return factor<decltype(size)::value>(M.data(), n, L_.data(), inv_diag_.data());
  });
  return ok_;
}

void MassMatrixFactor::solve_columns(double* B, int cols) const {
  const int n = static_cast<int>(L_.rows());
  with_fixed_size(n, [&](auto size) {
    substitute<decltype(size)::value>(L_.data(), inv_diag_.data(), n, B, cols);
  });
}

bool positive_definite_above(const MatrixN& A, double shift) {
  const int n = static_cast<int>(A.rows());
  return with_fixed_size(n, [&](auto size) {
    return shifted_factor_exists<decltype(size)::value>(A.data(), n, shift);
  });
}

}  // namespace rpbc::model
