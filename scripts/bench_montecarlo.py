#!/usr/bin/python3
"""Monte Carlo benchmark: prints one JSON record.

  samples_per_second   the paper's 5 s case (experiments/campaign_low_impedance.json), at 1
                       and 2 threads: median over REPEATS campaigns of SAMPLES samples each;
  peak_rss_MiB         peak resident memory of whole campaigns of 1,000 and 10,000 samples.
                       Memory does not depend on the simulated duration, so these use a
                       0.05 s run per sample to finish in minutes; it must stay flat in N.

Usage: bench_montecarlo.py [--rpbc BUILD/rpbc] [--samples 40] [--repeats 3]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPEC = os.path.join(ROOT, "experiments", "campaign_low_impedance.json")


def run(rpbc, out, args):
    """Runs one campaign; returns (wall seconds, peak RSS in MiB, summary)."""
    cmd = [rpbc, "montecarlo", SPEC, "--out", out, "--force", "--progress", "none", "--quiet"] + args
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - start
    code = os.waitstatus_to_exitcode(status)
    if code not in (0, 3):
        sys.exit(f"{' '.join(cmd)} exited with {code}: {proc.stderr.read().decode()}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return wall, usage.ru_maxrss / 1024.0, summary


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rpbc", default=os.path.join(ROOT, "build", "rpbc"))
    p.add_argument("--samples", type=int, default=40)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--memory-samples", default="1000,10000")
    a = p.parse_args()
    tmp = tempfile.mkdtemp(prefix="rpbc_bench_mc_")
    record = {"spec": os.path.relpath(SPEC, ROOT), "samples_per_run": a.samples,
              "repeats": a.repeats, "cpus": os.cpu_count()}
    try:
        rates = {}
        for threads in (1, 2):
            per_run = []
            for _ in range(a.repeats):
                _, _, s = run(a.rpbc, os.path.join(tmp, "rate"),
                              ["--samples", str(a.samples), "--threads", str(threads)])
                per_run.append(s["timing"]["samples_per_second"])
            rates[f"threads_{threads}"] = statistics.median(per_run)
        record["samples_per_second"] = rates
        record["samples_per_second_per_core_target"] = 100
        memory = {}
        for n in [int(x) for x in a.memory_samples.split(",")]:
            wall, rss, s = run(a.rpbc, os.path.join(tmp, "memory"),
                               ["--samples", str(n), "--threads", "2", "--set", "/duration_s=0.05",
                                "--set", "/output/impedance_fit_start_s=0.01"])
            memory[str(n)] = {"peak_rss_MiB": round(rss, 1), "wall_time_s": round(wall, 2),
                              "completed": s["completed"]}
        record["peak_rss"] = memory
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(record, indent=2))


if __name__ == "__main__":
    main()
