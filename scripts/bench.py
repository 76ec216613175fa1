#!/usr/bin/python3
"""rpbc's benchmark suite: prints one JSON record, or the README's performance table.

  bench.py [--build build] [--markdown] [--mc-samples 40] [--repeats 3]

Runs BUILD/rpbc_bench (per-call costs of the dynamics terms and the control law, one digital
control step per controller type, the closed-loop right-hand side, the paper's 5 s simulation;
medians of repeated batches) and
scripts/bench_montecarlo.py (campaign samples per second at 1 and 2 threads, peak memory for
1,000 and 10,000 samples) and scripts/bench_optimize.py (optimization evaluations per second,
nominal and over a 16-member ensemble), and adds the machine. Build in Release first
(scripts/build.sh).
"""
import argparse
import json
import os
import platform
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# control::kControllerKindNames (lib/control/controller.hpp), in enum order.
CONTROLLER_KINDS = ["robust_passivity", "passivity", "computed_torque", "pd_gravity",
                    "finite_state_impedance"]


def machine():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cpus": os.cpu_count(), "system": platform.platform()}


def record(build, mc_samples, repeats):
    core = json.loads(subprocess.check_output([os.path.join(build, "rpbc_bench"), ROOT]))
    mc = json.loads(subprocess.check_output(
        [sys.executable, os.path.join(ROOT, "scripts", "bench_montecarlo.py"),
         "--rpbc", os.path.join(build, "rpbc"), "--samples", str(mc_samples),
         "--repeats", str(repeats)]))
    opt = json.loads(subprocess.check_output(
        [sys.executable, os.path.join(ROOT, "scripts", "bench_optimize.py"),
         "--rpbc", os.path.join(build, "rpbc"), "--repeats", str(repeats)]))
    return {"rpbc_bench_record": "1", "machine": machine(), "core": core, "montecarlo": mc,
            "optimize": opt}


def markdown(r):
    ns = r["core"]["ns_per_call"]
    sim = r["core"]["paper_low_impedance_5s"]
    dq = r["core"]["paper_low_impedance_5s_difference_quotient_jacobian"]
    mc = r["montecarlo"]
    rows = [
        ("forward kinematics", f"{ns['kinematics']:,.0f} ns"),
        ("forward kinematics, plane-frame poses only (the closed loop's)",
         f"{ns['planar_kinematics']:,.0f} ns"),
        ("M(q) (CRBA)", f"{ns['mass_matrix']:,.0f} ns"),
        ("C(q,q̇)·v", f"{ns['coriolis_times_v']:,.0f} ns"),
        ("g(q)", f"{ns['gravity']:,.0f} ns"),
        ("M a + C v + g + R (Slotine–Li pass)", f"{ns['slotine_li_torque']:,.0f} ns"),
        ("standard regressor Y", f"{ns['standard_regressor']:,.0f} ns"),
        ("forward dynamics", f"{ns['forward_dynamics']:,.0f} ns"),
        ("belt contact forces", f"{ns['contact_forces']:,.0f} ns"),
        ("Y_bᵀr after the forward pass (base coordinates)",
         f"{ns['base_regressor_transpose']:,.0f} ns"),
        ("Y_b·Θ after the forward pass (base coordinates)",
         f"{ns['base_torque_from_pass']:,.0f} ns"),
        ("control law (Eqs. 3–10, Yᵀr, δΘ, Eq. 4)", f"{ns['control_law']:,.0f} ns"),
    ]
    # One digital control step per controller type (kinematics of the measured q, scheduled
    # gains, law), as rpbc_bench's control_step_<type>.
    rows += [(f"control step, {kind} (kinematics + law)", f"{ns['control_step_' + kind]:,.0f} ns")
             for kind in CONTROLLER_KINDS]
    rows += [
        ("control step, finite_state_impedance, 4-phase schedule (kinematics + gains + law)",
         f"{ns['control_step_finite_state_impedance_scheduled']:,.0f} ns"),
        ("control step, robust_passivity, paper's schedule (kinematics + gains + law)",
         f"{ns['control_step_robust_passivity_scheduled']:,.0f} ns"),
        ("closed-loop right-hand side", f"{ns['closed_loop_rhs']:,.0f} ns"),
        ("Newton-matrix Jacobian, analytic, at a new state (one right-hand side included)",
         f"{ns['newton_jacobian']:,.0f} ns"),
        ("paper case, 5 s", f"{sim['wall_time_ms']:.1f} ms, {sim['real_time_factor']:.0f}× real time, "
                            f"{sim['steps']:,} steps, {sim['rhs_evals']:,} + {sim['rhs_evals_jacobian']:,} RHS"),
        ("paper case, 5 s, CVODE's difference-quotient Jacobian",
         f"{dq['wall_time_ms']:.1f} ms, {dq['real_time_factor']:.0f}× real time, "
         f"{dq['steps']:,} steps, {dq['rhs_evals']:,} + {dq['rhs_evals_jacobian']:,} RHS"),
        ("Monte Carlo, 5 s paper case, 1 thread", f"{mc['samples_per_second']['threads_1']:.1f} samples/s"),
        ("Monte Carlo, 5 s paper case, 2 threads", f"{mc['samples_per_second']['threads_2']:.1f} samples/s"),
    ]
    opt = r["optimize"]
    rows.append(("optimize, 24 parameters, 5 s case, nominal",
                 f"{opt['nominal']['evaluations_per_second']:.1f} evaluations/s"))
    rows.append(("optimize, 24 parameters, 16-member ensemble, 2 threads",
                 f"{opt['ensemble']['evaluations_per_second']:.2f} evaluations/s "
                 f"(500 evaluations ≈ {opt['ensemble']['projected_500_evaluations_s'] / 60:.1f} min)"))
    for n, m in mc["peak_rss"].items():
        rows.append((f"campaign peak memory, {int(n):,} samples", f"{m['peak_rss_MiB']:.1f} MiB"))
    out = [f"Machine: {r['machine']['cpu']}, {r['machine']['cpus']} CPUs, {r['machine']['system']}; "
           f"commit {r['core']['commit']}, {r['core']['compiler']}.", "", "| quantity | cost |", "|---|---|"]
    out += [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(out)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--markdown", action="store_true")
    p.add_argument("--mc-samples", type=int, default=40)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    r = record(a.build, a.mc_samples, a.repeats)
    print(markdown(r) if a.markdown else json.dumps(r, indent=2))


if __name__ == "__main__":
    main()
