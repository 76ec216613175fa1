#!/usr/bin/env bash
# The whole test suite: installs dependencies, builds, and runs every CTest test twice: in the
# Release build (build/), then under AddressSanitizer + UndefinedBehaviorSanitizer in a
# separate build (build-asan/), where any finding fails the run; then builds the libFuzzer
# targets and the CLI with clang (build-fuzz/, scripts/fuzz.sh) and replays every seed and past
# finding through the targets, so the clang build cannot rot unnoticed.
# RPBC_SKIP_SANITIZED=1 skips the second and third passes (a quick local check; CI runs all).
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
# The fuzz build: clang 14 accepts less of C++20 than g++ 12 (a lambda may not capture a
# structured binding, for one), and only this pass compiles rpbc's library and CLI with it.
bash "$root/scripts/install_deps.sh" --fuzz
bash "$root/scripts/fuzz.sh" all replay
