"""Builds the demo's .blend from a room file: the room's objects, a camera that frames the room
and a sun, so that the headless command can plan and render it.

    .venv-bpy50/bin/python scripts/demo_blend_scene.py ROOM.glb OUT.blend
"""
import math
import sys
from pathlib import Path

import bpy
from mathutils import Vector


def frame_room(scene, objects) -> None:
    """A camera high in one corner looking at the room's centre, wide enough to see it all."""
    corners = [obj.matrix_world @ Vector(c) for obj in objects for c in obj.bound_box]
    lo = Vector([min(c[i] for c in corners) for i in range(3)])
    hi = Vector([max(c[i] for c in corners) for i in range(3)])
    centre = (lo + hi) / 2
    size = max(hi.x - lo.x, hi.y - lo.y)
    camera_data = bpy.data.cameras.new("DemoCamera")
    camera_data.lens = 24
    camera = bpy.data.objects.new("DemoCamera", camera_data)
    scene.collection.objects.link(camera)
    camera.location = centre + Vector((0.0, -0.5 * size, 1.05 * size))
    direction = centre - camera.location
    camera.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera
    sun_data = bpy.data.lights.new("DemoSun", type="SUN")
    sun_data.energy = 3.0
    sun = bpy.data.objects.new("DemoSun", sun_data)
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    scene.collection.objects.link(sun)


def main(argv) -> int:
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    room, out = Path(argv[0]).resolve(), Path(argv[1]).resolve()
    if not room.is_file():
        print(f"demo_blend_scene: room file '{room}' does not exist", file=sys.stderr)
        return 1
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=str(room))
    scene = bpy.context.scene
    meshes = [obj for obj in scene.objects if obj.type == "MESH"]
    if not meshes:
        print(f"demo_blend_scene: '{room}' has no mesh objects", file=sys.stderr)
        return 1
    frame_room(scene, meshes)
    scene.render.resolution_x, scene.render.resolution_y = 1280, 720
    scene.render.fps = 30
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "RANDOM"
    scene.display.shading.show_shadows = True
    out.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(out))
    print(f"demo_blend_scene: wrote {out} ({len(meshes)} objects)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
