#include "sim/sundials_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rpbc::sim::kernels {

namespace {

double* data(N_Vector v) {
  return NV_DATA_S(v);
}
sunindextype length(N_Vector v) {
  return NV_LENGTH_S(v);
}

// Element-wise loops read every operand of element i before writing it, so any aliasing of
// the output with an input (as CVODE does) is safe.
void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(double c, N_Vector z) {
  std::fill(data(z), data(z) + length(z), c);
}
void prod(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}
void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = c * xd[i];
}
void abs(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = std::abs(xd[i]);
}
void inv(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void add_const(N_Vector x, double b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] + b;
}
double wsqrsum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  double sum = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return sum;
}
double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum(x, w) / static_cast<double>(length(x)));
}
double max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}
// z = Σ c_k X_k.
int linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  double* zd = data(z);
  const sunindextype n = length(z);
  for (sunindextype i = 0; i < n; ++i) {
    double s = c[0] * data(X[0])[i];
    for (int k = 1; k < nvec; ++k) s += c[k] * data(X[k])[i];
    zd[i] = s;
  }
  return 0;
}
// Z_k = a_k x + Y_k.
int scale_add_multi(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  const double* xd = data(x);
  const sunindextype n = length(x);
  for (int k = 0; k < nvec; ++k) {
    const double* yd = data(Y[k]);
    double* zd = data(Z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}

// Dense matrices: column-major, contiguous (SM_DATA_D), leading dimension = rows.
int mat_zero(SUNMatrix A) {
  std::fill(SM_DATA_D(A), SM_DATA_D(A) + SM_LDATA_D(A), 0.0);
  return 0;
}
int mat_copy(SUNMatrix A, SUNMatrix B) {  // B = A
  std::copy(SM_DATA_D(A), SM_DATA_D(A) + SM_LDATA_D(A), SM_DATA_D(B));
  return 0;
}
int mat_scale_add_identity(double c, SUNMatrix A) {  // A = c A + I
  double* a = SM_DATA_D(A);
  const sunindextype rows = SM_ROWS_D(A), cols = SM_COLUMNS_D(A);
  for (sunindextype i = 0; i < SM_LDATA_D(A); ++i) a[i] *= c;
  for (sunindextype j = 0; j < std::min(rows, cols); ++j) a[j * rows + j] += 1.0;
  return 0;
}
SUNMatrix mat_clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) install_dense_matrix_ops(B);
  return B;
}

struct LuContent {
  std::vector<sunindextype> pivots;
  sunindextype last_flag = 0;
};
LuContent& lu(SUNLinearSolver S) {
  return *static_cast<LuContent*>(S->content);
}

SUNLinearSolver_Type lu_type(SUNLinearSolver) {
  return SUNLINEARSOLVER_DIRECT;
}
SUNLinearSolver_ID lu_id(SUNLinearSolver) {
  return SUNLINEARSOLVER_CUSTOM;
}
int lu_initialize(SUNLinearSolver S) {
  lu(S).last_flag = 0;
  return SUNLS_SUCCESS;
}
// PA = LU in place (unit lower L below the diagonal), row interchanges in `pivots`.
int lu_setup(SUNLinearSolver S, SUNMatrix A) {
  LuContent& c = lu(S);
  const sunindextype n = SM_ROWS_D(A);
  double* a = SM_DATA_D(A);
  for (sunindextype k = 0; k < n; ++k) {
    double* ck = a + k * n;
    sunindextype p = k;
    for (sunindextype i = k + 1; i < n; ++i)
      if (std::abs(ck[i]) > std::abs(ck[p])) p = i;
    c.pivots[k] = p;
    if (ck[p] == 0) {
      c.last_flag = k + 1;
      return SUNLS_LUFACT_FAIL;  // recoverable: CVODE retries with a smaller step
    }
    if (p != k)
      for (sunindextype j = 0; j < n; ++j) std::swap(a[j * n + k], a[j * n + p]);
    const double inv_pivot = 1.0 / ck[k];
    for (sunindextype i = k + 1; i < n; ++i) ck[i] *= inv_pivot;
    for (sunindextype j = k + 1; j < n; ++j) {
      double* cj = a + j * n;
      const double akj = cj[k];
      if (akj != 0)
        for (sunindextype i = k + 1; i < n; ++i) cj[i] -= akj * ck[i];
    }
  }
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}
int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double) {
  const LuContent& c = lu(S);
  const sunindextype n = SM_ROWS_D(A);
  const double* a = SM_DATA_D(A);
  double* xd = data(x);
  if (xd != data(b)) std::copy(data(b), data(b) + n, xd);
  // The row interchanges swapped whole rows, L's columns included: apply them all first.
  for (sunindextype k = 0; k < n; ++k)
    if (c.pivots[k] != k) std::swap(xd[k], xd[c.pivots[k]]);
  for (sunindextype k = 0; k < n; ++k) {
    const double* ck = a + k * n;
    for (sunindextype i = k + 1; i < n; ++i) xd[i] -= ck[i] * xd[k];
  }
  for (sunindextype k = n - 1; k >= 0; --k) {
    const double* ck = a + k * n;
    xd[k] /= ck[k];
    for (sunindextype i = 0; i < k; ++i) xd[i] -= ck[i] * xd[k];
  }
  return SUNLS_SUCCESS;
}
sunindextype lu_last_flag(SUNLinearSolver S) {
  return lu(S).last_flag;
}
int lu_space(SUNLinearSolver S, long* real_words, long* int_words) {
  *real_words = 0;
  *int_words = static_cast<long>(lu(S).pivots.size());
  return SUNLS_SUCCESS;
}
int lu_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  delete static_cast<LuContent*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

void install_vector_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = scale;
  ops->nvabs = abs;
  ops->nvinv = inv;
  ops->nvaddconst = add_const;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwsqrsumlocal = wsqrsum;
  ops->nvmaxnorm = max_norm;
  ops->nvmaxnormlocal = max_norm;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
}

void install_dense_matrix_ops(SUNMatrix A) {
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scale_add_identity;
  A->ops->clone = mat_clone;
}

SUNLinearSolver dense_lu_solver(sunindextype n, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->content = new LuContent{std::vector<sunindextype>(static_cast<std::size_t>(n), 0), 0};
  S->ops->gettype = lu_type;
  S->ops->getid = lu_id;
  S->ops->initialize = lu_initialize;
  S->ops->setup = lu_setup;
  S->ops->solve = lu_solve;
  S->ops->lastflag = lu_last_flag;
  S->ops->space = lu_space;
  S->ops->free = lu_free;
  return S;
}

}  // namespace rpbc::sim::kernels
