#pragma once
// Optimised replacements for the SUNDIALS kernels CVODE spends its own time in. Debian 12's
// SUNDIALS 6.4 is compiled without optimisation (-O0), so its serial vector operations, dense
// matrix operations and dense LU cost several times what the arithmetic needs. Their ops
// tables are public: these install the same operations compiled with the project's flags.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace rpbc::sim::kernels {

// Replaces the hot operations of a serial vector; clones (CVODE's work vectors) inherit them.
void install_vector_ops(N_Vector v);
// Replaces zero, copy, scale-add-identity and clone (so CVODE's saved Jacobian gets them too).
void install_dense_matrix_ops(SUNMatrix A);
// A dense LU linear solver with partial pivoting, in place on a SUNDenseMatrix; nullptr when
// SUNDIALS cannot allocate. kinematic_rows = k > 0 states that the first k states are
// positions whose derivatives are the next k states (ẋ_i = x_{k+i}, a mechanical system's
// q̇ = q̇): the Newton matrix I − γJ then has rows [1, c_i, 0] there, with an exact 1 and exact
// zeros (c_i = −γ under an exact Jacobian, −γ times a difference quotient's ≈ 1 otherwise).
// Each setup that finds that pattern exactly eliminates the rows on their unit diagonal and
// factors the (n − k) × (n − k) Schur complement with partial pivoting, reading c_i from the
// matrix; any other matrix is factored whole. std::invalid_argument unless 0 ≤ 2k ≤ n.
SUNLinearSolver dense_lu_solver(sunindextype n, SUNContext ctx, sunindextype kinematic_rows = 0);
// The rows the last setup eliminated: k, or 0 when it factored the whole matrix.
sunindextype dense_lu_eliminated_rows(SUNLinearSolver S);
// How many setups so far took the elimination.
long dense_lu_eliminated_setups(SUNLinearSolver S);

// The vectors of the N_VLinearCombination calls made on this thread while a probe is armed
// (the last one wins), for vectors with install_vector_ops. CVodeGetDky hands that operation
// the Nordsieck vectors of its polynomial: this is how OdeIntegrator learns where they live
// without reading CVODE's private memory.
struct LinearCombinationProbe {
  static constexpr int kMaxVectors = 13;  // Adams' order 12 + 1; BDF needs 6
  int nvec = -1;                          // -1: no call seen, or one with more vectors
  N_Vector X[kMaxVectors] = {};
};
// Arms `probe` for this thread; nullptr disarms.
void arm_linear_combination_probe(LinearCombinationProbe* probe);

}  // namespace rpbc::sim::kernels
