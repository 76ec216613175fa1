#!/usr/bin/python3
"""Renders an optimisation result directory (history and, for sweeps, the Pareto front).

Usage: plot_optimize.py RESULT_DIR [--out FIGDIR]
Reads RESULT_DIR/history.csv (required) and RESULT_DIR/pareto.csv (optional) and writes into
FIGDIR (default RESULT_DIR):
  convergence.png  the objective of every evaluation (failed ones as red crosses, at the top
                   edge when they have no value) and the best feasible objective so far, one
                   step line per run;
  pareto.png       the front sorted by the first objective with the knee marked, over all
                   evaluated points in grey when history.csv has matching pareto/<name> columns;
                   3-D for three objectives. The title gives pareto_summary.json's hypervolume.
A missing file or column, or a cell that is not a number, exits with status 2.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.transforms as mtransforms  # noqa: E402


class InputError(Exception):
    pass


def read_table(path, required, prefixes=()):
    """Rows of a CSV as dicts; every `required` column and at least one column per prefix."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames or []
            rows = list(reader)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    missing = [c for c in required if c not in header]
    missing += [p + "<name>" for p in prefixes if not any(c.startswith(p) for c in header)]
    if missing:
        raise InputError(f"{path}: missing column(s) {', '.join(missing)}")
    return header, rows


def number(row, column, path, line):
    """A float; empty or 'nan' cells (failed evaluations) read as NaN."""
    cell = (row.get(column) or "").strip()
    if cell == "" or cell.lower() == "nan":
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise InputError(f"{path}:{line}: column {column}: {cell!r} is not a number")


def integer(row, column, path, line):
    value = number(row, column, path, line)
    if not math.isfinite(value) or value != int(value):
        raise InputError(f"{path}:{line}: column {column}: expected an integer")
    return int(value)


def load_history(result_dir):
    path = os.path.join(result_dir, "history.csv")
    header, rows = read_table(path, ["evaluation", "run", "status", "objective", "feasible"])
    evals = []
    for line, row in enumerate(rows, start=2):  # line 1 is the header
        status = row["status"].strip()
        if status not in ("ok", "failed", "cached"):
            raise InputError(f"{path}:{line}: status {status!r} is not ok, failed or cached")
        evals.append({
            "evaluation": integer(row, "evaluation", path, line),
            "run": integer(row, "run", path, line),
            "status": status,
            "objective": number(row, "objective", path, line),
            "feasible": integer(row, "feasible", path, line) == 1,
            "terms": {c[len("term/"):]: number(row, c, path, line)
                      for c in header if c.startswith("term/")},
            # A Pareto sweep's objectives (pareto/<name>), normalised as in pareto.csv.
            "pareto": {c[len("pareto/"):]: number(row, c, path, line)
                       for c in header if c.startswith("pareto/")},
        })
    return evals


def plot_convergence(evals, out):
    fig, ax = plt.subplots(figsize=(7, 4.2))
    runs = sorted({e["run"] for e in evals})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    values = [e["objective"] for e in evals if math.isfinite(e["objective"])]
    log_y = bool(values) and min(values) > 0 and max(values) / min(values) > 100
    # Failed evaluations without a value sit at the top edge: x in data, y in axes units.
    top_edge = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    for k, run in enumerate(runs):
        colour = colours[k % len(colours)]
        mine = sorted((e for e in evals if e["run"] == run), key=lambda e: e["evaluation"])
        label = f"run {run}" if len(runs) > 1 else None
        good = [e for e in mine if e["status"] != "failed" and math.isfinite(e["objective"])]
        ax.plot([e["evaluation"] for e in good], [e["objective"] for e in good], ".",
                color=colour, alpha=0.5, markersize=5)
        best, xs, ys = math.inf, [], []
        for e in good:
            if e["feasible"] and e["objective"] < best:
                best = e["objective"]
            if math.isfinite(best):
                xs.append(e["evaluation"])
                ys.append(best)
        if xs:
            if mine[-1]["evaluation"] > xs[-1]:  # carry the best to the run's last evaluation
                xs.append(mine[-1]["evaluation"])
                ys.append(ys[-1])
            ax.step(xs, ys, where="post", color=colour, linewidth=1.6,
                    label=(label + ": best feasible") if label else "best feasible so far")
        failed = [e for e in mine if e["status"] == "failed"]
        valued = [e for e in failed if math.isfinite(e["objective"])]
        blank = [e for e in failed if not math.isfinite(e["objective"])]
        ax.plot([e["evaluation"] for e in valued], [e["objective"] for e in valued], "x",
                color="tab:red", markersize=5)
        ax.plot([e["evaluation"] for e in blank], [0.98] * len(blank), "x", color="tab:red",
                markersize=5, transform=top_edge, clip_on=False)
    if any(e["status"] == "failed" for e in evals):
        ax.plot([], [], "x", color="tab:red", label="failed")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective")
    n_failed = sum(e["status"] == "failed" for e in evals)
    ax.set_title(f"convergence: {len(evals)} evaluations, {n_failed} failed")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "convergence.png"), dpi=120)
    plt.close(fig)


