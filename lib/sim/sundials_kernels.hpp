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
// SUNDIALS cannot allocate.
SUNLinearSolver dense_lu_solver(sunindextype n, SUNContext ctx);

}  // namespace rpbc::sim::kernels
