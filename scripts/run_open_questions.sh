#!/usr/bin/env bash
# Issue 6's studies, each also runnable alone: the deadzone study (ε and ρ: ultimate bounds,
# chattering, solver cost, attained impedance), the controller comparison under the Monte
# Carlo ensemble with and without the digital realities, and the hip weight-emulation case.
# Results in results/{deadzone_study,controller_comparison,hip_weight_study}/; the README's
# "Findings" section quotes them. Needs a Release build (scripts/build.sh).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/run_deadzone_study.sh"
bash "$root/scripts/run_controller_comparison.sh"
bash "$root/scripts/run_hip_weight_study.sh"
