#!/usr/bin/env bash
# The paper's study end to end (Mohammadi & Richter, Section IV): builds rpbc, simulates the
# low- and high-impedance cases, writes their reports into results/<case>/ and renders the
# paper's figures as PNG next to them; then runs the Monte Carlo campaign of each case over
# the paper's 10 % uncertainty (experiments/campaign_*.json, 1,000 plants each;
# RPBC_STUDY_SAMPLES overrides) into results/campaign_<case>/ with its figures; then the
# scheduling study of the paper's Section V proposal (scripts/run_optimize_study.sh:
# rpbc optimize, nominal, robust and Pareto) into results/optimize_*/; then the studies of the
# paper's open questions and the controller comparison (scripts/run_open_questions.sh).
# RPBC_SKIP_BUILD=1 uses the build in RPBC_BUILD_DIR as it is (CTest's smoke run of this job,
# tests/main_job_smoke.sh, passes the scripts' budget knobs too).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
[ "${RPBC_SKIP_BUILD:-0}" = 1 ] || bash "$root/scripts/build.sh"
build="${RPBC_BUILD_DIR:-$root/build}"
out="${RPBC_RESULTS_DIR:-$root/results}"
for case in paper_low_impedance paper_high_impedance; do
  "$build/rpbc" simulate "$root/experiments/$case.json" --out "$out/$case" --force \
    --junit "$out/$case/junit.xml"
  /usr/bin/python3 "$root/scripts/plot_paper_figures.py" "$out/$case"
done
/usr/bin/python3 "$root/scripts/compare_with_paper.py" "$out/paper_low_impedance" "$out/paper_high_impedance" \
  | tee "$out/comparison.md"
for setting in low high; do
  campaign="campaign_${setting}_impedance"
  samples=()
  [ -n "${RPBC_STUDY_SAMPLES:-}" ] && samples=(--samples "$RPBC_STUDY_SAMPLES")
  # Exit 3 (a failed sample or check) is a result to look at, not a broken study.
  "$build/rpbc" montecarlo "$root/experiments/$campaign.json" "${samples[@]}" \
    --out "$out/$campaign" --force --junit "$out/$campaign/junit.xml" || [ $? -eq 3 ]
  /usr/bin/python3 "$root/scripts/plot_campaign.py" "$out/$campaign"
done
RPBC_BUILD_DIR="$build" RPBC_RESULTS_DIR="$out" bash "$root/scripts/run_optimize_study.sh"
RPBC_BUILD_DIR="$build" RPBC_RESULTS_DIR="$out" bash "$root/scripts/run_open_questions.sh"
