#!/usr/bin/python3
"""Renders the paper's figures (Mohammadi & Richter, Figs. 4-9) from an `rpbc simulate` run.

Usage: plot_paper_figures.py RUN_DIR [RUN_DIR ...]
Writes RUN_DIR/fig_joints.png (reference and actual joint trajectories, Figs. 4/7),
RUN_DIR/fig_square_errors.png (squared tracking errors, Figs. 5/8) and
RUN_DIR/fig_contact_forces.png (heel and toe normal forces, Figs. 6/9).
"""
import csv
import os
import sys

import matplotlib

from report_inputs import fail, guarded, load_json, results_dir, usage

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_timeseries(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    cols = {name: [float(r[i]) for r in data] for i, name in enumerate(header)}
    return cols


def joint_names(cols):
    return [c[2:] for c in cols if c.startswith("q_")]


def unit(name, summary):
    # Prismatic joints (the hip slide) are in metres, revolute ones in radians.
    return "m" if name == "hip" else "rad"


def plot_run(run_dir):
    results_dir(run_dir, ["summary.json"], "rpbc simulate")
    if not os.path.isfile(os.path.join(run_dir, "timeseries.csv")):
        fail(f"{run_dir}: no timeseries.csv: the run was made with /output/timeseries=false "
             "(as rpbc optimize's best.json is); run it again with --set /output/timeseries=true")
    cols = read_timeseries(os.path.join(run_dir, "timeseries.csv"))
    summary = load_json(os.path.join(run_dir, "summary.json"))
    title = summary["name"]
    t = cols["t"]
    joints = joint_names(cols)

    fig, axes = plt.subplots(len(joints), 1, figsize=(8, 2.2 * len(joints)), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    for ax, j in zip(axes, joints):
        ax.plot(t, cols["qref_" + j], "k--", lw=1.0, label="reference")
        ax.plot(t, cols["q_" + j], "C0", lw=1.0, label="actual")
        mode = summary["joints"][j]["mode"]
        ax.set_ylabel(f"{j} [{unit(j, summary)}]\n({mode})")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{title}: joint reference and actual trajectories")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "fig_joints.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(len(joints), 1, figsize=(8, 2.2 * len(joints)), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    for ax, j in zip(axes, joints):
        ax.plot(t, [e * e for e in cols["err_" + j]], "C3", lw=1.0)
        ax.set_ylabel(f"{j} error² [{unit(j, summary)}²]")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{title}: square of the tracking error")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "fig_square_errors.png"), dpi=110)
    plt.close(fig)

    points = [c[3:] for c in cols if c.startswith("Fn_")]
    if not points:  # a model without contact points: no force figure, and no stale one
        contact_figure = os.path.join(run_dir, "fig_contact_forces.png")
        if os.path.exists(contact_figure):
            os.remove(contact_figure)
        print(f"figures written to {run_dir} (no contact points: no force figure)")
        return
    fig, axes = plt.subplots(len(points), 1, figsize=(8, 2.5 * max(1, len(points))), sharex=True, squeeze=False)
    for ax, p in zip(axes[:, 0], points):
        ax.plot(t, cols["Fn_" + p], "C2", lw=1.0, label="normal F_z")
        ax.plot(t, cols["Ft_" + p], "C1", lw=0.8, label="tangential F_x")
        ax.set_ylabel(f"{p} force [N]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"{title}: ground contact forces")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "fig_contact_forces.png"), dpi=110)
    plt.close(fig)
    print(f"figures written to {run_dir}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        usage(__doc__)
    for d in sys.argv[1:]:
        guarded(plot_run, d)
