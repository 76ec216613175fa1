#!/usr/bin/env bash
# The scheduling study (paper Section V's proposal, issue: rpbc optimize): a four-phase knee and
# ankle schedule optimised for a balanced objective on the paper's 5 s case, the paper's two
# constant impedances scored on the same objective, a robust schedule over a 16-member
# ensemble (CVaR, started from the nominal optimum) with the nominal schedule and the constants scored on that ensemble, and a
# force-versus-tracking Pareto front. Results go to results/optimize_*/, figures next to them,
# and the tables to results/optimize_study.md. Needs a Release build (scripts/build.sh).
# RPBC_OPT_EVALS, RPBC_ROBUST_EVALS and RPBC_PARETO_EVALS override the budgets (for a quick look).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${RPBC_BUILD_DIR:-$root/build}"
out="${RPBC_RESULTS_DIR:-$root/results}"
rpbc="$build/rpbc"
nominal_budget=()
robust_budget=()
pareto_budget=()
[ -n "${RPBC_OPT_EVALS:-}" ] && nominal_budget=(--max-evaluations "$RPBC_OPT_EVALS")
[ -n "${RPBC_ROBUST_EVALS:-}" ] && robust_budget=(--max-evaluations "$RPBC_ROBUST_EVALS")
# (per point of the front, and for its anchors)
[ -n "${RPBC_PARETO_EVALS:-}" ] &&
  pareto_budget=(--max-evaluations "$RPBC_PARETO_EVALS" --set "/optimize/pareto/max_evaluations=$RPBC_PARETO_EVALS")
high='/controller/impedance={"knee": {"I": 0.9, "b": 500, "k": 3000}, "ankle": {"I": 0.9, "b": 250, "k": 2000}}'
schedule_of() { /usr/bin/python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["controller"]["schedule"]))' "$1"; }
# Exit 3 means the best point violates a constraint: a result to report, not a broken study.
ok() { "$@" || [ $? -eq 3 ]; }

# Nominal: the spec's plant (the paper's 10 % perturbation, seed 1).
ok "$rpbc" optimize "$root/experiments/optimize_balanced.json" "${nominal_budget[@]}" --quiet --force \
  --out "$out/optimize_balanced"
ok "$rpbc" optimize "$root/experiments/optimize_balanced.json" --evaluate --quiet --force \
  --out "$out/optimize_baseline_low"
ok "$rpbc" optimize "$root/experiments/optimize_balanced.json" --evaluate --quiet --force \
  --set "$high" --out "$out/optimize_baseline_high"
# best.json reproduces the reported objective.
"$rpbc" simulate "$out/optimize_balanced/best.json" --quiet --force --out "$out/optimize_balanced/best_run"

# Robust: CVaR over the ensemble, started from the nominal optimum (so it robustifies that
# schedule), and every other schedule scored on the same ensemble.
ok "$rpbc" optimize "$root/experiments/optimize_robust.json" "${robust_budget[@]}" --quiet --force \
  --set "/controller/schedule=$(schedule_of "$out/optimize_balanced/best.json")" \
  --out "$out/optimize_robust"
ok "$rpbc" optimize "$root/experiments/optimize_robust.json" --evaluate --quiet --force \
  --set "/controller/schedule=$(schedule_of "$out/optimize_balanced/best.json")" \
  --out "$out/optimize_nominal_on_ensemble"
ok "$rpbc" optimize "$root/experiments/optimize_robust.json" --evaluate --quiet --force \
  --out "$out/optimize_low_on_ensemble"
ok "$rpbc" optimize "$root/experiments/optimize_robust.json" --evaluate --quiet --force \
  --set "$high" --out "$out/optimize_high_on_ensemble"

# Force versus tracking.
ok "$rpbc" optimize "$root/experiments/optimize_pareto.json" --pareto "${pareto_budget[@]}" --quiet --force \
  --out "$out/optimize_pareto"

for d in optimize_balanced optimize_robust optimize_pareto; do
  /usr/bin/python3 "$root/scripts/plot_optimize.py" "$out/$d"
done
/usr/bin/python3 "$root/scripts/optimize_tables.py" "$out" | tee "$out/optimize_study.md"
