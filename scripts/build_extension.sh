#!/usr/bin/env bash
# Builds the Blender extension zip (dist/dimos_director-VERSION.zip) with Blender's own
# `extension build` logic; see scripts/build_extension.py. Usage: scripts/build_extension.sh [OUTPUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
python=${BPY_PYTHON:-}
for venv in .venv-bpy50 .venv-bpy42; do
  if [ -z "$python" ] && [ -x "$venv/bin/python" ]; then python=$venv/bin/python; fi
done
if [ -z "$python" ]; then
  echo "build_extension.sh: no bpy environment found (run scripts/setup.sh, or set BPY_PYTHON)" >&2
  exit 1
fi
exec "$python" scripts/build_extension.py "$@"
