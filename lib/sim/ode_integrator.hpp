#pragma once
// Thin RAII wrapper over SUNDIALS CVODE (dense direct linear solver; the system's Jacobian when
// it has one, else CVODE's own difference quotient). It is built once and reused for many runs via
// reset(), so the hot path is plain function pointers and no allocation; failures never abort the
// process, they come back as AdvanceStatus::Failed with a readable reason.
#include <memory>
#include <string>
#include <vector>

#include "sim/interpolation_counts.hpp"

namespace rpbc::sim {

enum class OdeMethod { Bdf, Adams };

// The Jacobian in CVODE's Newton matrix I − γJ: the system's own (OdeSystem::jacobian), or
// CVODE's difference quotient (one right-hand side per state).
enum class NewtonJacobian { System, DifferenceQuotient };

struct OdeOptions {
  OdeMethod method = OdeMethod::Bdf;
  double rtol = 1e-6;
  double atol = 1e-8;
  std::vector<double> atol_per_state;  // empty: scalar atol; else one per state
  double initial_step = 0;             // 0: CVODE chooses
  double max_step = 0;                 // 0: unlimited
  // Per advance() call; in step(), per pending output and counted afresh after a reinit().
  long max_steps_per_output = 100000;
  int max_order = 0;  // 0: CVODE default (5 for BDF, 12 for Adams)
  double min_step = 0;
  // Newton matrix reuse, in steps (0: CVODE's defaults of 20 and 51). The closed loop's
  // Jacobian moves fast through contact transients; a matrix at most 5 steps old halves the
  // convergence and error-test failures and saves ~40 % of the steps at about equal RHS count.
  long lsetup_frequency = 5;
  long jacobian_eval_frequency = 5;
  // Error-test failures allowed on one step before CV_ERR_FAILURE (0: CVODE's 7). Not in the
  // spec: the tests lower it to provoke the restartable failure deterministically.
  int max_error_test_failures = 0;
  // System: OdeSystem::jacobian when the system has one.
  NewtonJacobian jacobian = NewtonJacobian::System;
};

// rhs/roots return 0 on success, >0 for a recoverable failure (CVODE retries with a smaller
// step), <0 for an unrecoverable one. `roots` may be null when n_roots == 0.
struct OdeSystem {
  int n_states = 0;
  int n_roots = 0;
  void* context = nullptr;
  int (*rhs)(double t, const double* x, double* xdot, void* context) = nullptr;
  int (*roots)(double t, const double* x, double* g, void* context) = nullptr;
  // Optional ∂ẋ/∂x at (t, x), column-major n_states × n_states, returning as rhs (>0: not
  // usable, retry with a smaller step). It only shapes the Newton iteration: an approximation
  // changes the cost and the step sequence, and every step still passes the error test.
  int (*jacobian)(double t, const double* x, double* J, void* context) = nullptr;
  // k > 0: the first k states are positions whose rates are the next k states (ẋ_i =
  // x_{k+i}); the Newton solve then eliminates them (sundials_kernels.hpp, dense_lu_solver).
  int kinematic_rows = 0;
};

// Counters accumulate across reinit() and are zeroed by reset(). rhs_evals excludes the RHS
// calls spent on finite-difference Jacobians, which are counted in rhs_evals_jacobian.
struct OdeStatistics {
  long steps = 0;
  long rhs_evals = 0;
  long rhs_evals_jacobian = 0;
  long jacobian_evals = 0;
  long linear_setups = 0;
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_convergence_failures = 0;
  long root_evals = 0;
  long reinits = 0;
  long restarts = 0;  // restart() calls: fresh starts after a failed step
  // Linear setups that eliminated the kinematic rows (OdeSystem::kinematic_rows; not in the
  // reports: a check that the declared structure is found).
  long linear_setups_eliminated = 0;
  double last_step = 0;     // last step size actually taken
  double current_time = 0;  // CVODE's internal time (may lie past the last output time)
};

// Stopped: step() ended exactly at its t_stop.
enum class AdvanceStatus { Reached, Root, Stopped, Failed };

struct AdvanceResult {
  AdvanceStatus status = AdvanceStatus::Reached;
  double t = 0;        // t_out, the root time, or the last time reached before a failure
  std::string reason;  // empty unless Failed
  std::string kind;    // Failed only: "too_much_work", "non_finite" or "solver_error"
  // Failed only: the error test or the corrector failed repeatedly on a finite right-hand side.
  // The state at t passed its error test; the failure is of the step after it, so a restart()
  // there (a fresh multistep history) may get past it.
  bool restartable = false;
};

// The last step taken, for a step trace (rpbc simulate --solver-trace): its size and order, and
// the state whose local error estimate times its error weight (1/(rtol·|x_i| + atol)) is the
// largest: the one that sets the step size under CVODE's error test.
struct StepDetails {
  double step = 0;  // [s]
  int order = 0;
  int limiting_state = -1;  // -1: CVODE gave no estimate
  double limiting_weighted_error = 0;
};

class OdeIntegrator {
 public:
  // Throws std::invalid_argument for an inconsistent system/options, std::runtime_error if
  // SUNDIALS cannot allocate. The state is x = 0 at t = 0 until reset().
  OdeIntegrator(const OdeSystem& system, const OdeOptions& options);
  ~OdeIntegrator();
  OdeIntegrator(const OdeIntegrator&) = delete;
  OdeIntegrator& operator=(const OdeIntegrator&) = delete;
  OdeIntegrator(OdeIntegrator&&) noexcept;
  OdeIntegrator& operator=(OdeIntegrator&&) noexcept;

  // Start a new run: re-initialises CVODE in place and zeroes the statistics.
  void reset(double t0, const double* x0);
  // Integrate to t_out, or to the first root. CVODE never steps past t_stop (default: t_out).
  AdvanceResult advance(double t_out, double t_stop = -1);
  // Restart after a discontinuity (e.g. a velocity jump at a root), keeping the statistics.
  void reinit(double t, const double* x);
  // The same after a restartable failure, counted in statistics().restarts instead of reinits.
  void restart(double t, const double* x);
  // One internal step towards t_stop, never past it (CV_ONE_STEP): returns Reached at the step's
  // end, Stopped when it ended at t_stop, Root at the first root within it, or Failed. The
  // solution inside the step is then read with interpolate(), so outputs cost no solver call.
  // t_next_output is the first output time not yet reached: at most max_steps_per_output steps
  // may be taken while the same one is pending, counted afresh after each reinit(). It does not
  // change the steps taken, so the output rate never changes the trajectory.
  AdvanceResult step(double t_next_output, double t_stop);
  // x(t) and, unless xdot is null, ẋ(t) from the last step's interpolating polynomial
  // (CVodeGetDky's, summed by sim/polynomial_reader.hpp); t must lie within that step. Unlike
  // f(t, x) at an interpolated x, this ẋ's error is not amplified by the system's stiffness.
  // Returns false (and NaN) if CVODE refuses t.
  bool interpolate(double t, double* x, double* xdot) const;
  using InterpolationCounts = sim::InterpolationCounts;
  const InterpolationCounts& interpolation_counts() const;
  // Tests: compare every interpolation with CVodeGetDky, not only each order's first.
  void compare_every_interpolation(bool on);

  // After a successful step(); allocates two vectors on its first call.
  StepDetails last_step_details() const;

  const double* state() const;
  double time() const;
  int n_states() const;
  const OdeStatistics& statistics() const;
  // After a Root return: per root function +1 rising, -1 falling, 0 not crossed.
  const std::vector<int>& root_directions() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;  // heap-allocated so CVODE's user_data survives moves
};

}  // namespace rpbc::sim
