#!/usr/bin/env bash
# Installs every Debian package Arenite's build, tests, plots and CI need.
# Idempotent: checks each package by name and runs `apt-get update` at most once.
set -euo pipefail

packages=(
  make cmake ninja-build g++ clang-14 libclang-rt-14-dev libomp-14-dev clang-format-14
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  gnuplot-nox python3 python3-vtk9 git
  libnlopt-cxx-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
