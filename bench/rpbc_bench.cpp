// rpbc's benchmark suite: prints one JSON record with the cost of the dynamics terms and the
// control law per call (the 4-DOF prosthesis robot), one digital control step (kinematics +
// scheduled gains + law) per controller type, the closed-loop right-hand side, and the
// paper's 5 s simulation (wall time, steps, RHS evaluations, real-time factor). Every figure is
// the median of repeated runs. Usage: rpbc_bench [SOURCE_DIR] (default: the current directory).
#include <sys/resource.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <rpbc/version.hpp>

#include "bench_support.hpp"
#include "contact/belt.hpp"
#include "control/controller.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/regressor.hpp"
#include "sim/newton_jacobian.hpp"
#include "sim/simulate.hpp"
#include "sim/sundials_kernels.hpp"
#include "spec/error.hpp"
#include "spec/experiment_loader.hpp"

using namespace rpbc;

namespace {
constexpr const char* kUsage =
    "usage: rpbc_bench [SOURCE_DIR]\n"
    "Prints one JSON record of per-call costs and the paper's 5 s case; SOURCE_DIR (default .) "
    "holds experiments/.\n";

int run(const std::filesystem::path& root) {
  const spec::LoadedSpec spec = spec::load_experiment(root / "experiments/paper_low_impedance.json",
                                                      {"/output/timeseries=false"});
  const sim::Experiment& e = spec.experiment;
  const model::Model& m = e.model;
  const auto& layout = e.params.layout;
  const ParamVector& pi = e.plant.pi;
  model::Workspace ws(m);
  const int n = m.dof();
  VectorN q(n), qd(n), v(n), a(n), tau(n), qdd(n), Te(n);
  q << 0.02, 0.3, 0.4, -0.1;
  qd << 0.1, -0.5, 1.2, 0.7;
  v << 0.2, -0.4, 1.0, 0.5;
  a << 1.0, -2.0, 3.0, 0.5;
  MatrixN M;
  RegressorMatrix Y, Yb;
  const long N = 200000;
  nlohmann::json per_call;
  per_call["kinematics"] = bench::median_ns_per_call(
      [&] {
        model::update_kinematics(m, ws, q);
        bench::keep(ws.p_world);
      },
      N);
  // The closed loop's own (plane-frame poses only, no 3D transforms).
  per_call["planar_kinematics"] = bench::median_ns_per_call(
      [&] {
        model::update_planar_kinematics(m, ws, q);
        bench::keep(ws.pW);
      },
      N);
  model::update_kinematics(m, ws, q);
  per_call["mass_matrix"] = bench::median_ns_per_call(
      [&] {
        model::mass_matrix(m, pi, ws, M);
        bench::keep(M);
      },
      N);
  const VectorN zero = VectorN::Zero(n);
  per_call["coriolis_times_v"] = bench::median_ns_per_call(
      [&] {
        model::slotine_li_torque(m, layout, pi, ws, qd, v, zero, tau, {false, false});
        bench::keep(tau);
      },
      N);
  per_call["gravity"] = bench::median_ns_per_call(
      [&] {
        model::gravity_torque(m, layout, pi, ws, tau);
        bench::keep(tau);
      },
      N);
  per_call["slotine_li_torque"] = bench::median_ns_per_call(
      [&] {
        model::slotine_li_torque(m, layout, pi, ws, qd, v, a, tau);
        bench::keep(tau);
      },
      N);
  per_call["standard_regressor"] = bench::median_ns_per_call(
      [&] {
        model::standard_regressor(m, layout, ws, qd, v, a, Y);
        bench::keep(Y);
      },
      N);
  per_call["base_regressor"] = bench::median_ns_per_call(
      [&] {
        model::base_regressor(m, e.params, ws, qd, v, a, Y, Yb);
        bench::keep(Yb);
      },
      N);
  // The passivity-based law's two products after one forward pass (base coordinates).
  model::reference_pass(m, ws, qd, v, a);
  ParamVector w_base, theta_base = model::base_from_standard(e.params.base, pi);
  per_call["base_regressor_transpose"] = bench::median_ns_per_call(
      [&] {
        model::base_regressor_transpose_times(m, e.params, ws, qd, v, w_base);
        bench::keep(w_base);
      },
      N);
  per_call["base_torque_from_pass"] = bench::median_ns_per_call(
      [&] {
        model::base_torque_from_pass(m, e.params, theta_base, ws, qd, tau);
        bench::keep(tau);
      },
      N);
  per_call["forward_dynamics"] = bench::median_ns_per_call(
      [&] {
        model::forward_dynamics(m, layout, pi, ws, qd, a, qdd);
        bench::keep(qdd);
      },
      N);
  std::vector<contact::PointContact> contacts(e.environment.points.size());
  VectorN q_contact = q;
  q_contact[0] = -0.05;
  model::update_kinematics(m, ws, q_contact);
  per_call["contact_forces"] = bench::median_ns_per_call(
      [&] {
        contact::contact_forces(m, ws, e.environment, qd, contacts.data(), Te);
        bench::keep(Te);
      },
      N);
  control::ControlSignals signals;
  VectorN z = VectorN::Constant(e.n_impedance(), 0.01);
  per_call["control_law"] = bench::median_ns_per_call(
      [&] {
        control::evaluate_control_law(m, e.params, e.controller, ws, q, qd, z, Te, q, v, a,
                                      signals);
        bench::keep(signals.u);
      },
      N);
  // One digital control step per controller type (sim/digital_controller.cpp's timed part):
  // kinematics of the measured q, the scheduled gains and the law, at states along the
  // reference with small offsets, cycling through a stride's worth of sample times.
  auto control_step_ns = [&](const spec::LoadedSpec& loaded) {
    const sim::Experiment& ex = loaded.experiment;
    const int states = 64;
    const double stride_s = loaded.resolved.at("reference").at("stride_period_s").get<double>();
    struct State {
      double t;
      VectorN q, qd, q_d, qd_d, qdd_d, T_e;
    };
    std::vector<State> at(states);
    model::Workspace sws(ex.model);
    std::vector<contact::PointContact> pc(ex.environment.points.size());
    for (int k = 0; k < states; ++k) {
      State& s = at[k];
      s.t = stride_s * k / states;
      ex.reference.evaluate(s.t, s.q_d, s.qd_d, s.qdd_d);
      s.q = s.q_d + VectorN::Constant(n, 0.01 * ((k % 3) - 1));
      s.qd = s.qd_d + VectorN::Constant(n, 0.05 * ((k % 5) - 2));
      model::update_kinematics(ex.model, sws, s.q);
      s.T_e.resize(n);
      contact::contact_forces(ex.model, sws, ex.environment, s.qd, pc.data(), s.T_e);
    }
    const control::ScheduleState schedule_state =
        ex.controller.schedule ? control::initial_schedule_state(*ex.controller.schedule, 0)
                               : control::ScheduleState{};
    model::Workspace lws(ex.model);
    control::ControlSignals out;
    const VectorN zs = VectorN::Constant(ex.n_impedance(), 0.01);
    long k = 0;
    return bench::median_ns_per_call(
        [&] {
          const State& s = at[k++ % states];
          // As sim::update_loop_kinematics: plane-frame poses only on a planar chain.
          model::update_kinematics_as_needed(ex.model, lws, s.q, /*need_3d=*/false);
          control::update_scheduled_gains(ex.controller, schedule_state, s.t, out);
          control::evaluate_control_law(ex.model, ex.params, ex.controller, lws, s.q, s.qd, zs,
                                        s.T_e, s.q_d, s.qd_d, s.qdd_d, out);
          bench::keep(out.u);
        },
        N);
  };
  for (const char* kind : control::kControllerKindNames) {
    const spec::LoadedSpec typed = spec::load_experiment(
        root / "experiments/paper_low_impedance.json",
        {"/output/timeseries=false", std::string("/controller/type=\"") + kind + "\""});
    per_call[std::string("control_step_") + kind] = control_step_ns(typed);
  }
  // The finite-state controller with its 4-phase schedule, and the robust law with the
  // paper's schedule (both per gait fraction, so the sample times above visit every phase).
  {
    spec::LoadedSpec fsi;
    try {
      fsi = spec::load_experiment(root / "experiments/optimize_finite_state.json",
                                  {"/output/timeseries=false"});
    } catch (const std::exception& error) {
      std::cerr << "rpbc_bench: experiments/optimize_finite_state.json: " << error.what()
                << "; using paper_low_impedance.json with a 4-phase schedule\n";
      fsi = spec::load_experiment(
          root / "experiments/paper_low_impedance.json",
          {"/output/timeseries=false", "/controller/type=\"finite_state_impedance\"",
           "/controller/schedule={\"phases\": {\"source\": \"gait_fraction\", \"boundaries\": "
           "[0.0, 0.1, 0.5, 0.61]}, \"blend_s\": 0.02, \"impedance\": {"
           "\"knee\": {\"loading_response\": {\"k\": 250, \"b\": 5}, \"stance\": {\"k\": 250}, "
           "\"pre_swing\": {\"k\": 60, \"b\": 3}, \"swing\": {\"k\": 30, \"b\": 2}}, "
           "\"ankle\": {\"loading_response\": {\"k\": 300}, \"stance\": {\"k\": 400}, "
           "\"pre_swing\": {\"k\": 200}, \"swing\": {\"k\": 50}}}}"});
    }
    per_call["control_step_finite_state_impedance_scheduled"] = control_step_ns(fsi);
    const spec::LoadedSpec balanced = spec::load_experiment(
        root / "experiments/optimize_balanced.json", {"/output/timeseries=false"});
    per_call["control_step_robust_passivity_scheduled"] = control_step_ns(balanced);
  }
  sim::ClosedLoopWorkspace cws(e);
  std::vector<double> x(e.n_states()), xdot(e.n_states());
  sim::initial_state(e, x.data());
  x[0] -= 0.01;
  // Two states with different q and t in turn, so that the workspace's reuse of kinematics,
  // M(q) and the reference (closed_loop.hpp) never applies: the cost of a new state.
  std::vector<double> x2 = x;
  x2[1] += 1e-3;
  long call = 0;
  per_call["closed_loop_rhs"] = bench::median_ns_per_call(
      [&] {
        const bool odd = (++call & 1) != 0;
        sim::evaluate_closed_loop(e, cws, odd ? 0.3 : 0.3001, odd ? x.data() : x2.data(),
                                  xdot.data());
        bench::keep(xdot);
      },
      N);
  // A difference-quotient Jacobian column in q̇ or z: same q and t, so the reuse applies.
  std::vector<double> x3 = x;
  x3[e.dof()] += 1e-6;
  per_call["closed_loop_rhs_same_q"] = bench::median_ns_per_call(
      [&] {
        sim::evaluate_closed_loop(e, cws, 0.3, (++call & 1) ? x.data() : x3.data(), xdot.data());
        bench::keep(xdot);
      },
      N);
  // The analytic Newton-matrix Jacobian (newton_jacobian.hpp) at a new state each call; the
  // state at t = 0.3 s is in stance, so the contact's differences are included.
  {
    std::vector<double> J(static_cast<std::size_t>(e.n_states()) * e.n_states());
    per_call["newton_jacobian"] = bench::median_ns_per_call(
        [&] {
          const bool odd = (++call & 1) != 0;
          sim::newton_jacobian(e, cws, odd ? 0.3 : 0.3001, odd ? x.data() : x2.data(), J.data());
          bench::keep(J);
        },
        N / 4);
  }
  // CVODE's Newton matrix I − γJ of the closed loop at x (γ = 1e-4 s, a step's size): factor
  // and one solve with the dense LU (sundials_kernels.hpp), its q rows eliminated as in
  // simulate.
  {
    const int ns = e.n_states();
    std::vector<double> J(static_cast<std::size_t>(ns) * ns);
    sim::newton_jacobian(e, cws, 0.3, x.data(), J.data());
    constexpr double gamma = 1e-4;
    SUNContext sunctx = nullptr;
    SUNContext_Create(nullptr, &sunctx);
    SUNMatrix A = SUNDenseMatrix(ns, ns, sunctx), A0 = SUNDenseMatrix(ns, ns, sunctx);
    sim::kernels::install_dense_matrix_ops(A0);  // as CVODE's matrices
    N_Vector b = N_VNew_Serial(ns, sunctx);
    SUNLinearSolver LS = sim::kernels::dense_lu_solver(ns, sunctx, e.dof());
    for (int i = 0; i < ns; ++i) {
      NV_Ith_S(b, i) = 1.0 + i;
      for (int j = 0; j < ns; ++j)
        SM_ELEMENT_D(A0, i, j) =
            (i == j ? 1.0 : 0.0) - gamma * J[static_cast<std::size_t>(j) * ns + i];
    }
    per_call["newton_matrix_lu_setup_solve"] = bench::median_ns_per_call(
        [&] {
          SUNMatCopy(A0, A);
          SUNLinSolSetup(LS, A);
          SUNLinSolSolve(LS, A, b, b, 0.0);
          bench::keep(NV_DATA_S(b)[0]);
        },
        N);
    SUNLinSolFree(LS);
    N_VDestroy(b);
    SUNMatDestroy(A);
    SUNMatDestroy(A0);
    SUNContext_Free(&sunctx);
  }

  // The paper's 5 s case, repeated, with each Newton-matrix Jacobian (the spec's default first).
  auto five_seconds = [](const sim::Experiment& experiment) {
    std::vector<double> walls;
    sim::RunResult last;
    for (int r = 0; r < 7; ++r) {
      last = sim::simulate(experiment);
      walls.push_back(last.wall_time_s);
    }
    std::nth_element(walls.begin(), walls.begin() + 3, walls.end());
    const double wall = walls[3];
    return nlohmann::json{{"status", last.status},
                          {"wall_time_ms", wall * 1e3},
                          {"real_time_factor", experiment.duration_s / wall},
                          {"steps", last.solver.steps},
                          {"rhs_evals", last.solver.rhs_evals},
                          {"rhs_evals_jacobian", last.solver.rhs_evals_jacobian},
                          {"jacobian_evals", last.solver.jacobian_evals},
                          {"root_evals", last.solver.root_evals},
                          {"output_samples", last.samples}};
  };
  const nlohmann::json default_case = five_seconds(e);
  sim::Experiment e_dq = e;
  e_dq.ode.jacobian = sim::NewtonJacobian::DifferenceQuotient;
  const nlohmann::json dq_case = five_seconds(e_dq);
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);

  nlohmann::json out;
  out["rpbc_bench"] = "1";
  out["commit"] = kGitCommit;
  out["compiler"] = kCompiler;
  out["model"] = m.name;
  out["ns_per_call"] = per_call;
  out["paper_low_impedance_5s"] = default_case;
  out["paper_low_impedance_5s_difference_quotient_jacobian"] = dq_case;
  out["peak_rss_MiB"] = usage.ru_maxrss / 1024.0;
  std::cout << out.dump(2) << '\n';
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string arg = argc > 1 ? argv[1] : ".";
  if (arg == "-h" || arg == "--help") {
    std::cout << kUsage;
    return kExitOk;
  }
  if (argc > 2) {  // stdout is the JSON record scripts/bench.py reads
    std::cerr << kUsage;
    return kExitUserError;
  }
  try {
    return run(arg);
  } catch (const UserError& e) {  // a SOURCE_DIR without the experiments it loads
    std::cerr << "rpbc_bench: " << e.what() << '\n' << kUsage;
    return kExitUserError;
  }
}
