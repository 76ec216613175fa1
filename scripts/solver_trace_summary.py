#!/usr/bin/env python3
"""Where a run's solver steps go, from `rpbc simulate … --solver-trace`.

Usage: solver_trace_summary.py RUN_DIR [--window SECONDS] [--after-root SECONDS] [--json]

Reads RUN_DIR/solver_trace.csv and prints the steps by the state that limited them (the one
whose weighted local error estimate was the largest), by BDF order, the steps taken within
--after-root (default 0.006 s) after each contact root (the multistep restart there), and the
densest --window (default 0.05 s) stretches of the run. --json prints the same as one object.
"""
import csv
import json
import math
import os
import sys
from collections import Counter

from report_inputs import fail, guarded, results_dir, usage


def summarize(rows, window, after_root):
    steps = len(rows)
    t = [float(r["t_s"]) for r in rows]
    for i in range(1, steps):
        if not t[i] > t[i - 1]:
            fail(f"row {i + 2} of the trace: t_s = {t[i]!r} does not come after {t[i - 1]!r}; "
                 "rpbc writes the steps in time order")
    by_state = Counter(r["limiting_state"] or "(none)" for r in rows)
    by_order = Counter(int(r["order"]) for r in rows)
    roots = [t[i] for i, r in enumerate(rows) if r["root"] == "1"]
    # A step belongs to the window after the latest root before it, if it is that close.
    after, last_root, k = 0, None, 0
    for i, ti in enumerate(t):
        while k < len(roots) and roots[k] < ti:
            last_root = roots[k]
            k += 1
        if last_root is not None and ti - last_root <= after_root:
            after += 1
    bins = Counter(int(ti // window) for ti in t)
    limit_in_bin = {}
    for ti, r in zip(t, rows):
        limit_in_bin.setdefault(int(ti // window), Counter())[r["limiting_state"] or "(none)"] += 1
    densest = [{"from_s": b * window, "to_s": (b + 1) * window, "steps": n,
                "limiting": dict(limit_in_bin[b].most_common(2))}
               for b, n in sorted(bins.items(), key=lambda kv: (-kv[1], kv[0]))[:5]]
    last = rows[-1] if rows else {}
    return {
        "steps": steps,
        "end_s": t[-1] if t else 0.0,
        "error_test_failures": int(last.get("error_test_failures", 0)),
        "nonlinear_convergence_failures": int(last.get("nonlinear_convergence_failures", 0)),
        "roots": len(roots),
        "steps_by_limiting_state": dict(by_state.most_common()),
        "steps_by_order": {str(q): by_order[q] for q in sorted(by_order)},
        "after_root_s": after_root,
        "steps_after_roots": after,
        "window_s": window,
        "densest_windows": densest,
    }


def share(n, total):
    return f"{n:,} ({100.0 * n / total:.1f} %)" if total else f"{n:,}"


def print_text(s):
    total = s["steps"]
    print(f"{total:,} steps to t = {s['end_s']:g} s, {s['error_test_failures']:,} error-test "
          f"failures, {s['nonlinear_convergence_failures']:,} convergence failures, "
          f"{s['roots']} contact roots")
    print("steps by limiting state: " + ", ".join(
        f"{name} {share(n, total)}" for name, n in s["steps_by_limiting_state"].items()))
    print("steps by order: " + ", ".join(
        f"{q}: {share(n, total)}" for q, n in s["steps_by_order"].items()))
    print(f"within {s['after_root_s'] * 1e3:g} ms after a root: {share(s['steps_after_roots'], total)}")
    print(f"densest {s['window_s'] * 1e3:g} ms windows:")
    for w in s["densest_windows"]:
        limiting = ", ".join(f"{name} {n}" for name, n in w["limiting"].items())
        print(f"  {w['from_s']:.3f}–{w['to_s']:.3f} s: {w['steps']:,} steps (limiting: {limiting})")


def positive(text, option):
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (value > 0 and math.isfinite(value)):
        fail(f"{option} needs a positive, finite number of seconds, got {text!r}")
    return value


def main(argv):
    args, window, after_root, as_json = [], 0.05, 0.006, False
    i = 0
    while i < len(argv):
        if argv[i] in ("--window", "--after-root"):
            if i + 1 >= len(argv):
                usage(__doc__)
            value = positive(argv[i + 1], argv[i])
            if argv[i] == "--window":
                window = value
            else:
                after_root = value
            i += 2
            continue
        if argv[i] == "--json":
            as_json = True
        elif argv[i].startswith("-"):
            usage(__doc__)
        else:
            args.append(argv[i])
        i += 1
    if len(args) != 1:
        usage(__doc__)
    run_dir = results_dir(args[0], ["solver_trace.csv"], "rpbc simulate --solver-trace")
    with open(os.path.join(run_dir, "solver_trace.csv"), newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        expected = {"t_s", "order", "limiting_state", "root", "stop", "error_test_failures",
                    "nonlinear_convergence_failures"}
        if not expected <= set(reader.fieldnames or []):
            fail(f"{run_dir}/solver_trace.csv: not a solver trace (its columns are "
                 f"{reader.fieldnames})")
        rows = list(reader)
    s = summarize(rows, window, after_root)
    if as_json:
        print(json.dumps(s, indent=1))
    else:
        print_text(s)


if __name__ == "__main__":
    guarded(main, sys.argv[1:])
