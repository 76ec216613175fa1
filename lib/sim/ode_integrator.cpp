#include "sim/ode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "sim/polynomial_reader.hpp"
#include "sim/sundials_kernels.hpp"

namespace rpbc::sim {

struct OdeIntegrator::Impl {
  OdeSystem system;
  OdeOptions options;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;                      // CVODE writes its outputs here: this is state()
  N_Vector dky = nullptr;                    // interpolated derivative, reused for every output
  std::unique_ptr<PolynomialReader> reader;  // interpolate(): the last step's polynomial
  // last_step_details(): CVODE's local error estimates and error weights, allocated on first use.
  N_Vector local_errors = nullptr, error_weights = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  double t = 0;
  std::vector<int> root_dirs;
  OdeStatistics base;            // totals of the CVODE segments before the last (re)init
  long eliminated_at_reset = 0;  // the LU's count of eliminating setups at the last reset()
  mutable OdeStatistics stats;   // base + the current segment, refreshed by statistics()
  // Diagnostics for the current advance(); only written on failure paths.
  std::string last_message;
  bool nonfinite_seen = false, rhs_failed_seen = false, jacobian_nonfinite_seen = false;
  int nonfinite_retries = 0;  // non-finite evaluations not yet followed by progress past them
  double nonfinite_t = 0, rhs_failed_t = 0, jacobian_nonfinite_t = 0;
  int hnil_warnings = 0;
  // step(): the pending output and the steps taken towards it.
  double pending_output = NAN;
  long steps_towards_output = 0;

  ~Impl() {
    reader.reset();  // its vector before the context
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (dky) N_VDestroy(dky);
    if (local_errors) N_VDestroy(local_errors);
    if (error_weights) N_VDestroy(error_weights);
    if (ctx) SUNContext_Free(&ctx);
  }

  // The counters of the current CVODE segment (CVodeReInit zeroes them).
  OdeStatistics segment() const {
    OdeStatistics s;
    int qlast = 0, qcur = 0;
    double hinused = 0, hcur = 0;
    CVodeGetIntegratorStats(mem, &s.steps, &s.rhs_evals, &s.linear_setups, &s.error_test_failures,
                            &qlast, &qcur, &hinused, &s.last_step, &hcur, &s.current_time);
    CVodeGetNonlinSolvStats(mem, &s.nonlinear_iterations, &s.nonlinear_convergence_failures);
    CVodeGetNumJacEvals(mem, &s.jacobian_evals);
    CVodeGetNumLinRhsEvals(mem, &s.rhs_evals_jacobian);
    if (system.n_roots > 0) CVodeGetNumGEvals(mem, &s.root_evals);
    return s;
  }

  static void add(OdeStatistics& to, const OdeStatistics& s) {
    to.steps += s.steps;
    to.rhs_evals += s.rhs_evals;
    to.rhs_evals_jacobian += s.rhs_evals_jacobian;
    to.jacobian_evals += s.jacobian_evals;
    to.linear_setups += s.linear_setups;
    to.error_test_failures += s.error_test_failures;
    to.nonlinear_iterations += s.nonlinear_iterations;
    to.nonlinear_convergence_failures += s.nonlinear_convergence_failures;
    to.root_evals += s.root_evals;
  }

  void check(int flag, const char* what) const {
    if (flag >= 0) return;
    std::string msg = std::string("OdeIntegrator: ") + what + " failed";
    if (!last_message.empty()) msg += ": " + last_message;
    throw std::invalid_argument(msg);
  }

  // A new CVODE segment from (t, x), keeping the statistics: CVodeReInit zeroes CVODE's own
  // counters, so they are added to base first.
  void start_segment(double t_new, const double* x) {
    add(base, segment());
    load(x);
    check(CVodeReInit(mem, t_new, y), "CVodeReInit");
    t = t_new;
    reader->polynomial_changed(false);
    nonfinite_retries = 0;
    steps_towards_output = 0;  // each stretch between stops has the whole budget
    std::fill(root_dirs.begin(), root_dirs.end(), 0);
  }

