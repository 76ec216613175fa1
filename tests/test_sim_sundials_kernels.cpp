// The SUNDIALS kernels of sim/sundials_kernels: the vector operations against plain loops (for
// the compiled-in sizes and the generic one, with the output aliasing an input), and the dense
// LU against Eigen's, on whole matrices and on Newton matrices whose kinematic rows it
// eliminates.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "sim/sundials_kernels.hpp"

namespace {

using namespace rpbc::sim;

struct Context {
  SUNContext ctx = nullptr;
  Context() { SUNContext_Create(nullptr, &ctx); }
  ~Context() { SUNContext_Free(&ctx); }
};

N_Vector make_vector(const Context& c, const std::vector<double>& values) {
  N_Vector v = N_VNew_Serial(static_cast<sunindextype>(values.size()), c.ctx);
  kernels::install_vector_ops(v);
  std::copy(values.begin(), values.end(), NV_DATA_S(v));
  return v;
}

std::vector<double> values_of(N_Vector v) {
  return {NV_DATA_S(v), NV_DATA_S(v) + NV_LENGTH_S(v)};
}

std::vector<double> random_values(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-2, 2);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = u(rng);
  return v;
}

// The Newton matrix I − γJ of a system whose first k states have rates x_{k+i}.
Eigen::MatrixXd kinematic_newton_matrix(std::mt19937& rng, int n, int k, double gamma) {
  std::normal_distribution<double> g(0, 1);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < k; ++i) J(i, k + i) = 1;
  for (int i = k; i < n; ++i)
    for (int j = 0; j < n; ++j) J(i, j) = 1e3 * g(rng);  // stiff: γJ of order 1 and above
  return Eigen::MatrixXd::Identity(n, n) - gamma * J;
}

// x from the kernels' solver for A x = b, and the rows its setup eliminated. CVODE solves into
// another vector than b (cvLsSolve's x); both that and the in-place solve are checked to agree.
Eigen::VectorXd kernel_solve(const Context& c, const Eigen::MatrixXd& A_in,
                             const Eigen::VectorXd& b_in, int kinematic_rows, long& eliminated) {
  const auto n = static_cast<sunindextype>(A_in.rows());
  SUNMatrix A = SUNDenseMatrix(n, n, c.ctx);
  kernels::install_dense_matrix_ops(A);
  for (sunindextype i = 0; i < n; ++i)
    for (sunindextype j = 0; j < n; ++j) SM_ELEMENT_D(A, i, j) = A_in(i, j);
  N_Vector b = N_VNew_Serial(n, c.ctx), x = N_VNew_Serial(n, c.ctx);
  std::copy(b_in.data(), b_in.data() + n, NV_DATA_S(b));
  N_VConst(NAN, x);
  SUNLinearSolver LS = kernels::dense_lu_solver(n, c.ctx, kinematic_rows);
  REQUIRE(SUNLinSolSetup(LS, A) == SUNLS_SUCCESS);
  eliminated = kernels::dense_lu_eliminated_rows(LS);
  REQUIRE(SUNLinSolSolve(LS, A, x, b, 0.0) == SUNLS_SUCCESS);
  for (sunindextype i = 0; i < n; ++i) REQUIRE(NV_Ith_S(b, i) == b_in[i]);  // b untouched
  REQUIRE(SUNLinSolSolve(LS, A, b, b, 0.0) == SUNLS_SUCCESS);               // in place
  Eigen::VectorXd solution = Eigen::Map<Eigen::VectorXd>(NV_DATA_S(x), n);
  for (sunindextype i = 0; i < n; ++i) CHECK(NV_Ith_S(b, i) == solution[i]);
  SUNLinSolFree(LS);
  N_VDestroy(x);
  N_VDestroy(b);
  SUNMatDestroy(A);
  return solution;
}

}  // namespace

