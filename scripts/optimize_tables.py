#!/usr/bin/python3
"""The scheduling study's tables (markdown) from the result directories that
scripts/run_optimize_study.sh writes.

Usage: optimize_tables.py RESULTS_DIR
"""
import os
import sys

from report_inputs import fail, guarded, load_json, results_dir, usage

UNITS = {"peak_contact_force": "N", "tracking_error": "rad²", "energy_consumed_knee_ankle": "J"}


def summary(results, name):
    run = results_dir(os.path.join(results, name), ["summary.json"], "rpbc optimize")
    return load_json(os.path.join(run, "summary.json"))


def number(x, spec):
    return "–" if x is None else format(x, spec)  # null: a failed evaluation's term


def term_table(rows, caption):
    names = list(rows[0][1]["terms"].keys())
    head = "| schedule | J | " + " | ".join(
        f"{n} [{UNITS.get(n, '')}] (normalised)" for n in names) + " |"
    out = [caption, "", head, "|---" * (len(names) + 2) + "|"]
    for label, point in rows:
        cells = [f"{number(point['terms'][n]['value'], '.4g')} ({number(point['terms'][n]['normalised'], '.3f')})"
                 for n in names]
        out.append(f"| {label} | {point['objective']:.4f} | " + " | ".join(cells) + " |")
    return out


def main(results):
    lines = ["## Impedance scheduling study (rpbc optimize)", ""]
    bal = summary(results, "optimize_balanced")
    low = summary(results, "optimize_baseline_low")["best"]
    high = summary(results, "optimize_baseline_high")["best"]
    best = bal["best"]
    lines += term_table(
        [("paper low impedance (constant)", low), ("paper high impedance (constant)", high),
         ("optimised four-phase schedule", best)],
        "Nominal objective on the paper's 5 s case (the spec's plant); J = Σ value/scale, "
        "scales 1000 N, 0.1 rad², 300 J.")
    best_constant = min(low["objective"], high["objective"])
    lines += ["", f"The optimised schedule lowers J by {100 * (1 - best['objective'] / best_constant):.1f} % "
              f"against the better constant impedance ({bal['evaluations']['total']} evaluations, "
              f"{bal['solver']['algorithm']}: {bal['solver']['message']}; "
              f"{bal['timing']['wall_time_s']:.0f} s).", ""]
    rob = summary(results, "optimize_robust")
    rows = [("paper low impedance (constant)", summary(results, "optimize_low_on_ensemble")["best"]),
            ("paper high impedance (constant)", summary(results, "optimize_high_on_ensemble")["best"]),
            ("nominal optimised schedule", summary(results, "optimize_nominal_on_ensemble")["best"]),
            ("robust optimised schedule", rob["best"])]
    level = rob["ensemble"]["cvar_level"]
    lines += term_table(rows, f"Ensemble of {rob['ensemble']['members']} perturbed plants (the paper's 10 % "
                        f"model, campaign seed 2024): J is the CVaR at {level:.0%} of the members' J; the "
                        "terms are member means.")
    nominal_cvar = rows[2][1]["objective"]
    lines += ["", f"The robust schedule's CVaR is {100 * (1 - rob['best']['objective'] / nominal_cvar):.1f} % "
              f"below the nominal schedule's on the same ensemble. Robust run: "
              f"{rob['evaluations']['total']} evaluations × {rob['ensemble']['members']} members in "
              f"{rob['timing']['wall_time_s'] / 60:.1f} min on {rob['timing']['threads']} threads; its J on the "
              f"spec's own plant is {rob['best_on_spec_plant']['objective']:.4f}.", ""]
    par_path = os.path.join(results, "optimize_pareto", "pareto_summary.json")
    if os.path.exists(par_path):
        par = load_json(par_path)
        names = [o["name"] for o in par["objectives"]]
        lines += [f"Pareto front ({par['method']}, {' vs '.join(names)}): {par['front_size']} non-dominated "
                  f"points, hypervolume {par['hypervolume']:.4f} (normalised units, reference "
                  f"{', '.join(f'{r:.3f}' for r in par['reference'])}); knee at evaluation "
                  f"{par['knee_evaluation']}.", ""]
    print("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        usage(__doc__)
    if not os.path.isdir(sys.argv[1]):
        fail(f"{sys.argv[1]}: no such directory")
    guarded(main, sys.argv[1])
