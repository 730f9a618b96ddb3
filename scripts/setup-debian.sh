#!/usr/bin/env bash
# Installs everything tvsim needs on Debian 12 (run as root, or with sudo available).
set -euo pipefail
packages=(
  build-essential cmake pkg-config git python3
  libbullet-dev libbullet-extras-dev libeigen3-dev libtinyxml2-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libboost1.74-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libassimp-dev libosmesa6-dev libpng-dev libplplot-dev plplot-driver-cairo
  libfreetype-dev libfontconfig-dev fonts-dejavu-core
  ffmpeg clang libclang-rt-14-dev
  libmujoco-dev libmujoco-samples liburdfdom-dev dart-doc
  libhdf5-dev hdf5-tools python3-pandas python3-numpy python3-h5py chromium
  pybind11-dev python3-dev python3-pytest python3-matplotlib
  slurm-wlm munge
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
