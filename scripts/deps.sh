#!/usr/bin/env bash
# Installs every Debian package obspace needs, and nothing when all are present.
# Usage: scripts/deps.sh      (root, Debian 12)
set -euo pipefail

PACKAGES=(
  g++ cmake make pkg-config ninja-build
  libeigen3-dev libfftw3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libboost-program-options-dev
  libfcl-dev libccd-dev libbox2d-dev
  libtorch-dev libopenblas0-openmp
  libcairo2-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  ompl-demos python3-matplotlib
  pybind11-dev python3-dev python3-numpy python3-pytest
  clang-14 libclang-rt-14-dev libfuzzer-14-dev time
  libopenmpi-dev openmpi-bin
  chromium chromium-driver python3-selenium python3-pil
)

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "deps: all ${#PACKAGES[@]} packages present" >&2
  exit 0
fi

echo "deps: installing ${#missing[@]} missing packages: ${missing[*]}" >&2
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "deps: done" >&2
