#!/usr/bin/env bash
# Sets up the environments and runs the main job on the bundled default room.
# Results go to demo_output/ (or the folder given as the first argument):
#   plan.json, topdown.png            the core's plan of the directions and its top-down picture
#   default_room.blend                the room as a Blender scene (camera and sun added)
#   default_room_planned.blend        the same after the add-on's headless command planned it
#   preview.png                       a Workbench render of the planned scene
# Motion is not generated yet (the locomotion and interaction policies are not trained), so
# the headless command runs with --plan-only.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out=${1:-demo_output}
room=examples/rooms/default_room.glb
directions=examples/directions/default_room.json
.venv/bin/python -m core.demo --directions "$directions" --out "$out"
.venv-bpy50/bin/python scripts/demo_blend_scene.py "$room" "$out/default_room.blend"
.venv-bpy50/bin/python scripts/dimos_headless.py "$out/default_room.blend" run "$directions" --plan-only \
  --out "$out/default_room_planned.blend" --render PNG --render-out "$out/preview.png"
echo "demo: results in $out/"
