#!/usr/bin/python3
"""Renders a Monte Carlo campaign's distributions from its reports (`rpbc montecarlo`).

Usage: plot_campaign.py CAMPAIGN_DIR [CAMPAIGN_DIR ...]
Writes into each CAMPAIGN_DIR:
  fig_contact_forces.png  histograms of each contact point's peak normal force, with the
                          median, the 95th percentile and the CVaR 95 % marked;
  fig_tracking_errors.png box plots of the peak square tracking error per joint (log scale);
  fig_sensitivity.png     the factors that explain the toe peak force and the IC joints'
                          peak square errors (standardised regression coefficients).
Failed samples have empty cells and are left out, as in summary.json.
"""
import csv
import math
import os
import sys

import matplotlib

from report_inputs import guarded, load_json, results_dir, usage

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_columns(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        cols = {name: [] for name in header}
        for row in reader:
            if row[header.index("status")] != "ok":
                continue
            for name, cell in zip(header, row):
                cols[name].append(cell)
    return cols


def numbers(cells):
    return [float(c) for c in cells if c not in ("", "nan")]


def number(cell):
    """A float; an empty cell (no value) reads as NaN."""
    return float(cell) if cell not in ("", "nan") else math.nan


def plot_forces(cols, summary, out):
    points = sorted({k.split("/")[1] for k in cols if k.startswith("contacts/")})
    if not points:
        return
    fig, axes = plt.subplots(1, len(points), figsize=(5 * len(points), 3.8), squeeze=False)
    for ax, p in zip(axes[0], points):
        values = numbers(cols[f"contacts/{p}/peak_normal_force_N"])
        stats = summary["metrics"]["contacts"][p]["peak_normal_force_N"]
        ax.hist(values, bins=max(5, min(50, int(math.sqrt(len(values))) * 2)), color="#4c72b0")
        for key, style, label in (("p50", "-", "median"), ("p95", "--", "95th pct"),
                                  ("cvar95", ":", "CVaR 95 %")):
            if stats[key] is not None:
                ax.axvline(stats[key], color="k", linestyle=style, label=f"{label} {stats[key]:.0f} N")
        ax.set_title(f"{p}: peak normal force ({len(values)} samples)")
        ax.set_xlabel("N")
        ax.set_ylabel("samples")
        ax.legend(fontsize=8)
    fig.suptitle(summary["name"])
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_contact_forces.png"), dpi=120)
    plt.close(fig)


def plot_errors(cols, summary, out):
    joints = [k.split("/")[1] for k in cols if k.startswith("joints/") and k.endswith("/peak_square_error")]
    data = [[max(v, 1e-300) for v in numbers(cols[f"joints/{j}/peak_square_error"])] for j in joints]
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.boxplot(data, labels=joints, whis=(5, 95))
    ax.set_yscale("log")
    ax.set_ylabel("peak square error [rad² or m²]")
    ax.set_title(f"{summary['name']}: tracking error over {summary['succeeded']} plants")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_tracking_errors.png"), dpi=120)
    plt.close(fig)


def plot_sensitivity(path, summary, out, top=6):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    wanted = ["contacts/toe/peak_normal_force_N"] + [
        f"joints/{j}/peak_square_error" for j, v in summary["metrics"]["joints"].items()
    ]
    panels = []
    for m in wanted:
        ranked = [r for r in rows if r["metric"] == m and r["rank"]]
        if ranked:
            panels.append((m, ranked[:top]))
    if not panels:
        return False
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False)
    for ax, (m, ranked) in zip(axes[0], panels):
        names = [r["factor"] for r in ranked][::-1]
        src = [number(r["src"]) for r in ranked][::-1]
        ax.barh(names, src, color=["#c44e52" if s > 0 else "#4c72b0" for s in src])
        ax.axvline(0, color="k", linewidth=0.5)
        ax.set_title(f"{m}\nR² = {number(ranked[0]['r_squared']):.2f}", fontsize=9)
        ax.set_xlabel("standardised regression coefficient")
        ax.tick_params(axis="y", labelsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_sensitivity.png"), dpi=120)
    plt.close(fig)
    return True


FIGURES = ("fig_contact_forces.png", "fig_tracking_errors.png", "fig_sensitivity.png")


def remove_stale(d, names):
    for name in names:
        if os.path.exists(os.path.join(d, name)):
            os.remove(os.path.join(d, name))


def main(dirs):
    for d in dirs:
        results_dir(d, ["summary.json", "samples.csv", "sensitivity.csv"], "rpbc montecarlo")
        summary = load_json(os.path.join(d, "summary.json"))
        if not summary["succeeded"]:
            remove_stale(d, FIGURES)
            print(f"{d}: no sample succeeded: no figures", file=sys.stderr)
            continue
        cols = read_columns(os.path.join(d, "samples.csv"))
        plot_forces(cols, summary, d)
        plot_errors(cols, summary, d)
        if plot_sensitivity(os.path.join(d, "sensitivity.csv"), summary, d):
            print(f"figures in {d}")
        else:
            remove_stale(d, ["fig_sensitivity.png"])
            print(f"figures in {d} (no sensitivity figure: sensitivity.csv ranks no factor, "
                  "which needs more succeeded samples than factors)")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        usage(__doc__)
    guarded(main, sys.argv[1:])
