#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default test suite (README command 2; .ci/run calls it).
# Labels: unit, integration, lammps (cheap LAMMPS comparisons) run by default; long ones with: ctest -L long
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# ctest -j runs several test processes at once: idle OpenMP threads must sleep, not spin, or they starve each other.
export OMP_WAIT_POLICY=PASSIVE
ctest --test-dir build -LE long --output-on-failure -j"$(nproc)" --timeout 900