def load_front(result_dir):
    path = os.path.join(result_dir, "pareto.csv")
    header, rows = read_table(path, ["point", "knee"], prefixes=["f/"])
    names = [c[len("f/"):] for c in header if c.startswith("f/")]
    if len(names) not in (2, 3):
        raise InputError(f"{path}: expected 2 or 3 f/<name> columns, found {len(names)}")
    front = []
    for line, row in enumerate(rows, start=2):
        front.append({
            "point": integer(row, "point", path, line),
            "knee": integer(row, "knee", path, line) == 1,
            "f": [number(row, "f/" + n, path, line) for n in names],
        })
    return names, front


def hypervolume_of(result_dir):
    path = os.path.join(result_dir, "pareto_summary.json")
    try:
        with open(path) as f:
            value = json.load(f).get("hypervolume")
    except (OSError, ValueError, AttributeError):
        return None
    is_number = isinstance(value, (int, float)) and not isinstance(value, bool)
    return value if is_number and math.isfinite(value) else None


def plot_pareto(names, front, evals, hypervolume, out):
    three_d = len(names) == 3
    fig = plt.figure(figsize=(6.5, 5.2) if three_d else (6.5, 4.6))
    ax = fig.add_subplot(projection="3d") if three_d else fig.add_subplot()
    cloud = [[e["pareto"][n] for n in names] for e in evals
             if e["status"] != "failed" and all(n in e["pareto"] for n in names)]
    cloud = [p for p in cloud if all(math.isfinite(v) for v in p)]
    shade = {"depthshade": False} if three_d else {}  # 3-D fading would hide the knee colour
    if cloud:
        ax.scatter(*zip(*cloud), s=8, color="0.8", label="evaluated", **shade)
    pts = sorted((p for p in front if all(math.isfinite(v) for v in p["f"])),
                 key=lambda p: p["f"])
    if pts:
        coords = list(zip(*(p["f"] for p in pts)))
        if three_d:
            ax.scatter(*coords, s=22, color="tab:blue", label="front", **shade)
        else:
            ax.plot(*coords, "o-", color="tab:blue", markersize=4, linewidth=1, label="front")
    for p in (p for p in pts if p["knee"]):
        kwargs = dict(marker="*", s=220, color="tab:orange", edgecolors="k", zorder=5,
                      label=f"knee (point {p['point']})", **shade)
        if three_d:
            ax.scatter(*p["f"], **kwargs)
            ax.text(*p["f"], f"  knee {p['point']}", fontsize=8)
        else:
            ax.scatter(*p["f"], **kwargs)
            ax.annotate(f"knee (point {p['point']})", p["f"], xytext=(8, 8),
                        textcoords="offset points", fontsize=8)
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    if three_d:
        ax.set_zlabel(names[2])
    title = f"Pareto front: {len(pts)} points"
    if hypervolume is not None:
        title += f", hypervolume {hypervolume:.4g}"
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pareto.png"), dpi=120)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result_dir")
    parser.add_argument("--out", help="directory for the PNGs (default RESULT_DIR)")
    args = parser.parse_args(argv)
    out = args.out or args.result_dir
    try:
        if not os.path.isdir(args.result_dir):
            raise InputError(f"{args.result_dir}: not a directory")
        evals = load_history(args.result_dir)
        front_path = os.path.join(args.result_dir, "pareto.csv")
        front = load_front(args.result_dir) if os.path.exists(front_path) else None
    except InputError as e:
        print(f"plot_optimize.py: {e}", file=sys.stderr)
        return 2
    except UnicodeDecodeError as e:
        print(f"plot_optimize.py: {args.result_dir}: a results file is not UTF-8 text ({e})",
              file=sys.stderr)
        return 2
    if not evals:
        print(f"plot_optimize.py: {args.result_dir}: history.csv has no evaluation to plot",
              file=sys.stderr)
        return 2
    if os.path.exists(out) and not os.path.isdir(out):
        print(f"plot_optimize.py: --out {out}: exists and is not a directory", file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    plot_convergence(evals, out)
    written = ["convergence.png"]
    if front is not None:
        names, points = front
        plot_pareto(names, points, evals, hypervolume_of(args.result_dir), out)
        written.append("pareto.png")
    print(f"wrote {', '.join(os.path.join(out, w) for w in written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
