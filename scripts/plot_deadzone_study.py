#!/usr/bin/env python3
"""Figures and tables of the deadzone study (scripts/run_deadzone_study.sh).

Usage: plot_deadzone_study.py STUDY_DIR

Reads STUDY_DIR/grid/sweep.csv (ε × ρ) and STUDY_DIR/switching/sweep.csv, writes
epsilon_study.png (ultimate bounds, chattering and solver cost against ε at the paper's ρ) and
attained_impedance.png (attained against target across ε and ρ), and prints Markdown tables.
"""
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

JOINTS = ["hip", "thigh", "knee", "ankle"]
MC, IC = ["hip", "thigh"], ["knee", "ankle"]


def load(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def num(row, key):
    try:
        return float(row.get(key, ""))
    except ValueError:
        return math.nan


def chattering(row):
    """Total variation of u over the run, summed over the joints, per second [N·m/s]."""
    return sum(num(row, f"joints/{j}/torque_total_variation") for j in JOINTS) / num(row, "end_time_s")


def signed_error(sweep_dir, row, joint, field):
    """attained / target − 1 of the point's impedance fit (from its summary.json)."""
    summary = json.loads((sweep_dir / "points" / row["point"] / "summary.json").read_text())
    fit = summary["impedance"][joint]
    attained, target = fit["attained"][field], fit["target"][field]
    return math.nan if attained is None else attained / target - 1


def main():
    root = Path(sys.argv[1])
    grid = load(root / "grid" / "sweep.csv")
    switching = load(root / "switching" / "sweep.csv")
    rho_key, eps_key = "/controller/robust/rho_relative", "/controller/robust/epsilon"
    rhos = sorted({float(r[rho_key]) for r in grid})
    paper = [r for r in grid if float(r[rho_key]) == 0.1]
    paper.sort(key=lambda r: float(r[eps_key]))
    eps = [float(r[eps_key]) for r in paper]
    sw = next((r for r in switching if float(r[rho_key]) == 0.1), None)

    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    for j in MC:
        ax[0].loglog(eps, [num(r, f"joints/{j}/ultimate_abs_error") for r in paper], "o-",
                     label=f"max |q̃| {j} (MC)")
    ax[0].loglog(eps, [max(num(r, f"joints/{j}/ultimate_abs_r") for j in JOINTS) for r in paper],
                 "s--", label="max |r| (all joints)")
    if sw:
        ax[0].axhline(max(num(sw, f"joints/{j}/ultimate_abs_error") for j in MC), color="grey",
                      ls=":", label="switching law, max |q̃| MC")
    ax[0].set_xlabel("deadzone width ε")
    ax[0].set_ylabel("ultimate bound after 1 s [rad, m, 1/s]")
    ax[0].legend(fontsize=7)
    ax[1].loglog(eps, [chattering(r) for r in paper], "o-")
    if sw:
        ax[1].axhline(chattering(sw), color="grey", ls=":", label="switching law")
        ax[1].legend(fontsize=7)
    ax[1].set_xlabel("deadzone width ε")
    ax[1].set_ylabel("total variation of u [N·m/s]")
    ax[2].loglog(eps, [num(r, "solver/rhs_evals") for r in paper], "o-", label="RHS evaluations")
    ax[2].loglog(eps, [num(r, "solver/steps") for r in paper], "s--", label="steps")
    if sw:
        ax[2].axhline(num(sw, "solver/rhs_evals"), color="grey", ls=":", label="switching, RHS")
    ax[2].set_xlabel("deadzone width ε")
    ax[2].set_ylabel("solver cost (5 s)")
    ax[2].legend(fontsize=7)
    fig.suptitle("Deadzone law, paper low-impedance case, ρ = 0.1‖Θ₀‖")
    fig.tight_layout()
    fig.savefig(root / "epsilon_study.png", dpi=110)

    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for a, (joint, field) in zip(ax.flat, [(j, f) for j in IC for f in ("b", "k")]):
        for rho in rhos:
            rows = sorted((r for r in grid if float(r[rho_key]) == rho), key=lambda r: float(r[eps_key]))
            a.semilogx([float(r[eps_key]) for r in rows],
                       [100 * signed_error(root / "grid", r, joint, field) for r in rows],
                       "o-", label=f"ρ = {rho:g}‖Θ₀‖")
        a.set_title(f"{joint}: attained {field} vs target")
        a.set_ylabel("attained / target − 1 [%]")
        a.axhline(0, color="grey", lw=0.5)
    for a in ax[1]:
        a.set_xlabel("deadzone width ε")
    ax[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(root / "attained_impedance.png", dpi=110)

    print("## The ε study (ρ = 0.1‖Θ₀‖, the paper's low-impedance case)\n")
    print("| ε | max \\|q̃\\| hip [m] | max \\|q̃\\| thigh [rad] | max \\|r\\| | deadzone share | "
          "TV(u) [N·m/s] | RHS evals | steps |")
    print("|---|---|---|---|---|---|---|---|")
    for r in paper + ([sw] if sw else []):
        label = r.get(eps_key, "switching") if r is not sw else "switching"
        print(f"| {label} | {num(r, 'joints/hip/ultimate_abs_error'):.3g} | "
              f"{num(r, 'joints/thigh/ultimate_abs_error'):.3g} | "
              f"{max(num(r, f'joints/{j}/ultimate_abs_r') for j in JOINTS):.3g} | "
              f"{num(r, 'robust/deadzone_fraction'):.3f} | {chattering(r):.4g} | "
              f"{num(r, 'solver/rhs_evals'):.0f} | {num(r, 'solver/steps'):.0f} |")
    print("\n## Attained against target impedance (attained / target − 1 of the least-squares fit)\n")
    print("| ρ/‖Θ₀‖ | ε | knee I | knee b | knee k | ankle I | ankle b | ankle k |")
    print("|---|---|---|---|---|---|---|---|")
    for r in sorted(grid, key=lambda r: (float(r[rho_key]), float(r[eps_key]))):
        cells = [f"{100 * signed_error(root / 'grid', r, j, f):+.2f} %" for j in IC for f in "Ibk"]
        print(f"| {r[rho_key]} | {r[eps_key]} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
