#!/usr/bin/python3
"""Sets rpbc's results of the paper's two cases beside the numbers the paper reports
(Mohammadi & Richter, Sections IV.C and IV.D) as a Markdown table.

Usage: compare_with_paper.py LOW_RUN_DIR HIGH_RUN_DIR
"""
import json
import os
import sys

PAPER = {
    "low": {"hip": 8e-7, "thigh": 3e-5, "knee": 2e-3, "ankle": 0.1, "heel": 700, "toe": 900},
    "high": {"hip": 8e-7, "thigh": 2e-5, "knee": 7e-4, "ankle": 0.02, "heel": 750, "toe": 2000},
}


def main(low_dir, high_dir):
    runs = {k: json.load(open(os.path.join(d, "summary.json"))) for k, d in (("low", low_dir), ("high", high_dir))}
    print("| quantity | paper, low | rpbc, low | paper, high | rpbc, high |")
    print("|---|---|---|---|---|")
    for j in ("hip", "thigh", "knee", "ankle"):
        cells = []
        for case in ("low", "high"):
            cells += [f"{PAPER[case][j]:.1e}", f"{runs[case]['joints'][j]['peak_square_error']:.2e}"]
        mode = runs["low"]["joints"][j]["mode"]
        print(f"| {j} ({mode}) peak square error | " + " | ".join(cells) + " |")
    for p in ("heel", "toe"):
        cells = []
        for case in ("low", "high"):
            cells += [f"{PAPER[case][p]:.0f}", f"{runs[case]['contacts'][p]['peak_normal_force_N']:.0f}"]
        print(f"| {p} peak normal force [N] | " + " | ".join(cells) + " |")
    for case in ("low", "high"):
        s = runs[case]
        print(f"\n{case}: status {s['status']}, {s['solver']['steps']} steps, "
              f"{s['solver']['rhs_evals']} rhs evaluations, plant ‖Θ−Θ₀‖/‖Θ₀‖ = {s['plant']['relative_norm']:.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
