#!/usr/bin/python3
"""Optimization benchmark: prints one JSON record.

  nominal   evaluations per second of experiments/optimize_balanced.json (24 parameters, the
            paper's 5 s case on the spec's plant): median over REPEATS runs of EVALS evaluations;
  ensemble  the same for experiments/optimize_robust.json (24 parameters, a 16-member ensemble,
            CVaR), at 2 threads, and the projected wall time of its 500-evaluation run (the
            issue's target: under 10 minutes). --full runs the 500 evaluations instead.

Usage: bench_optimize.py [--rpbc BUILD/rpbc] [--evals 40] [--ensemble-evals 12] [--repeats 3] [--full]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(rpbc, spec, out, evals, threads, extra=()):
    cmd = [rpbc, "optimize", os.path.join(ROOT, "experiments", spec), "--out", out, "--force",
           "--quiet", "--max-evaluations", str(evals), "--threads", str(threads)] + list(extra)
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if proc.returncode not in (0, 3):
        sys.exit(f"{' '.join(cmd)} exited with {proc.returncode}: {proc.stderr.decode()}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rpbc", default=os.path.join(ROOT, "build", "rpbc"))
    p.add_argument("--evals", type=int, default=40)
    p.add_argument("--ensemble-evals", type=int, default=12)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--full", action="store_true")
    a = p.parse_args()
    tmp = tempfile.mkdtemp(prefix="rpbc_bench_opt_")
    try:
        nominal = [run(a.rpbc, "optimize_balanced.json", os.path.join(tmp, "n"), a.evals, 1)
                   ["timing"]["evaluations_per_second"] for _ in range(a.repeats)]
        ensemble = [run(a.rpbc, "optimize_robust.json", os.path.join(tmp, "e"), a.ensemble_evals, 2)
                    ["timing"]["evaluations_per_second"] for _ in range(a.repeats)]
        record = {
            "nominal": {"spec": "experiments/optimize_balanced.json", "parameters": 24,
                        "evaluations_per_run": a.evals, "threads": 1,
                        "evaluations_per_second": statistics.median(nominal)},
            "ensemble": {"spec": "experiments/optimize_robust.json", "parameters": 24, "members": 16,
                         "evaluations_per_run": a.ensemble_evals, "threads": 2,
                         "evaluations_per_second": statistics.median(ensemble)},
        }
        record["ensemble"]["projected_500_evaluations_s"] = 500 / record["ensemble"]["evaluations_per_second"]
        if a.full:
            # No tolerance stop: exactly 500 evaluations.
            s = run(a.rpbc, "optimize_robust.json", os.path.join(tmp, "full"), 500, 2,
                    ["--set", "/optimize/ftol_rel=0", "--set", "/optimize/xtol_rel=0"])
            record["ensemble"]["measured_500_evaluations"] = s["evaluations"]["total"] - 1
            record["ensemble"]["measured_500_evaluations_s"] = s["timing"]["wall_time_s"]
        print(json.dumps(record, indent=2))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
