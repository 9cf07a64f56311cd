"""Build the Blender extension zip with Blender's own `extension build` logic.

With a Blender binary this is `blender --command extension build --source-dir . --output-dir dist`.
The bpy module has no binary, so this runs the same command-line module (bl_pkg's
blender_ext.py, shipped inside the bpy package) with this Python (a bpy environment).

    .venv-bpy50/bin/python scripts/build_extension.py [OUTPUT_DIR]      (default: dist/)
"""
import importlib.util
import subprocess
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent


def blender_ext_cli() -> Path:
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("build_extension: the bpy module is not installed in this Python "
                         "(use .venv-bpy50/bin/python or .venv-bpy42/bin/python)")
    for location in spec.submodule_search_locations:
        found = sorted(Path(location).glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
        if found:
            return found[-1]
    raise SystemExit("build_extension: bl_pkg/cli/blender_ext.py not found inside the bpy package")


def build(output_dir: Path, source_dir: Path = REPO_ROOT) -> Path:
    """Build the zip into output_dir; returns its path. Raises RuntimeError with Blender's message."""
    output_dir = Path(output_dir).resolve()
    output_dir.mkdir(parents=True, exist_ok=True)
    before = set(output_dir.glob("*.zip"))
    done = subprocess.run([sys.executable, str(blender_ext_cli()), "build", "--source-dir", str(source_dir),
                           "--output-dir", str(output_dir)], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"extension build failed:\n{done.stdout}{done.stderr}")
    line = next((l for l in done.stdout.splitlines() if l.startswith("created:")), None)
    if line is None:
        made = sorted(set(output_dir.glob("*.zip")) - before) or sorted(output_dir.glob("*.zip"))
        return made[-1]
    return Path(line.split('"')[1])


if __name__ == "__main__":
    print(build(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO_ROOT / "dist"))