  void load(const double* x) {
    double* d = NV_DATA_S(y);
    if (x != d) std::memmove(d, x, sizeof(double) * static_cast<size_t>(system.n_states));
  }
};

namespace {

using Impl = OdeIntegrator::Impl;

constexpr int kMaxNonfiniteRetries = 10;  // as CVODE's own limit of convergence failures a step

std::string fmt_time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", t);
  return buf;
}

int jacobian_trampoline(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector,
                        N_Vector, N_Vector) {
  auto* impl = static_cast<Impl*>(user_data);
  // SUNDenseMatrix: column-major, leading dimension = rows = n_states.
  const int rc = impl->system.jacobian(t, NV_DATA_S(y), SM_DATA_D(J), impl->system.context);
  if (rc < 0) {
    impl->rhs_failed_seen = true;
    impl->rhs_failed_t = t;
  } else if (rc > 0) {  // not finite: CVODE retries with a smaller step
    impl->jacobian_nonfinite_seen = true;
    impl->jacobian_nonfinite_t = t;
  }
  return rc;
}

int rhs_trampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* impl = static_cast<Impl*>(user_data);
  double* xdot = NV_DATA_S(ydot);
  const int rc = impl->system.rhs(t, NV_DATA_S(y), xdot, impl->system.context);
  if (rc < 0) {
    impl->rhs_failed_seen = true;
    impl->rhs_failed_t = t;
  }
  if (rc != 0) return rc;
  // v - v is NaN exactly when v is NaN or infinite, so one branch covers the whole vector.
  double probe = 0;
  for (int i = 0; i < impl->system.n_states; ++i) probe += xdot[i] - xdot[i];
  if (probe == 0) {
    // A finite value beyond the last non-finite time: the overshoot was cured.
    if (impl->nonfinite_retries != 0 && t > impl->nonfinite_t) impl->nonfinite_retries = 0;
    return 0;
  }
  // Recoverable: CVODE shrinks the step, which cures a NaN caused by an overshoot. A NaN that
  // is a barrier in time (e.g. a model invalid past some t) would instead make CVODE creep up
  // to it with ever smaller steps for max_steps_per_output steps, so after kMaxNonfiniteRetries
  // without getting past it the failure becomes unrecoverable.
  impl->nonfinite_seen = true;
  impl->nonfinite_t = t;
  return ++impl->nonfinite_retries <= kMaxNonfiniteRetries ? 1 : -1;
}

int roots_trampoline(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
  auto* impl = static_cast<Impl*>(user_data);
  return impl->system.roots(t, NV_DATA_S(y), g, impl->system.context);
}

// Keeps CVODE off stderr: errors are kept for the reason string, warnings only counted.
void error_handler(int code, const char*, const char*, char* msg, void* user_data) {
  auto* impl = static_cast<Impl*>(user_data);
  if (code < 0) {
    impl->last_message = msg;
  } else if (std::strstr(msg, "t + h = t") != nullptr) {
    ++impl->hnil_warnings;
  }
}

std::string describe(const Impl& impl, int flag, double t_reached, double t_out) {
  const std::string at = " at t = " + fmt_time(t_reached);
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return "CV_TOO_MUCH_WORK: more than " + std::to_string(impl.options.max_steps_per_output) +
             " steps before t = " + fmt_time(t_out) + " (reached t = " + fmt_time(t_reached) + ")";
    case CV_TOO_MUCH_ACC:
      return "CV_TOO_MUCH_ACC: the requested accuracy cannot be met" + at;
    case CV_ERR_FAILURE:
      return "CV_ERR_FAILURE: error test failed repeatedly or with |h| = hmin" + at;
    case CV_CONV_FAILURE:
      return "CV_CONV_FAILURE: the corrector failed to converge repeatedly or with |h| = hmin" + at;
    case CV_LSETUP_FAIL:
      return "CV_LSETUP_FAIL: the linear solver setup failed unrecoverably" + at;
    case CV_LSOLVE_FAIL:
      return "CV_LSOLVE_FAIL: the linear solve failed unrecoverably" + at;
    case CV_RHSFUNC_FAIL:
      return "CV_RHSFUNC_FAIL: the right-hand side failed unrecoverably at t = " +
             fmt_time(impl.rhs_failed_seen ? impl.rhs_failed_t : t_reached);
    case CV_FIRST_RHSFUNC_ERR:
      return "CV_FIRST_RHSFUNC_ERR: the right-hand side failed at the initial time" + at;
    case CV_REPTD_RHSFUNC_ERR:
      return "CV_REPTD_RHSFUNC_ERR: the right-hand side failed recoverably too often" + at;
    case CV_UNREC_RHSFUNC_ERR:
      return "CV_UNREC_RHSFUNC_ERR: the right-hand side failed and could not recover" + at;
    case CV_RTFUNC_FAIL:
      return "CV_RTFUNC_FAIL: the root function failed" + at;
    default: {
      char* name = CVodeGetReturnFlagName(flag);  // malloc'd by CVODE
      std::string s = std::string(name ? name : "CV_UNKNOWN") + ": CVODE failed" + at;
      std::free(name);
      return s;
    }
  }
}

