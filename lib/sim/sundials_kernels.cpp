#include "sim/sundials_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace rpbc::sim::kernels {

namespace {

double* data(N_Vector v) {
  return NV_DATA_S(v);
}
sunindextype length(N_Vector v) {
  return NV_LENGTH_S(v);
}

thread_local LinearCombinationProbe* armed_probe = nullptr;

void record_probe(int nvec, const N_Vector* X) {
  LinearCombinationProbe& p = *armed_probe;
  p.nvec = nvec <= LinearCombinationProbe::kMaxVectors ? nvec : -1;
  for (int k = 0; k < p.nvec; ++k) p.X[k] = X[k];
}

// The operations for a vector of N elements, N known at compile time (the closed loop has
// 2n + m states, a few to a few dozen; the loops unroll and the stores need no aliasing checks),
// or N = 0 for any length. Element-wise loops read every operand of element i before writing
// it, so any aliasing of the output with an input (as CVODE does) is safe.
template <int N>
struct VectorOps {
  static sunindextype size(N_Vector v) { return N > 0 ? N : length(v); }
  static void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
    const double *xd = data(x), *yd = data(y);
    double* zd = data(z);
    for (sunindextype i = 0, n = size(x); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
  static void scale(double c, N_Vector x, N_Vector z) {
    const double* xd = data(x);
    double* zd = data(z);
    for (sunindextype i = 0, n = size(x); i < n; ++i) zd[i] = c * xd[i];
  }
  static double wsqrsum(N_Vector x, N_Vector w) {
    const double *xd = data(x), *wd = data(w);
    double sum = 0;
    for (sunindextype i = 0, n = size(x); i < n; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
    return sum;
  }
  static double wrms_norm(N_Vector x, N_Vector w) {
    return std::sqrt(wsqrsum(x, w) / static_cast<double>(size(x)));
  }
  // z = Σ c_k X_k, summed in k order for each element (z may be any X_k).
  static int linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
    if (nvec < 1) return -1;
    if (armed_probe) record_probe(nvec, X);
    double* zd = data(z);
    const sunindextype n = size(z);
    if constexpr (N > 0) {
      double s[N];
      const double* x0 = data(X[0]);
      for (sunindextype i = 0; i < N; ++i) s[i] = c[0] * x0[i];
      for (int k = 1; k < nvec; ++k) {
        const double* xk = data(X[k]);
        const double ck = c[k];
        for (sunindextype i = 0; i < N; ++i) s[i] += ck * xk[i];
      }
      std::copy(s, s + N, zd);
    } else {
      for (sunindextype i = 0; i < n; ++i) {
        double s = c[0] * data(X[0])[i];
        for (int k = 1; k < nvec; ++k) s += c[k] * data(X[k])[i];
        zd[i] = s;
      }
    }
    return 0;
  }
  // Z_k = c_k X_k (CVODE rescales its history in place, Z = X, when the step size changes).
  static int scale_vector_array(int nvec, double* c, N_Vector* X, N_Vector* Z) {
    if (nvec < 1) return -1;
    for (int k = 0; k < nvec; ++k) {
      const double* xd = data(X[k]);
      double* zd = data(Z[k]);
      const double ck = c[k];
      for (sunindextype i = 0, n = size(X[k]); i < n; ++i) zd[i] = ck * xd[i];
    }
    return 0;
  }
  // Z_k = a_k x + Y_k.
  static int scale_add_multi(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
    if (nvec < 1) return -1;
    const double* xd = data(x);
    const sunindextype n = size(x);
    for (int k = 0; k < nvec; ++k) {
      const double* yd = data(Y[k]);
      double* zd = data(Z[k]);
      for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
    }
    return 0;
  }
};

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
double max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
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

// PA = LU in place (unit lower L below the diagonal), row interchanges in `pivots`; N as in
// VectorOps (0: the size from the matrix). The operations and their order do not depend on N.
template <int N>
int lu_factor(double* a, sunindextype n_any, sunindextype* pivots, sunindextype& last_flag) {
  const sunindextype n = N > 0 ? N : n_any;
  for (sunindextype k = 0; k < n; ++k) {
    double* ck = a + k * n;
    sunindextype p = k;
    for (sunindextype i = k + 1; i < n; ++i)
      if (std::abs(ck[i]) > std::abs(ck[p])) p = i;
    pivots[k] = p;
    if (ck[p] == 0) {
      last_flag = k + 1;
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
  last_flag = 0;
  return SUNLS_SUCCESS;
}
template <int N>
void lu_substitute(const double* a, sunindextype n_any, const sunindextype* pivots, double* xd) {
  const sunindextype n = N > 0 ? N : n_any;
  // The row interchanges swapped whole rows, L's columns included: apply them all first.
  for (sunindextype k = 0; k < n; ++k)
    if (pivots[k] != k) std::swap(xd[k], xd[pivots[k]]);
  for (sunindextype k = 0; k < n; ++k) {
    const double* ck = a + k * n;
    for (sunindextype i = k + 1; i < n; ++i) xd[i] -= ck[i] * xd[k];
  }
  for (sunindextype k = n - 1; k >= 0; --k) {
    const double* ck = a + k * n;
    xd[k] /= ck[k];
    for (sunindextype i = 0; i < k; ++i) xd[i] -= ck[i] * xd[k];
  }
}

// The sizes with compiled-in kernels: every closed loop of a chain of up to 16 joints with
// its compensator states fits; longer vectors take the N = 0 versions.
constexpr int kFixedSizes = 48;

// One LU factorization of size n: its row interchanges and the kernels of that size.
struct Factorization {
  std::vector<sunindextype> pivots;
  int (*factor)(double*, sunindextype, sunindextype*, sunindextype&) = nullptr;
  void (*substitute)(const double*, sunindextype, const sunindextype*, double*) = nullptr;
};

struct LuContent {
  Factorization whole;
  sunindextype last_flag = 0;
  // Elimination of the kinematic rows (see dense_lu_solver): k rows hinted, `eliminated`
  // (0 or k) at the last setup; the column factors c, the block A_21 and the reduced matrix
  // S = A_22 − A_21 C in LU form.
  sunindextype kinematic_rows = 0, eliminated = 0;
  long eliminated_setups = 0;  // setups that took the elimination
  std::vector<double> c, A21, reduced, y;
  // (Its substitute is not called: eliminated_solve<M> inlines lu_substitute<M>.)
  Factorization schur;
  void (*solve_eliminated)(LuContent&, sunindextype, sunindextype, double*) = nullptr;
};
LuContent& lu(SUNLinearSolver S) {
  return *static_cast<LuContent*>(S->content);
}

// Picks the instance of F for size n: F<n> for 1 ≤ n ≤ kFixedSizes, else F<0>.
template <template <int> class Pick, int... I>
auto pick_size(sunindextype n, std::integer_sequence<int, I...>) {
  using Value = decltype(Pick<0>::value());
  Value chosen = Pick<0>::value();
  ((n == I + 1 ? (chosen = Pick<I + 1>::value(), 0) : 0), ...);
  return chosen;
}
template <template <int> class Pick>
auto pick_size(sunindextype n) {
  return pick_size<Pick>(n, std::make_integer_sequence<int, kFixedSizes>{});
}
template <int N>
struct PickFactor {
  static auto value() { return &lu_factor<N>; }
};
template <int N>
struct PickSubstitute {
  static auto value() { return &lu_substitute<N>; }
};
Factorization make_factorization(sunindextype n) {
  return {std::vector<sunindextype>(static_cast<std::size_t>(n), 0), pick_size<PickFactor>(n),
          pick_size<PickSubstitute>(n)};
}
struct VectorOpTable {
  void (*linear_sum)(double, N_Vector, double, N_Vector, N_Vector);
  void (*scale)(double, N_Vector, N_Vector);
  double (*wrms_norm)(N_Vector, N_Vector);
  double (*wsqrsum)(N_Vector, N_Vector);
  int (*linear_combination)(int, double*, N_Vector*, N_Vector);
  int (*scale_add_multi)(int, double*, N_Vector, N_Vector*, N_Vector*);
  int (*scale_vector_array)(int, double*, N_Vector*, N_Vector*);
};
template <int N>
struct PickVectorOps {
  static VectorOpTable value() {
    using V = VectorOps<N>;
    return {V::linear_sum,         V::scale,           V::wrms_norm,         V::wsqrsum,
            V::linear_combination, V::scale_add_multi, V::scale_vector_array};
  }
};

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
// True when rows 0..k−1 of the N × N matrix a are those of ẋ_i = x_{k+i}'s Newton matrix:
// 1 on the diagonal, c_i at column k + i, exact zeros elsewhere.
bool has_kinematic_rows(const double* a, sunindextype N, sunindextype k) {
  for (sunindextype i = 0; i < k; ++i)
    for (sunindextype j = 0; j < N; ++j) {
      const double v = a[j * N + i];
      if (j == k + i) continue;
      if (v != (j == i ? 1.0 : 0.0)) return false;
    }
  return true;
}

int lu_setup(SUNLinearSolver S, SUNMatrix A) {
  LuContent& c = lu(S);
  const sunindextype N = SM_ROWS_D(A), k = c.kinematic_rows;
  c.eliminated = 0;
  if (N != static_cast<sunindextype>(c.whole.pivots.size())) {
    c.last_flag = 0;
    return SUNLS_ILL_INPUT;
  }
  double* a = SM_DATA_D(A);
  if (k == 0 || !has_kinematic_rows(a, N, k))
    return c.whole.factor(a, N, c.whole.pivots.data(), c.last_flag);
  // [[1, C, 0], [A_21, A_22]] x = b: x_1 = b_1 − C x_2 and (A_22 − A_21 C) x_2 = b_2 − A_21 b_1,
  // C = diag(c_i) on the first k columns of the second block. The unit diagonal is the pivot
  // of the first block; partial pivoting applies within the Schur complement.
  const sunindextype m = N - k;
  for (sunindextype i = 0; i < k; ++i) c.c[i] = a[(k + i) * N + i];
  for (sunindextype j = 0; j < k; ++j)
    for (sunindextype r = 0; r < m; ++r) c.A21[j * m + r] = a[j * N + k + r];
  for (sunindextype j = 0; j < m; ++j)
    for (sunindextype r = 0; r < m; ++r) {
      double v = a[(k + j) * N + k + r];
      if (j < k) v -= c.A21[j * m + r] * c.c[j];
      c.reduced[j * m + r] = v;
    }
  c.eliminated = k;
  ++c.eliminated_setups;
  const int flag = c.schur.factor(c.reduced.data(), m, c.schur.pivots.data(), c.last_flag);
  if (c.last_flag > 0) c.last_flag += k;  // the zero pivot's column in the whole matrix
  return flag;
}
// The solve after an eliminating setup, for a Schur complement of M rows (M = 0: any m).
template <int M>
void eliminated_solve(LuContent& c, sunindextype k, sunindextype m_any, double* xd) {
  const sunindextype m = M > 0 ? M : m_any;
  double* y = c.y.data();
  for (sunindextype r = 0; r < m; ++r) y[r] = xd[k + r];
  for (sunindextype j = 0; j < k; ++j) {
    const double bj = xd[j];
    const double* col = c.A21.data() + j * m;
    for (sunindextype r = 0; r < m; ++r) y[r] -= col[r] * bj;
  }
  lu_substitute<M>(c.reduced.data(), m, c.schur.pivots.data(), y);
  for (sunindextype r = 0; r < m; ++r) xd[k + r] = y[r];
  for (sunindextype i = 0; i < k; ++i) xd[i] -= c.c[i] * y[i];
}
template <int N>
struct PickEliminatedSolve {
  static auto value() { return &eliminated_solve<N>; }
};

int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double) {
  LuContent& c = lu(S);
  const sunindextype N = SM_ROWS_D(A);
  double* xd = data(x);
  if (xd != data(b)) std::copy(data(b), data(b) + N, xd);
  const sunindextype k = c.eliminated;
  if (k == 0) {
    c.whole.substitute(SM_DATA_D(A), N, c.whole.pivots.data(), xd);
    return SUNLS_SUCCESS;
  }
  c.solve_eliminated(c, k, N - k, xd);
  return SUNLS_SUCCESS;
}
sunindextype lu_last_flag(SUNLinearSolver S) {
  return lu(S).last_flag;
}
int lu_space(SUNLinearSolver S, long* real_words, long* int_words) {
  const LuContent& c = lu(S);
  *real_words = static_cast<long>(c.c.size() + c.A21.size() + c.reduced.size() + c.y.size());
  *int_words = static_cast<long>(c.whole.pivots.size() + c.schur.pivots.size());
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

void arm_linear_combination_probe(LinearCombinationProbe* probe) {
  armed_probe = probe;
}

void install_vector_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  // Clones share the length, so the ops of this length serve them too.
  const VectorOpTable sized = pick_size<PickVectorOps>(length(v));
  ops->nvlinearsum = sized.linear_sum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = sized.scale;
  ops->nvabs = abs;
  ops->nvinv = inv;
  ops->nvaddconst = add_const;
  ops->nvwrmsnorm = sized.wrms_norm;
  ops->nvwsqrsumlocal = sized.wsqrsum;
  ops->nvmaxnorm = max_norm;
  ops->nvmaxnormlocal = max_norm;
  ops->nvlinearcombination = sized.linear_combination;
  ops->nvscaleaddmulti = sized.scale_add_multi;
  ops->nvscalevectorarray = sized.scale_vector_array;
}

void install_dense_matrix_ops(SUNMatrix A) {
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scale_add_identity;
  A->ops->clone = mat_clone;
}

SUNLinearSolver dense_lu_solver(sunindextype n, SUNContext ctx, sunindextype kinematic_rows) {
  if (kinematic_rows < 0 || 2 * kinematic_rows > n)
    throw std::invalid_argument("dense_lu_solver: kinematic_rows must lie in [0, n/2]");
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  auto* c = new LuContent;
  const auto size = [](sunindextype v) { return static_cast<std::size_t>(v); };
  const sunindextype m = n - kinematic_rows;
  c->whole = make_factorization(n);
  c->kinematic_rows = kinematic_rows;
  c->c.assign(size(kinematic_rows), 0.0);
  c->A21.assign(size(m * kinematic_rows), 0.0);
  c->reduced.assign(size(m * m), 0.0);
  c->y.assign(size(m), 0.0);
  c->schur = make_factorization(m);
  c->solve_eliminated = pick_size<PickEliminatedSolve>(m);
  S->content = c;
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

sunindextype dense_lu_eliminated_rows(SUNLinearSolver S) {
  return lu(S).eliminated;
}
long dense_lu_eliminated_setups(SUNLinearSolver S) {
  return lu(S).eliminated_setups;
}

}  // namespace rpbc::sim::kernels