TEST_CASE("the vector kernels equal plain loops for every size and aliasing", "[sim][kernels]") {
  Context c;
  std::mt19937 rng(7);
  for (int n : {1, 2, 3, 7, 10, 17, 48, 49, 100}) {  // 49 and 100: past the compiled-in sizes
    INFO("n = " << n);
    const auto xv = random_values(rng, n), yv = random_values(rng, n), wv = random_values(rng, n);
    N_Vector x = make_vector(c, xv), y = make_vector(c, yv), w = make_vector(c, wv);
    N_Vector z = N_VClone(x);
    N_VLinearSum(0.5, x, -3.0, y, z);
    for (int i = 0; i < n; ++i) CHECK(values_of(z)[i] == 0.5 * xv[i] + -3.0 * yv[i]);
    N_VLinearSum(2.0, x, 1.0, y, y);  // z = y
    for (int i = 0; i < n; ++i) CHECK(values_of(y)[i] == 2.0 * xv[i] + yv[i]);
    std::copy(yv.begin(), yv.end(), NV_DATA_S(y));
    N_VLinearSum(2.0, x, 1.0, y, x);  // z = x
    for (int i = 0; i < n; ++i) CHECK(values_of(x)[i] == 2.0 * xv[i] + yv[i]);
    std::copy(xv.begin(), xv.end(), NV_DATA_S(x));
    N_VScale(-1.5, x, z);
    for (int i = 0; i < n; ++i) CHECK(values_of(z)[i] == -1.5 * xv[i]);
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += (xv[i] * wv[i]) * (xv[i] * wv[i]);
    CHECK(N_VWrmsNorm(x, w) == std::sqrt(sum / n));
    // z = Σ c_k X_k, summed in k order, also with z one of the X_k.
    double coeff[3] = {0.25, -2.0, 3.5};
    N_Vector X[3] = {x, y, w};
    std::vector<double> expected(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) expected[i] = 0.25 * xv[i] + -2.0 * yv[i] + 3.5 * wv[i];
    REQUIRE(N_VLinearCombination(3, coeff, X, z) == 0);
    CHECK(values_of(z) == expected);
    N_Vector xa = make_vector(c, xv), ya = make_vector(c, yv), wa = make_vector(c, wv);
    N_Vector Xa[3] = {xa, ya, wa};
    REQUIRE(N_VLinearCombination(3, coeff, Xa, ya) == 0);  // z = X_1
    CHECK(values_of(ya) == expected);
    std::copy(yv.begin(), yv.end(), NV_DATA_S(ya));
    REQUIRE(N_VLinearCombination(3, coeff, Xa, xa) == 0);  // z = X_0
    CHECK(values_of(xa) == expected);
    std::copy(xv.begin(), xv.end(), NV_DATA_S(xa));
    N_Vector Y[2] = {y, w}, Z[2] = {z, xa};
    double a[2] = {2.0, -1.0};
    REQUIRE(N_VScaleAddMulti(2, a, x, Y, Z) == 0);
    for (int i = 0; i < n; ++i) {
      CHECK(values_of(z)[i] == 2.0 * xv[i] + yv[i]);
      CHECK(values_of(xa)[i] == -1.0 * xv[i] + wv[i]);
    }
    REQUIRE(N_VScaleAddMulti(2, a, x, Y, Y) == 0);  // Z_k = Y_k, as CVODE updates its history
    for (int i = 0; i < n; ++i) {
      CHECK(values_of(y)[i] == 2.0 * xv[i] + yv[i]);
      CHECK(values_of(w)[i] == -1.0 * xv[i] + wv[i]);
    }
    // Z_k = c_k X_k, into other vectors and in place (CVODE's rescaling of its history).
    std::copy(xv.begin(), xv.end(), NV_DATA_S(x));
    std::copy(yv.begin(), yv.end(), NV_DATA_S(y));
    N_Vector Xs[2] = {x, y}, Zs[2] = {z, xa};
    double cs[2] = {0.75, -3.25};
    REQUIRE(N_VScaleVectorArray(2, cs, Xs, Zs) == 0);
    for (int i = 0; i < n; ++i) {
      CHECK(values_of(z)[i] == 0.75 * xv[i]);
      CHECK(values_of(xa)[i] == -3.25 * yv[i]);
    }
    REQUIRE(N_VScaleVectorArray(2, cs, Xs, Xs) == 0);
    for (int i = 0; i < n; ++i) {
      CHECK(values_of(x)[i] == 0.75 * xv[i]);
      CHECK(values_of(y)[i] == -3.25 * yv[i]);
    }
    REQUIRE(N_VScaleVectorArray(1, cs, Xs, Xs) == 0);  // one vector: CVODE's rescale at order 1
    for (int i = 0; i < n; ++i) CHECK(values_of(x)[i] == 0.75 * (0.75 * xv[i]));
    for (N_Vector v : {x, y, w, z, xa, ya, wa}) N_VDestroy(v);
  }
}

TEST_CASE("the kernels replace the serial vector's own after its fused operations are enabled",
          "[sim][kernels]") {
  // As OdeIntegrator sets up its vectors: fused operations on (which installs the serial
  // vector's -O0 array operations), then the kernels; clones (CVODE's work vectors) keep them.
  Context c;
  N_Vector y = N_VNew_Serial(10, c.ctx);
  REQUIRE(N_VEnableFusedOps_Serial(y, SUNTRUE) == 0);
  REQUIRE(y->ops->nvscalevectorarray == N_VScaleVectorArray_Serial);
  kernels::install_vector_ops(y);
  N_Vector clone = N_VClone(y);
  for (N_Vector v : {y, clone}) {
    CHECK(v->ops->nvscalevectorarray != nullptr);
    CHECK(v->ops->nvscalevectorarray != N_VScaleVectorArray_Serial);
    CHECK(v->ops->nvlinearcombination != N_VLinearCombination_Serial);
    CHECK(v->ops->nvscaleaddmulti != N_VScaleAddMulti_Serial);
    CHECK(v->ops->nvlinearsum != N_VLinearSum_Serial);
  }
  N_VDestroy(clone);
  N_VDestroy(y);
}

