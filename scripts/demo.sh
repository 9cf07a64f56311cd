#!/usr/bin/env bash
# Sets up the environments and runs the main job on the bundled default room.
# Results go to demo_output/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out=${1:-demo_output}
.venv/bin/python -m core.demo --out "$out"