// Clears the per-call diagnostics. The count of non-finite retries is kept: it is reset by
// progress past the non-finite time (rhs_trampoline), a (re)init, or a new advance().
void begin_call(Impl& m) {
  m.nonfinite_seen = m.rhs_failed_seen = m.jacobian_nonfinite_seen = false;
  m.hnil_warnings = 0;
  if (!m.last_message.empty()) m.last_message.clear();
}

AdvanceResult failure(const Impl& m, int flag, double t_reached, double t_out) {
  std::string reason = describe(m, flag, t_reached, t_out);
  if (m.nonfinite_seen)
    reason = "non-finite right-hand side at t = " + fmt_time(m.nonfinite_t) + " (" + reason + ")";
  else if (m.rhs_failed_seen && flag != CV_RHSFUNC_FAIL)
    reason += "; the right-hand side failed unrecoverably at t = " + fmt_time(m.rhs_failed_t);
  if (m.jacobian_nonfinite_seen)
    reason +=
        "; the Newton-matrix Jacobian was not finite at t = " + fmt_time(m.jacobian_nonfinite_t);
  if (m.hnil_warnings > 0) reason += "; step size underflow (t + h == t)";
  if (!m.last_message.empty()) reason += " [CVODE: " + m.last_message + "]";
  const char* kind = m.nonfinite_seen           ? "non_finite"
                     : flag == CV_TOO_MUCH_WORK ? "too_much_work"
                                                : "solver_error";
  const bool restartable = (flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE) &&
                           !m.nonfinite_seen && !m.rhs_failed_seen;
  return {AdvanceStatus::Failed, t_reached, std::move(reason), kind, restartable};
}

}  // namespace

