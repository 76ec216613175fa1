#!/usr/bin/env bash
# Installs rpbc's build and run dependencies from Debian 12 packages. Idempotent: packages
# already present are not reinstalled, and nothing is fetched when all are there.
# --fuzz adds clang and its libFuzzer/sanitizer runtime, for scripts/fuzz.sh.
set -euo pipefail
packages=(build-essential cmake git pkg-config libeigen3-dev libnlopt-cxx-dev libnlopt-dev
  libsundials-dev libcli11-dev nlohmann-json3-dev catch2 libvalijson-dev libssl-dev
  python3-matplotlib python3-numpy)
case "${1:-}" in
  "") ;;
  --fuzz) packages+=(clang libclang-rt-14-dev) ;;
  *) echo "usage: install_deps.sh [--fuzz]" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
