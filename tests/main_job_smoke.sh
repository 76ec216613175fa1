#!/usr/bin/env bash
# The README's main job (scripts/run_paper_study.sh) end to end on small budgets, against an
# existing Release build: every study script runs with the command lines the study uses, and
# every report and figure the README points to is written. A change to the CLI or to a report
# that breaks a study fails here rather than in the next full study run.
# Usage: tests/main_job_smoke.sh BUILD_DIR RESULTS_DIR
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$1"
out="$2"
rm -rf "$out"
# Budgets: 16 plants per campaign (the sensitivity table and its figure need 14), a few
# optimizer evaluations, 1 plant per comparison point, two rates, and the switching law's
# chattering runs cut to 50 ms.
RPBC_SKIP_BUILD=1 RPBC_BUILD_DIR="$build" RPBC_RESULTS_DIR="$out" \
  RPBC_STUDY_SAMPLES=16 RPBC_OPT_EVALS=4 RPBC_ROBUST_EVALS=2 RPBC_PARETO_EVALS=4 \
  RPBC_COMPARISON_SAMPLES=1 RPBC_COMPARISON_EVALS=4 RPBC_COMPARISON_RATES=1000,20000 \
  RPBC_SWITCHING_DURATION_S=0.05 bash "$root/scripts/run_paper_study.sh" >"$out.log" 2>&1 || {
  tail -40 "$out.log"
  echo "main job failed (log: $out.log)" >&2
  exit 1
}
missing=0
for f in comparison.md optimize_study.md \
  paper_{low,high}_impedance/{summary.json,manifest.json,timeseries.csv,junit.xml} \
  paper_{low,high}_impedance/fig_{joints,square_errors,contact_forces}.png \
  campaign_{low,high}_impedance/{samples.csv,summary.json,sensitivity.csv,manifest.json,junit.xml} \
  campaign_{low,high}_impedance/fig_{contact_forces,tracking_errors,sensitivity}.png \
  optimize_{balanced,robust,pareto}/{summary.json,best.json,convergence.png} \
  optimize_pareto/{pareto.csv,pareto.png} optimize_balanced/best_run/summary.json \
  optimize_{baseline_low,baseline_high,nominal_on_ensemble,low_on_ensemble,high_on_ensemble}/summary.json \
  deadzone_study/{deadzone_study.md,epsilon_study.png,attained_impedance.png} \
  controller_comparison/{comparison.md,comparison_compact.md} \
  hip_weight_study/{hip_weight.md,hip_weight.png}; do
  if [ ! -s "$out/$f" ]; then
    echo "missing or empty: $out/$f" >&2
    missing=1
  fi
done
# The paper's table has a row per joint; the comparison table a row per controller and scenario.
[ "$(grep -c '^| .* peak square error |' "$out/comparison.md")" -eq 4 ] || {
  echo "comparison.md lacks a joint's row" >&2
  missing=1
}
[ "$(grep -c '| robust passivity (paper) |' "$out/controller_comparison/comparison.md")" -ge 4 ] || {
  echo "the controller comparison table has too few rows" >&2
  missing=1
}
# Every Markdown table renders: each row has as many cells as its header (an unescaped '|' in a
# cell once split the controller comparison's header).
for md in "$out"/*.md "$out"/*/*.md; do
  if ! /usr/bin/python3 - "$md" <<'PY'; then
import re, sys
cells = lambda line: len(re.split(r"(?<!\\)\|", line.strip())) - 2
width = None
for n, line in enumerate(open(sys.argv[1], encoding="utf-8"), 1):
    if not line.startswith("|"):
        width = None
        continue
    if width is None:
        width = cells(line)
    elif cells(line) != width:
        sys.exit(f"{sys.argv[1]}:{n}: {cells(line)} cells in a table of {width}")
PY
    missing=1
  fi
done
exit "$missing"
