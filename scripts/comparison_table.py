#!/usr/bin/env python3
"""The controller comparison as Markdown (scripts/run_controller_comparison.sh).

Usage: comparison_table.py RESULTS_DIR [--compact]

Reads RESULTS_DIR/<scenario>/sweep.csv and <scenario>_fsi/sweep.csv (rpbc sweep of Monte Carlo
campaigns, one row per controller type) and rates/, rates_fsi/ (single runs over the sample
rate), and prints one table of peak forces, tracking errors, energy and failure rate over the
ensemble, and the lowest sample rate at which each controller survives.
"""
import csv
import math
import sys
from pathlib import Path

from report_inputs import fail, guarded, usage

SCENARIOS = [("continuous", "continuous (the paper's setting)"),
             ("limits", "continuous + torque limits"),
             ("digital_1kHz", "digital, 1 kHz + noise + limits"),
             ("digital_20kHz", "digital, 20 kHz + noise + limits")]
NAMES = {"robust_passivity": "robust passivity (paper)", "passivity": "passivity, ρ = 0",
         "computed_torque": "computed torque", "pd_gravity": "PD + gravity",
         "finite_state_impedance": "finite-state impedance (tuned)"}


def rows(path):
    if not path.exists():
        return []
    with path.open() as f:
        return list(csv.DictReader(f))


def number(row, key):
    value = row.get(key, "")
    try:
        return float(value)
    except ValueError:
        return math.nan


def fmt(x, digits=3):
    if math.isnan(x):
        return "–"
    if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        return f"{x:.2e}"
    return f"{x:.{digits}g}"


def lost(sweep_dir, row, bound=1.0):
    """Samples that failed, or whose knee peak square error exceeds `bound` rad² (a lost run
    that saturated actuators kept bounded), from the point's samples.csv."""
    samples = rows(sweep_dir / "points" / row["point"] / "samples.csv")
    count = sum(1 for r in samples
                if r["status"] != "ok" or not number(r, "joints/knee/peak_square_error") <= bound)
    return count, len(samples)


def compact(root):
    """The README's table: one row per controller, one column group per scenario."""
    print("| controller | scenario | lost | toe peak F_n [N] | knee peak q̃² | ankle peak q̃² | "
          "knee+ankle energy [J] |")
    print("|---|---|---|---|---|---|---|")
    by_kind = {}
    for scenario, label in SCENARIOS:
        for sub in (scenario, f"{scenario}_fsi"):
            for row in rows(root / sub / "sweep.csv"):
                by_kind.setdefault(row["/controller/type"], []).append((label, root / sub, row))
    for kind, entries in by_kind.items():
        for label, sweep_dir, row in entries:
            n_lost, n = lost(sweep_dir, row)
            energy = number(row, "joints/knee/energy_consumed_J.p50") + number(
                row, "joints/ankle/energy_consumed_J.p50")
            print(f"| {NAMES.get(kind, kind)} | {label} | {n_lost}/{n} | "
                  f"{fmt(number(row, 'contacts/toe/peak_normal_force_N.p50'))} | "
                  f"{fmt(number(row, 'joints/knee/peak_square_error.p50'))} | "
                  f"{fmt(number(row, 'joints/ankle/peak_square_error.p50'))} | {fmt(energy)} |")


def main():
    if len(sys.argv) < 2 or sys.argv[1].startswith("-"):
        usage(__doc__)
    root = Path(sys.argv[1])
    if not root.is_dir():
        fail(f"{root}: no such directory")
    if not any((root / s / "sweep.csv").exists() for s, _ in SCENARIOS):
        fail(f"{root}: no <scenario>/sweep.csv: not the output of scripts/run_controller_comparison.sh")
    if "--compact" in sys.argv[2:]:
        compact(root)
        return
    print("## Controller comparison over the Monte Carlo ensemble\n")
    print("Medians over the samples that finished, with the 95th percentile and the maximum in "
          "brackets (a few lost samples make means meaningless); peak square errors in rad²; energy "
          "is the mean consumed by the knee and ankle actuators over 5 s; 'failed' counts samples "
          "that ended with a failed status; 'lost' adds those whose knee peak square error exceeds "
          "1 rad² (a saturated actuator keeps a lost run bounded).\n")
    header = ["scenario", "controller", "failed", "lost", "toe peak F_n [N]", "heel peak F_n [N]",
              "knee peak q̃²", "ankle peak q̃²", "thigh peak q̃²", "knee+ankle energy [J]",
              "knee max \\|u\\| [N·m]"]  # a bare | would split the Markdown cell
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for scenario, label in SCENARIOS:
        for row in rows(root / scenario / "sweep.csv") + rows(root / f"{scenario}_fsi" / "sweep.csv"):
            ok, failed = number(row, "samples_ok"), number(row, "samples_failed")
            total = ok + failed

            def stat(metric, spread=True):
                median = number(row, metric + ".p50")
                if not spread:
                    return fmt(median)
                return (f"{fmt(median)} ({fmt(number(row, metric + '.p95'))}, "
                        f"{fmt(number(row, metric + '.max'))})")

            energy = number(row, "joints/knee/energy_consumed_J.mean") + number(
                row, "joints/ankle/energy_consumed_J.mean")
            cells = [label, NAMES.get(row["/controller/type"], row["/controller/type"]),
                     f"{int(failed)}/{int(total)}" if total == total else "–",
                     "{}/{}".format(*lost(root / (scenario if row["/controller/type"] !=
                                                  "finite_state_impedance" else f"{scenario}_fsi"), row)),
                     stat("contacts/toe/peak_normal_force_N"),
                     stat("contacts/heel/peak_normal_force_N"),
                     stat("joints/knee/peak_square_error"), stat("joints/ankle/peak_square_error"),
                     stat("joints/thigh/peak_square_error"), fmt(energy),
                     stat("joints/knee/max_abs_torque", False)]
            print("| " + " | ".join(cells) + " |")
    print()
    rate_rows = rows(root / "rates" / "sweep.csv") + rows(root / "rates_fsi" / "sweep.csv")
    if rate_rows:
        print("## Lowest sample rate that survives (the spec's plant, no noise, the paper's gains)\n")
        by_type = {}
        for row in rate_rows:
            by_type.setdefault(row["/controller/type"], []).append(
                (float(row["/controller/digital/sample_rate_hz"]), row["status"], row["reason"]))
        print("| controller | rates that finish 5 s | lowest | first failure |")
        print("|---|---|---|---|")
        for kind, runs in by_type.items():
            runs.sort()
            good = [r for r, s, _ in runs if s == "ok"]
            # The lowest rate from which every higher rate also finishes.
            lowest = next((r for r, _, _ in runs if all(s == "ok" for q, s, _ in runs if q >= r)),
                          math.nan)
            failure = next((f"{r:g} Hz: {why[:70]}".replace("|", "\\|") for r, s, why in runs
                            if s != "ok"), "–")
            # None survives: the bound is above the highest rate tried.
            above = f"> {max(r for r, _, _ in runs) / 1000:g} kHz"
            print(f"| {NAMES.get(kind, kind)} | {', '.join(f'{r / 1000:g}k' for r in good) or 'none'} "
                  f"| {fmt(lowest) + ' Hz' if lowest == lowest else above} | {failure} |")


if __name__ == "__main__":
    guarded(main)
