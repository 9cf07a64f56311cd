"""The headless command with the bpy module (no Blender binary), from a checkout:

    .venv-bpy50/bin/python scripts/dimos_headless.py ROOM.blend run DIRECTIONS.json --out baked.blend [...]

Opens ROOM.blend, loads the add-on from this checkout and runs the same command as
`blender -b ROOM.blend -c dimos_director run ...` (blender_addon/commands.py). Exit code 0 on
success, 1 with one line on stderr on failure, 2 for bad arguments."""
import importlib.util
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "dimos_director"  # the extension's id: the add-on's modules use relative imports


def load_addon():
    spec = importlib.util.spec_from_file_location(PACKAGE, REPO_ROOT / "__init__.py",
                                                  submodule_search_locations=[str(REPO_ROOT)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[PACKAGE] = module
    spec.loader.exec_module(module)
    return module


def main(argv) -> int:
    if len(argv) < 1 or argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if argv else 2
    blend = Path(argv[0])
    if not blend.is_file():
        print(f"dimos_director: '{blend}' does not exist", file=sys.stderr)
        return 1
    import bpy
    try:
        bpy.ops.wm.open_mainfile(filepath=str(blend.resolve()))
    except RuntimeError as exc:
        print(f"dimos_director: cannot open '{blend}': {exc}", file=sys.stderr)
        return 1
    addon = load_addon()
    addon.register()
    try:
        from dimos_director.blender_addon import commands
        return commands.main(argv[1:])
    finally:
        addon.unregister()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
