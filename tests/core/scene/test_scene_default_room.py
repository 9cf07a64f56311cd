"""The bundled default room: loads with its names and categories, is small, has room to
walk around the furniture, and the furniture to sit and lie on; the script regenerates it."""
import subprocess
import sys

import numpy as np
import shapely

from core.scene import default_room_path
from core.scene.default_room import build_default_room
from core.scene.free_space import free_space_map
from core.scene.loading import load_scene

EXPECTED = {"Bed.001": "bed", "Sofa.001": "sofa", "Table.001": "table", "Desk.001": "desk",
            "Chair.001": "chair", "Chair.002": "chair", "Armchair.001": "armchair",
            "Wall.001": "wall", "Wall.002": "wall", "Wall.003": "wall", "Wall.004": "wall",
            "Floor": "floor"}


def test_default_room_loads_with_names_and_categories():
    path = default_room_path()
    assert path.is_file() and path.stat().st_size < 300_000
    scene = load_scene(path)
    assert {o.name: o.category for o in scene.objects} == EXPECTED
    lo, hi = scene.floor.bounds
    np.testing.assert_allclose(hi[:2] - lo[:2], [7.0, 5.0], atol=1e-5)
    assert abs(lo[2]) < 1e-6 and abs(hi[2]) < 1e-6
    # the file matches the layout it was made from
    built = {o.name: o for o in build_default_room().objects}
    for obj in scene.objects:
        if obj.name in built:
            np.testing.assert_allclose(obj.mesh.bounds, built[obj.name].mesh.bounds, atol=1e-5)


def test_default_room_is_walkable_around_everything():
    scene = load_scene(default_room_path())
    space = free_space_map(scene, agent_radius=0.2, cell=0.05)
    assert space.components == 1
    built = build_default_room()
    free = shapely.MultiPoint(np.argwhere(space.free)[:, ::-1] * space.cell + space.origin)
    for obj in built.objects:
        if obj.category == "wall":
            continue
        # free floor within 0.5 m of every piece, on its front side for seats and beds
        near = obj.mesh.convex_hull.bounds
        shadow = shapely.box(near[0][0], near[0][1], near[1][0], near[1][1]).buffer(0.5)
        assert shadow.intersects(free), obj.name
        if obj.name == "Chair.002":
            continue  # the desk chair faces its desk, as desk chairs do
        for surface in obj.surfaces:
            if surface.kind in ("seat", "mattress"):
                centre = np.asarray(shapely.Polygon(surface.polygon).centroid.coords[0])
                extent = shapely.Polygon(surface.polygon).length / 4
                ahead = shapely.Point(centre + surface.front * (extent + 0.6)).buffer(0.15)
                assert ahead.intersects(free), (obj.name, "nothing free in front")


def test_script_regenerates_the_same_room(tmp_path):
    out = tmp_path / "room.glb"
    script = default_room_path().parent / "make_default_room.py"
    subprocess.run([sys.executable, str(script), str(out)], check=True, timeout=120)
    fresh, bundled = load_scene(out), load_scene(default_room_path())
    assert [o.name for o in fresh.objects] == [o.name for o in bundled.objects]
    for a, b in zip(fresh.objects, bundled.objects):
        np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
