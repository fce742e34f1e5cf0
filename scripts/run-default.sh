#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on its embedded default (README command 1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/crushprobe run "$@"
