#!/usr/bin/env bash
# Installs the Debian 12 packages crushprobe needs, only those missing (run as root; uses sudo otherwise).
set -euo pipefail
pkgs=(build-essential cmake pkg-config git ca-certificates
      libeigen3-dev libhdf5-dev hdf5-tools zlib1g-dev libgsl-dev libgtest-dev libgmock-dev libbenchmark-dev
      libtomlplusplus-dev libcli11-dev libfmt-dev libspdlog-dev libopenmpi-dev openmpi-bin
      lammps liblammps-dev python3-matplotlib python3-h5py python3-numpy python3-scipy python3-meshio python3-pandas)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && { echo "install-deps: all ${#pkgs[@]} packages present"; exit 0; }
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
