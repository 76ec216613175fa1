#!/usr/bin/python3
"""Instructions executed by the paper's 5 s simulations, counted by valgrind's callgrind.

  bench_instructions.py [--build build] [--markdown]

Wall times on a shared machine drift by tens of per cent between runs (docs/performance.md);
an instruction count does not. This counts what `sim::simulate` executes (CVODE and libm
included, start-up and file output excluded) for both paper cases, with the time series off,
and prints one JSON record or a markdown table. It needs valgrind (Debian's package) and takes
about 4 s. Build in Release first (scripts/build.sh); the count depends on the
compiler and its flags, so compare builds of one toolchain.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The function whose execution is counted (callgrind's --toggle-collect takes its demangled
# signature; lib/sim/simulate.hpp).
SIMULATE = ("rpbc::sim::simulate(rpbc::sim::Experiment const&, rpbc::sim::TimeseriesSink*, "
            "std::atomic<bool> const*, rpbc::sim::SolverTraceSink*)")
CASES = ["paper_low_impedance", "paper_high_impedance"]


def count(rpbc, case, work):
    out = os.path.join(work, case)
    profile = os.path.join(work, case + ".callgrind")
    run = subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={profile}",
         f"--toggle-collect={SIMULATE}", rpbc, "simulate",
         os.path.join(ROOT, "experiments", case + ".json"), "--set", "/output/timeseries=false",
         "--out", out, "--force", "--quiet"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if run.returncode == 3:  # a check failed, or the run did (its status says): counts are whole
        print(f"bench_instructions: {case}: exit code 3 (a failed check or run)", file=sys.stderr)
    elif run.returncode != 0:  # rpbc's own message is the last lines of valgrind's output
        tail = "\n".join(run.stderr.strip().splitlines()[-5:])
        sys.exit(f"bench_instructions: {case} exited with {run.returncode}:\n{tail}")
    instructions = None
    with open(profile) as f:
        for line in f:
            m = re.match(r"(?:summary|totals):\s+(\d+)", line)
            if m:
                instructions = int(m.group(1))
    if not instructions:
        sys.exit(f"bench_instructions: no instructions counted in {SIMULATE} "
                 "(was its signature changed? update SIMULATE)")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    solver = summary.get("solver", {})
    return {"instructions": instructions, "steps": solver.get("steps"),
            "rhs_evals": solver.get("rhs_evals"), "status": summary.get("status")}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--markdown", action="store_true")
    a = p.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("bench_instructions: valgrind not found (apt-get install valgrind)")
    rpbc = os.path.join(a.build, "rpbc")
    with tempfile.TemporaryDirectory() as work:
        record = {case: count(rpbc, case, work) for case in CASES}
    if not a.markdown:
        print(json.dumps({"rpbc_instructions_record": "1", "cases": record}, indent=2))
        return
    print("| 5 s case | instructions in sim::simulate | steps | right-hand sides |")
    print("|---|---|---|---|")
    for case, r in record.items():
        counts = [f"{r[k]:,}" if isinstance(r[k], int) else "?" for k in ("steps", "rhs_evals")]
        print(f"| {case} | {r['instructions'] / 1e6:,.2f} M | {counts[0]} | {counts[1]} |")


if __name__ == "__main__":
    main()