TEST_CASE("the dense LU solves whole matrices as Eigen's does", "[sim][kernels]") {
  Context c;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (int n : {1, 2, 5, 10, 48, 60}) {
    INFO("n = " << n);
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = g(rng);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
    long eliminated = -1;
    const Eigen::VectorXd x = kernel_solve(c, A, b, 0, eliminated);
    CHECK(eliminated == 0);
    const Eigen::VectorXd x_ref = A.partialPivLu().solve(b);
    const double cond = A.norm() * A.inverse().norm();
    INFO("condition ~ " << cond);
    CHECK((x - x_ref).norm() <= 1e-13 * cond * x_ref.norm());
    CHECK((A * x - b).norm() <= 1e-12 * A.norm() * x.norm());
  }
}

TEST_CASE("the dense LU pivots on a tiny leading entry", "[sim][kernels]") {
  // Without row interchanges a pivot of 1e-14 would cost about 14 digits.
  Context c;
  for (int k : {0, 1}) {  // the whole 4 × 4 matrix; the 3 × 3 Schur complement after one row
    INFO("kinematic rows " << k);
    Eigen::MatrixXd A(4, 4);
    if (k == 0) {
      A << 1e-14, 0.7, 0, 0,  //
          1, 1e-3, 1, 2,      //
          0, 1, 1, 3,         //
          0, 2, 5, 1;
    } else {
      A << 1, 0.5, 0, 0,   //
          0, 1e-14, 1, 2,  //
          0, 1, 1, 3,      //
          0, 2, 5, 1;
    }
    const Eigen::VectorXd b = Eigen::Vector4d(1, 2, 3, 4);
    long eliminated = -1;
    const Eigen::VectorXd x = kernel_solve(c, A, b, k, eliminated);
    CHECK(eliminated == k);
    CHECK((A * x - b).norm() <= 1e-14 * A.norm() * x.norm());
  }
}

TEST_CASE("Newton matrices with kinematic rows are solved by elimination", "[sim][kernels]") {
  Context c;
  std::mt19937 rng(5);
  for (int k : {1, 2, 4, 8}) {
    for (int extra : {0, 2}) {  // the compensator states after (q, q̇)
      const int n = 2 * k + extra;
      INFO("k = " << k << " n = " << n);
      for (double gamma : {1e-6, 1e-4, 1e-2}) {
        const Eigen::MatrixXd A = kinematic_newton_matrix(rng, n, k, gamma);
        const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
        long eliminated = -1;
        const Eigen::VectorXd x = kernel_solve(c, A, b, k, eliminated);
        CHECK(eliminated == k);
        const Eigen::VectorXd x_ref = A.fullPivLu().solve(b);
        const double cond = A.norm() * A.inverse().norm();
        INFO("gamma = " << gamma << " condition ~ " << cond);
        CHECK((x - x_ref).norm() <= 1e-13 * cond * x_ref.norm());
        CHECK((A * x - b).norm() <= 1e-12 * A.norm() * x.norm());
      }
    }
  }
}

TEST_CASE("a matrix without the kinematic rows is factored whole", "[sim][kernels]") {
  Context c;
  std::mt19937 rng(3);
  const int k = 4, n = 10;
  Eigen::MatrixXd A = kinematic_newton_matrix(rng, n, k, 1e-4);
  SECTION("an entry off the pattern") {
    A(2, 7) = 1e-9;
  }
  SECTION("a diagonal entry other than 1") {
    A(3, 3) = 1 + 1e-15;
  }
  SECTION("an entry left of the diagonal") {
    A(2, 0) = 1e-9;
  }
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  long eliminated = -1;
  const Eigen::VectorXd x = kernel_solve(c, A, b, k, eliminated);
  CHECK(eliminated == 0);
  CHECK((A * x - b).norm() <= 1e-12 * A.norm() * x.norm());
}

TEST_CASE("the dense LU reports a singular matrix and bad hints", "[sim][kernels]") {
  Context c;
  SECTION("singular: a recoverable failure, CVODE retries with a smaller step") {
    for (int k : {0, 2}) {
      const int n = 6;
      SUNMatrix A = SUNDenseMatrix(n, n, c.ctx);
      for (int i = 0; i < n; ++i) SM_ELEMENT_D(A, i, i) = 1;
      for (int i = 0; i < k; ++i) SM_ELEMENT_D(A, i, k + i) = -0.5;
      for (int j = 0; j < n; ++j) SM_ELEMENT_D(A, n - 1, j) = 0;  // a zero row
      SUNLinearSolver LS = kernels::dense_lu_solver(n, c.ctx, k);
      CHECK(SUNLinSolSetup(LS, A) == SUNLS_LUFACT_FAIL);
      CHECK(kernels::dense_lu_eliminated_rows(LS) == k);
      CHECK(SUNLinSolLastFlag(LS) == n);  // the zero pivot's column (1-based) in the whole matrix
      SUNLinSolFree(LS);
      SUNMatDestroy(A);
    }
  }
  SECTION("more kinematic rows than half the states") {
    CHECK_THROWS_AS(kernels::dense_lu_solver(6, c.ctx, 4), std::invalid_argument);
    CHECK_THROWS_AS(kernels::dense_lu_solver(6, c.ctx, -1), std::invalid_argument);
  }
}
