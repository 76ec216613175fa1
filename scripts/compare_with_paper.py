#!/usr/bin/python3
"""Sets rpbc's results of the paper's two cases beside the numbers the paper reports
(Mohammadi & Richter, Sections IV.C and IV.D) as a Markdown table.

Usage: compare_with_paper.py LOW_RUN_DIR HIGH_RUN_DIR
"""
import os
import sys

from report_inputs import fail, guarded, load_json, results_dir, usage

PAPER = {
    "low": {"hip": 8e-7, "thigh": 3e-5, "knee": 2e-3, "ankle": 0.1, "heel": 700, "toe": 900},
    "high": {"hip": 8e-7, "thigh": 2e-5, "knee": 7e-4, "ankle": 0.02, "heel": 750, "toe": 2000},
}


def main(low_dir, high_dir):
    runs = {k: load_json(os.path.join(results_dir(d, ["summary.json"], "rpbc simulate"), "summary.json"))
            for k, d in (("low", low_dir), ("high", high_dir))}
    for case, d in (("low", low_dir), ("high", high_dir)):
        s = runs[case]
        missing = [n for n in PAPER[case] if n not in s.get("joints", {}) and n not in s.get("contacts", {})]
        if missing:
            fail(f"{d}: the paper's table needs joints and contact points {', '.join(PAPER[case])}; "
                 f"this run has no {', '.join(missing)}")
    # A failed run's metrics cover only the part of the 5 s it lived: marked, not passed off.
    mark = {case: "" if runs[case].get("status") == "ok" else " †" for case in runs}
    print("| quantity | paper, low | rpbc, low | paper, high | rpbc, high |")
    print("|---|---|---|---|---|")
    for j in ("hip", "thigh", "knee", "ankle"):
        cells = []
        for case in ("low", "high"):
            cells += [f"{PAPER[case][j]:.1e}", f"{runs[case]['joints'][j]['peak_square_error']:.2e}{mark[case]}"]
        mode = runs["low"]["joints"][j]["mode"]
        print(f"| {j} ({mode}) peak square error | " + " | ".join(cells) + " |")
    for p in ("heel", "toe"):
        cells = []
        for case in ("low", "high"):
            cells += [f"{PAPER[case][p]:.0f}", f"{runs[case]['contacts'][p]['peak_normal_force_N']:.0f}{mark[case]}"]
        print(f"| {p} peak normal force [N] | " + " | ".join(cells) + " |")
    for case in ("low", "high"):
        s = runs[case]
        if mark[case]:
            print(f"\n† {case}: the run {s['status']} ({s.get('reason')}): its metrics cover only the "
                  f"time it ran, they are not comparable with the paper's")
        print(f"\n{case}: status {s['status']}, {s['solver']['steps']} steps, "
              f"{s['solver']['rhs_evals']} rhs evaluations, plant ‖Θ−Θ₀‖/‖Θ₀‖ = {s['plant']['relative_norm']:.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        usage(__doc__)
    guarded(main, sys.argv[1], sys.argv[2])
