#!/usr/bin/env bash
# The whole test suite: installs dependencies, builds, and runs every CTest test twice: in the
# Release build (build/), then under AddressSanitizer + UndefinedBehaviorSanitizer in a
# separate build (build-asan/), where any finding fails the run.
# RPBC_SKIP_SANITIZED=1 skips the second pass (a quick local check; CI runs both).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/build.sh"
build="${RPBC_BUILD_DIR:-$root/build}"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
if [ "${RPBC_SKIP_SANITIZED:-0}" = 1 ]; then
  exit 0
fi
asan="${RPBC_ASAN_BUILD_DIR:-$root/build-asan}"
cmake -S "$root" -B "$asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRPBC_SANITIZE=ON >/dev/null
cmake --build "$asan" -j"$(nproc)"
# Every report is fatal: ASan aborts, UBSan is built with -fno-sanitize-recover, leaks count.
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$asan" --output-on-failure -j"$(nproc)"