OdeIntegrator::OdeIntegrator(const OdeSystem& system, const OdeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (system.n_states <= 0 || system.rhs == nullptr || system.n_roots < 0 ||
      (system.n_roots > 0 && system.roots == nullptr) || system.kinematic_rows < 0 ||
      2 * system.kinematic_rows > system.n_states)
    throw std::invalid_argument("OdeIntegrator: inconsistent OdeSystem");
  if (!options.atol_per_state.empty() &&
      options.atol_per_state.size() != static_cast<size_t>(system.n_states))
    throw std::invalid_argument("OdeIntegrator: atol_per_state must have one entry per state");
  if (options.max_steps_per_output <= 0)  // CVODE would read 0 as "500" and <0 as "no limit"
    throw std::invalid_argument("OdeIntegrator: max_steps_per_output must be positive");
  m.system = system;
  m.options = options;
  m.root_dirs.assign(static_cast<size_t>(system.n_roots), 0);

  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create");
  const sunindextype n = system.n_states;
  m.y = N_VNew_Serial(n, m.ctx);
  m.dky = N_VNew_Serial(n, m.ctx);
  m.A = m.y ? SUNDenseMatrix(n, n, m.ctx) : nullptr;
  m.LS = m.A ? kernels::dense_lu_solver(n, m.ctx, system.kinematic_rows) : nullptr;
  m.mem = m.LS ? CVodeCreate(options.method == OdeMethod::Bdf ? CV_BDF : CV_ADAMS, m.ctx) : nullptr;
  if (!m.mem || !m.dky) throw std::runtime_error("OdeIntegrator: SUNDIALS allocation failed");
  N_VConst(0.0, m.y);
  // Fused vector operations (one loop for CVODE's linear combinations instead of a chain of
  // N_VLinearSum calls); CVODE's work vectors are cloned from y, so set before CVodeInit.
  m.check(N_VEnableFusedOps_Serial(m.y, SUNTRUE), "N_VEnableFusedOps_Serial");
  m.check(N_VEnableFusedOps_Serial(m.dky, SUNTRUE), "N_VEnableFusedOps_Serial");
  // Optimised kernels in place of the distribution's unoptimised ones (sundials_kernels.hpp).
  kernels::install_vector_ops(m.y);
  kernels::install_vector_ops(m.dky);
  m.reader = std::make_unique<PolynomialReader>(m.dky);
  kernels::install_dense_matrix_ops(m.A);

  m.check(CVodeSetErrHandlerFn(m.mem, error_handler, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeInit(m.mem, rhs_trampoline, 0.0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
  if (options.atol_per_state.empty()) {
    m.check(CVodeSStolerances(m.mem, options.rtol, options.atol), "CVodeSStolerances");
  } else {
    N_Vector atol = N_VNew_Serial(n, m.ctx);  // CVODE keeps its own copy
    if (!atol) throw std::runtime_error("OdeIntegrator: SUNDIALS allocation failed");
    std::copy(options.atol_per_state.begin(), options.atol_per_state.end(), NV_DATA_S(atol));
    const int flag = CVodeSVtolerances(m.mem, options.rtol, atol);
    N_VDestroy(atol);
    m.check(flag, "CVodeSVtolerances");
  }
  m.check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
  if (system.jacobian && options.jacobian == NewtonJacobian::System)
    m.check(CVodeSetJacFn(m.mem, jacobian_trampoline), "CVodeSetJacFn");
  m.check(CVodeSetMaxNumSteps(m.mem, options.max_steps_per_output), "CVodeSetMaxNumSteps");
  if (options.initial_step > 0)
    m.check(CVodeSetInitStep(m.mem, options.initial_step), "CVodeSetInitStep");
  if (options.max_step > 0) m.check(CVodeSetMaxStep(m.mem, options.max_step), "CVodeSetMaxStep");
  if (options.min_step > 0) m.check(CVodeSetMinStep(m.mem, options.min_step), "CVodeSetMinStep");
  if (options.max_order > 0) m.check(CVodeSetMaxOrd(m.mem, options.max_order), "CVodeSetMaxOrd");
  if (options.lsetup_frequency > 0)
    m.check(CVodeSetLSetupFrequency(m.mem, options.lsetup_frequency), "CVodeSetLSetupFrequency");
  if (options.jacobian_eval_frequency > 0)
    m.check(CVodeSetJacEvalFrequency(m.mem, options.jacobian_eval_frequency),
            "CVodeSetJacEvalFrequency");
  if (options.max_error_test_failures > 0)
    m.check(CVodeSetMaxErrTestFails(m.mem, options.max_error_test_failures),
            "CVodeSetMaxErrTestFails");
  if (system.n_roots > 0) {
    m.check(CVodeRootInit(m.mem, system.n_roots, roots_trampoline), "CVodeRootInit");
    CVodeSetNoInactiveRootWarn(m.mem);  // a root exactly at a restart time is expected
  }
}

OdeIntegrator::~OdeIntegrator() = default;
OdeIntegrator::OdeIntegrator(OdeIntegrator&&) noexcept = default;
OdeIntegrator& OdeIntegrator::operator=(OdeIntegrator&&) noexcept = default;

void OdeIntegrator::reset(double t0, const double* x0) {
  Impl& m = *impl_;
  m.load(x0);
  m.check(CVodeReInit(m.mem, t0, m.y), "CVodeReInit");
  m.t = t0;
  m.reader->polynomial_changed(false);
  m.base = OdeStatistics{};
  m.eliminated_at_reset = kernels::dense_lu_eliminated_setups(m.LS);
  m.nonfinite_retries = 0;
  m.pending_output = NAN;
  std::fill(m.root_dirs.begin(), m.root_dirs.end(), 0);
}

void OdeIntegrator::reinit(double t, const double* x) {
  impl_->start_segment(t, x);
  ++impl_->base.reinits;
}

void OdeIntegrator::restart(double t, const double* x) {
  impl_->start_segment(t, x);
  ++impl_->base.restarts;
}

AdvanceResult OdeIntegrator::advance(double t_out, double t_stop) {
  Impl& m = *impl_;
  std::fill(m.root_dirs.begin(), m.root_dirs.end(), 0);
  if (t_out == m.t) return {AdvanceStatus::Reached, m.t, {}, {}};
  if (!(t_out > m.t))
    return {AdvanceStatus::Failed, m.t,
            "t_out = " + fmt_time(t_out) + " is before the current time t = " + fmt_time(m.t),
            "solver_error"};
  begin_call(m);
  m.nonfinite_retries = 0;
  // Fails only if CVODE's internal time is already past t_out (after a root return); CVODE then
  // interpolates back to t_out, which is what we want.
  // t_stop < t_out means "stop at t_out"; a later t_stop lets CVODE step past t_out and
  // interpolate back, which saves the steps a stop at every output would cost.
  if (CVodeSetStopTime(m.mem, t_stop >= t_out ? t_stop : t_out) != CV_SUCCESS)
    m.last_message.clear();

  double t_reached = m.t;
  const int flag = CVode(m.mem, t_out, m.y, &t_reached, CV_NORMAL);
  m.reader->polynomial_changed(flag >= 0);
  if (flag == CV_ROOT_RETURN) {
    m.t = t_reached;
    CVodeGetRootInfo(m.mem, m.root_dirs.data());
    return {AdvanceStatus::Root, m.t, {}, {}};
  }
  if (flag >= 0) {
    m.t = t_out;  // CV_SUCCESS / CV_TSTOP_RETURN: t_reached == t_out
    return {AdvanceStatus::Reached, m.t, {}, {}};
  }
  if (flag == CV_TOO_CLOSE) {
    // Right after a restart, t_out within roundoff of t: the state cannot change measurably.
    m.t = t_out;
    return {AdvanceStatus::Reached, m.t, {}, {}};
  }
  m.t = t_reached;
  return failure(m, flag, t_reached, t_out);
}

AdvanceResult OdeIntegrator::step(double t_next_output, double t_stop) {
  Impl& m = *impl_;
  std::fill(m.root_dirs.begin(), m.root_dirs.end(), 0);
  if (!(t_stop > m.t))
    return {AdvanceStatus::Failed, m.t,
            "t_stop = " + fmt_time(t_stop) + " is not after the current time t = " + fmt_time(m.t),
            "solver_error"};
  if (t_next_output != m.pending_output) {
    m.pending_output = t_next_output;
    m.steps_towards_output = 0;
  }
  begin_call(m);
  if (m.steps_towards_output >= m.options.max_steps_per_output)
    return failure(m, CV_TOO_MUCH_WORK, m.t, t_next_output);
  if (CVodeSetStopTime(m.mem, t_stop) != CV_SUCCESS) m.last_message.clear();
  // CVODE reads tout only on its first step after a (re)init, to bound the initial step: t_stop,
  // not the next output, so that the output rate never changes the trajectory.
  double t_reached = m.t;
  const int flag = CVode(m.mem, t_stop, m.y, &t_reached, CV_ONE_STEP);
  m.reader->polynomial_changed(flag >= 0);
  if (flag < 0) {
    m.t = t_reached;
    return failure(m, flag, t_reached, t_next_output);
  }
  ++m.steps_towards_output;
  m.t = t_reached;
  if (flag == CV_ROOT_RETURN) {
    CVodeGetRootInfo(m.mem, m.root_dirs.data());
    return {AdvanceStatus::Root, m.t, {}, {}};
  }
  return {flag == CV_TSTOP_RETURN ? AdvanceStatus::Stopped : AdvanceStatus::Reached, m.t, {}, {}};
}

bool OdeIntegrator::interpolate(double t, double* x, double* xdot) const {
  Impl& m = *impl_;
  return m.reader->read(m.mem, m.dky, t, x, xdot);
}

const InterpolationCounts& OdeIntegrator::interpolation_counts() const {
  return impl_->reader->counts();
}

void OdeIntegrator::compare_every_interpolation(bool on) {
  impl_->reader->compare_every(on);
}

StepDetails OdeIntegrator::last_step_details() const {
  Impl& m = *impl_;
  StepDetails d;
  if (!m.local_errors) {
    m.local_errors = N_VClone(m.y);
    m.error_weights = N_VClone(m.y);
    if (!m.local_errors || !m.error_weights)
      throw std::runtime_error("OdeIntegrator: SUNDIALS allocation failed");
  }
  CVodeGetLastStep(m.mem, &d.step);
  CVodeGetLastOrder(m.mem, &d.order);
  if (CVodeGetEstLocalErrors(m.mem, m.local_errors) != CV_SUCCESS ||
      CVodeGetErrWeights(m.mem, m.error_weights) != CV_SUCCESS)
    return d;
  // CVODE's error test bounds the weighted RMS of these products by 1: the largest names the
  // state that sets the step size.
  const double* e = NV_DATA_S(m.local_errors);
  const double* w = NV_DATA_S(m.error_weights);
  for (int i = 0; i < m.system.n_states; ++i) {
    const double weighted = std::abs(e[i] * w[i]);
    if (d.limiting_state < 0 || weighted > d.limiting_weighted_error) {
      d.limiting_state = i;
      d.limiting_weighted_error = weighted;
    }
  }
  return d;
}

const double* OdeIntegrator::state() const {
  return NV_DATA_S(impl_->y);
}
double OdeIntegrator::time() const {
  return impl_->t;
}
int OdeIntegrator::n_states() const {
  return impl_->system.n_states;
}
const std::vector<int>& OdeIntegrator::root_directions() const {
  return impl_->root_dirs;
}

const OdeStatistics& OdeIntegrator::statistics() const {
  const Impl& m = *impl_;
  const OdeStatistics seg = m.segment();
  m.stats = m.base;
  Impl::add(m.stats, seg);
  m.stats.linear_setups_eliminated =
      kernels::dense_lu_eliminated_setups(m.LS) - m.eliminated_at_reset;
  m.stats.last_step = seg.last_step;
  m.stats.current_time = seg.current_time;
  return m.stats;
}

}  // namespace rpbc::sim
