#!/usr/bin/env python3
"""Figure and table of the hip weight-emulation study (scripts/run_hip_weight_study.sh).

Usage: plot_hip_weight.py STUDY_DIR

Reads STUDY_DIR/{paper_low_impedance,hip_weight_emulation}/{timeseries.csv,summary.json};
writes hip_weight.png (belt normal force and hip height, last two strides) and prints a table.
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CASES = [("paper_low_impedance", "hip position-controlled (paper)"),
         ("hip_weight_emulation", "hip impedance, 60 kg emulated")]


def series(path, columns):
    with path.open() as f:
        rows = list(csv.DictReader(f))
    return {c: [float(r[c]) for r in rows] for c in columns}


def main():
    root = Path(sys.argv[1])
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    print("| case | heel peak F_n [N] | toe peak F_n [N] | mean stance F_n [N] | hip max \\|q̃\\| [m] | "
          "knee peak q̃² | ankle peak q̃² | hip energy [J] |")
    print("|---|---|---|---|---|---|---|---|")
    for case, label in CASES:
        d = root / case
        s = series(d / "timeseries.csv", ["t", "Fn_heel", "Fn_toe", "q_hip", "qref_hip"])
        summary = json.loads((d / "summary.json").read_text())
        total = [h + t for h, t in zip(s["Fn_heel"], s["Fn_toe"])]
        keep = [i for i, t in enumerate(s["t"]) if t >= s["t"][-1] - 2.2]
        ax[0].plot([s["t"][i] for i in keep], [total[i] for i in keep], label=label)
        ax[1].plot([s["t"][i] for i in keep], [s["q_hip"][i] for i in keep], label=label)
        stance = [f for f, t in zip(total, s["t"]) if f > 1 and t >= 1.0]
        j, c = summary["joints"], summary["contacts"]
        print(f"| {label} | {c['heel']['peak_normal_force_N']:.0f} | {c['toe']['peak_normal_force_N']:.0f} | "
              f"{sum(stance) / max(1, len(stance)):.0f} | {j['hip']['max_abs_error']:.4f} | "
              f"{j['knee']['peak_square_error']:.3g} | {j['ankle']['peak_square_error']:.3g} | "
              f"{j['hip']['energy_consumed_J']:.0f} |")
    ax[0].axhline(60 * 9.81, color="grey", ls=":", label="m g, m = 60 kg")
    ax[0].set_ylabel("belt normal force, heel + toe [N]")
    ax[0].legend(fontsize=8)
    ax[1].plot([s["t"][i] for i in keep], [s["qref_hip"][i] for i in keep], "k:", label="reference")
    ax[1].set_ylabel("hip height q1 [m]")
    ax[1].set_xlabel("t [s]")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(root / "hip_weight.png", dpi=110)


if __name__ == "__main__":
    main()
