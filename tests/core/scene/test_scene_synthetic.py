"""Synthetic rooms (seed A.1): determinism, no overlaps, gaps to the walls, a cap on large
pieces, and a connected walkable floor."""
import numpy as np
import pytest
import shapely

from core.errors import InputError
from core.scene.free_space import free_space_map
from core.scene.synthetic import generate_room

SEEDS = range(0, 40, 3)


def _footprint(obj):
    """The object's XY shadow computed from its mesh, independent of the generator."""
    tri = obj.mesh.vertices[obj.mesh.faces][:, :, :2]
    polys = shapely.polygons(np.concatenate([tri, tri[:, :1]], axis=1))
    return shapely.union_all(polys[shapely.area(polys) > 1e-10])


def test_same_seed_same_room_bit_for_bit():
    a, b = generate_room(12), generate_room(12)
    assert [o.name for o in a.objects] == [o.name for o in b.objects]
    for oa, ob in zip(a.objects, b.objects):
        assert oa.mesh.vertices.tobytes() == ob.mesh.vertices.tobytes()
        assert oa.mesh.faces.tobytes() == ob.mesh.faces.tobytes()
        for sa, sb in zip(oa.surfaces, ob.surfaces):
            assert sa.polygon.tobytes() == sb.polygon.tobytes() and sa.height == sb.height
    assert a.floor.vertices.tobytes() == b.floor.vertices.tobytes()
    c = generate_room(13)
    assert a.metadata["size"] != c.metadata["size"]


@pytest.mark.parametrize("seed", SEEDS)
def test_room_layout_rules(seed):
    scene = generate_room(seed, max_objects=8)
    furniture = [o for o in scene.objects if o.category != "wall"]
    walls = [o for o in scene.objects if o.category == "wall"]
    assert len(walls) == 4 and 1 <= len(furniture) <= 8
    assert sum(o.category in ("bed", "sofa") for o in furniture) <= 2
    assert len({o.name for o in scene.objects}) == len(scene.objects)
    assert scene.metadata["initial_size"][0] >= 2.0 and scene.metadata["initial_size"][1] <= 7.0
    lo, hi = scene.floor.bounds
    assert abs(lo[2]) < 1e-12 and abs(hi[2]) < 1e-12  # floor at z = 0
    room = shapely.box(lo[0], lo[1], hi[0], hi[1])
    shapes = [_footprint(o) for o in furniture]
    for i, shape in enumerate(shapes):
        assert shape.within(room)
        # every piece keeps the walkable gap to the walls
        assert room.exterior.distance(shape) >= 0.6 - 1e-9, furniture[i].name
        for j in range(i):
            assert shape.distance(shapes[j]) >= 0.6 - 1e-9, (furniture[i].name,
                                                             furniture[j].name)
        assert furniture[i].mesh.bounds[0, 2] >= -1e-9
    for obj in furniture:
        assert obj.surfaces and obj.front is not None


@pytest.mark.parametrize("seed", SEEDS)
def test_walkable_floor_is_connected(seed):
    scene = generate_room(seed)
    space = free_space_map(scene, agent_radius=0.2, cell=0.05)
    assert space.components == 1
    # and it is most of the room, not a thin ring
    assert space.free.mean() > 0.3


def test_cap_on_large_objects():
    weights = {"bed": 1.0, "sofa": 1.0, "chair": 0.01}
    for seed in range(5):
        scene = generate_room(seed, size=(7.0, 7.0), max_objects=8, min_objects=8,
                              max_large=1, categories=weights)
        large = [o for o in scene.objects if o.category in ("bed", "sofa")]
        assert len(large) == 1


def test_given_size_and_gaps():
    scene = generate_room(3, size=(4.0, 3.0), max_objects=0, min_objects=0)
    assert scene.metadata["size"] == [4.0, 3.0]
    assert [o.category for o in scene.objects] == ["wall"] * 4
    wide = generate_room(3, wall_gap=1.2, object_gap=1.0)
    assert wide.metadata["wall_gap"] == 1.2


@pytest.mark.parametrize("kwargs, message", [
    ({"seed": -1}, "seed must be"), ({"seed": 1.5}, "seed must be"),
    ({"seed": 0, "size": (0.5, 3)}, "size must be"),
    ({"seed": 0, "min_objects": 5, "max_objects": 2}, "min_objects"),
    ({"seed": 0, "categories": {"lamp": 1.0}}, "categories"),
    ({"seed": 0, "wall_gap": -1}, "gaps"),
])
def test_bad_arguments(kwargs, message):
    with pytest.raises(InputError, match=message):
        generate_room(**kwargs)
