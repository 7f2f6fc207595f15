#!/usr/bin/env bash
# Installs what pararom needs from Debian 12 packages (only what is missing; safe to re-run) and
# builds the program in Release under build/release. Usage: bash scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build ccache git pkg-config
  libeigen3-dev libceres-dev libsundials-dev libhdf5-dev hdf5-tools
  catch2 libgmsh-dev libtomlplusplus-dev libcli11-dev libfmt-dev libopenmpi-dev openmpi-bin
  gnuplot-nox python3-h5py
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build/release
echo "setup: built build/release/app/pararom"
