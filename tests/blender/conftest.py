"""Fixtures of the add-on tests (headless bpy): the extension built with Blender's own build
command, installed into a throw-away Blender user folder, and a small furnished room."""
import importlib
import importlib.util
import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
# Before bpy is imported: Blender reads its user folder (preferences, extensions) only once.
_USER_RESOURCES = tempfile.mkdtemp(prefix="dimos-blender-user-")
os.environ["BLENDER_USER_RESOURCES"] = _USER_RESOURCES

try:
    import bpy  # noqa: E402
except ImportError:  # the core runtime collecting every test folder: these need Blender's bpy
    bpy = None
    collect_ignore_glob = ["test_*.py"]

EXTENSION_ID = "dimos_director"
ADDON_MODULE = f"bl_ext.user_default.{EXTENSION_ID}"


def runtime_python_path() -> Path:
    return REPO_ROOT / ".venv" / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def _load_build_script():
    spec = importlib.util.spec_from_file_location("build_extension", REPO_ROOT / "scripts" / "build_extension.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def extension_zip(tmp_path_factory) -> Path:
    return _load_build_script().build(tmp_path_factory.mktemp("dist"))


@pytest.fixture(scope="session")
def addon(extension_zip):
    """The installed, enabled extension package (bl_ext.user_default.dimos_director)."""
    if ADDON_MODULE not in bpy.context.preferences.addons:
        result = bpy.ops.extensions.package_install_files(filepath=str(extension_zip), repo="user_default",
                                                          enable_on_install=True)
        assert result == {"FINISHED"}
    assert ADDON_MODULE in bpy.context.preferences.addons
    yield importlib.import_module(ADDON_MODULE)


@pytest.fixture(scope="session")
def runtime_python(addon) -> str:
    """The core runtime of this checkout, set in the add-on preferences."""
    python = runtime_python_path()
    if not python.is_file():
        pytest.skip(f"the core runtime is not set up ({python.relative_to(REPO_ROOT)} missing): run scripts/setup.sh")
    bpy.context.preferences.addons[ADDON_MODULE].preferences.runtime_python = str(python)
    return str(python)


def addon_module(name: str):
    return importlib.import_module(f"{ADDON_MODULE}.{name}")


def clear_scene():
    """Empty the scene without reloading the file (which would reset the preferences)."""
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for coll in list(bpy.data.collections):
        bpy.data.collections.remove(coll)
    for datablocks in (bpy.data.meshes, bpy.data.curves, bpy.data.cameras):
        for block in list(datablocks):
            datablocks.remove(block)
    if hasattr(scene, "dimos"):
        scene.dimos.steps.clear()
        scene.dimos.active_step = 0
        scene.dimos.character.placed = None
        scene.dimos.character.start_location = (0, 0, 0)
    scene.cursor.location = (0, 0, 0)
    scene.cursor.rotation_euler = (0, 0, 0)
    return scene


def add_box(name, size, center, collection=None):
    """An axis-aligned box mesh object (closed, 12 triangles) made from data."""
    sx, sy, sz = (s / 2 for s in size)
    cx, cy, cz = center
    verts = [(cx + x * sx, cy + y * sy, cz + z * sz) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    (collection or bpy.context.scene.collection).objects.link(obj)
    return obj


def build_room():
    """A 4 m x 4 m room: floor, four walls, a chair (seat and back), a bed, a table (0.75 m top)."""
    scene = clear_scene()
    objects = {
        "Floor": add_box("Floor", (4.0, 4.0, 0.02), (0, 0, -0.01)),
        "Wall N": add_box("Wall N", (4.0, 0.1, 2.5), (0, 2.05, 1.25)),
        "Wall S": add_box("Wall S", (4.0, 0.1, 2.5), (0, -2.05, 1.25)),
        "Wall E": add_box("Wall E", (0.1, 4.0, 2.5), (2.05, 0, 1.25)),
        "Wall W": add_box("Wall W", (0.1, 4.0, 2.5), (-2.05, 0, 1.25)),
        "Bed": add_box("Bed", (2.0, 0.9, 0.5), (1.0, 1.5, 0.25)),
        "Table": add_box("Table", (1.0, 0.8, 0.75), (0.0, 0.0, 0.375)),
    }
    seat = add_box("Chair", (0.45, 0.45, 0.45), (-1.2, -1.2, 0.225))
    back = bpy.data.meshes.new("back")
    bx = [(-1.425, -1.425, 0.45), (-0.975, -1.425, 0.45), (-0.975, -1.375, 0.45), (-1.425, -1.375, 0.45),
          (-1.425, -1.425, 0.95), (-0.975, -1.425, 0.95), (-0.975, -1.375, 0.95), (-1.425, -1.375, 0.95)]
    # Join the back into the chair mesh so the chair is one object with a seat and a backrest.
    mesh = seat.data
    base = len(mesh.vertices)
    verts = [tuple(v.co) for v in mesh.vertices] + bx
    faces = [tuple(p.vertices) for p in mesh.polygons] + [
        tuple(base + i for i in f) for f in [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (3, 0, 4, 7)]]
    new = bpy.data.meshes.new("Chair")
    new.from_pydata(verts, [], faces)
    new.update()
    seat.data = new
    bpy.data.meshes.remove(back)
    objects["Chair"] = seat
    bpy.context.view_layer.update()
    return scene, objects


@pytest.fixture
def room(addon):
    scene, objects = build_room()
    yield scene, objects
    clear_scene()


def top_down_ray(coord):
    """A view ray straight down through world (x, y): what a top view's click gives."""
    x, y = coord
    return (x, y, 10.0), (0.0, 0.0, -1.0)


def pytest_sessionfinish(session, exitstatus):
    if bpy is not None and ADDON_MODULE in bpy.context.preferences.addons:
        import addon_utils
        addon_utils.disable(ADDON_MODULE, default_set=True)
    shutil.rmtree(_USER_RESOURCES, ignore_errors=True)
