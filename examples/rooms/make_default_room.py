"""Regenerate the bundled default room: python examples/rooms/make_default_room.py [out.glb]

Writes examples/rooms/default_room.glb (Y up, as glTF requires; load_scene converts it back
to Z up). Object names carry the categories: Bed.001, Sofa.001, Chair.001, ..., Wall.001,
Floor."""
import sys
from pathlib import Path

from core.scene import default_room_path
from core.scene.default_room import build_default_room
from core.scene.saving import save_scene_glb


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else default_room_path()
    path = save_scene_glb(build_default_room(), out)
    print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KB)")


if __name__ == "__main__":
    main()
