#!/usr/bin/env bash
# Installs what regolith needs to build, test, benchmark and plot on Debian 12 (apt-get).
# Idempotent: prints nothing and touches nothing when every package is already there.
set -euo pipefail

packages=(
  g++ cmake make git            # toolchain (CMake >= 3.25 for workflow presets)
  libeigen3-dev libboost-dev    # library dependencies (Eigen 3.4, Boost headers 1.74)
  doctest-dev libbenchmark-dev  # tests and benchmarks
  gnuplot-nox                   # PNG plots written by the examples
  libcli11-dev                  # examples' command lines (CLI11, header-only; the library never includes it)
  python3-vtk9                  # VTK's own reader checks the VTK files the library writes (ctest vtk_readback)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "install-deps: run as root or install sudo; missing: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
