"""Surfaces estimated from geometry (for loaded files) against the generator's own."""
import numpy as np
import pytest
import shapely

from core.scene import default_room_path
from core.scene.default_room import build_default_room
from core.scene.furniture import SAMPLERS, sample_furniture
from core.scene.loading import load_scene
from core.scene.surfaces import estimate_surfaces


def _area(surfaces):
    return sum(shapely.Polygon(s.polygon).area for s in surfaces)


@pytest.mark.parametrize("category", sorted(SAMPLERS))
def test_estimate_matches_generated_surfaces(category):
    rng = np.random.default_rng(21)
    for _ in range(10):
        piece = sample_furniture(category, rng).placed(float(rng.uniform(0, 2 * np.pi)),
                                                        rng.uniform(-2, 2, size=2))
        found, front = estimate_surfaces(piece.mesh, category, toward=np.zeros(2))
        assert len(found) == 1, piece.variant
        assert found[0].kind == piece.surfaces[0].kind
        assert found[0].height == pytest.approx(piece.surfaces[0].height, abs=1e-6)
        # within 5%: arms that stop short of the seat front leave a strip the generator omits
        assert _area(found) == pytest.approx(_area(piece.surfaces), rel=0.05), piece.variant
        # the estimated outline lies on the mesh top: nothing above it
        top = shapely.Polygon(found[0].polygon).buffer(-0.005)
        for surface in piece.surfaces:
            assert top.intersects(shapely.Polygon(surface.polygon))
        # with something standing behind the surface (backrest, headboard) the front is known
        backed = category in ("armchair", "sofa") or \
            (category == "chair" and "no backrest" not in piece.variant) or \
            (category == "bed" and "no headboard" not in piece.variant)
        if backed:
            assert float(front @ piece.front) > 0.99, piece.variant


def test_no_surfaces_for_walls_and_unknown_things():
    piece = sample_furniture("table", np.random.default_rng(0))
    assert estimate_surfaces(piece.mesh, "wall") == ([], None)
    assert estimate_surfaces(piece.mesh, "other") == ([], None)


def test_loaded_default_room_has_the_surfaces_it_was_built_with():
    loaded = load_scene(default_room_path())
    for built in build_default_room().objects:
        if not built.surfaces:
            continue
        obj = loaded.object(built.name)
        assert len(obj.surfaces) == 1, obj.name
        got, want = obj.surfaces[0], built.surfaces[0]
        assert got.kind == want.kind and got.height == pytest.approx(want.height, abs=1e-5)
        assert _area(obj.surfaces) == pytest.approx(_area(built.surfaces), rel=0.05)
        if obj.category != "table":  # a round table has no front of its own
            assert float(obj.front @ built.front) > 0.99, obj.name
        if got.kind in ("seat", "mattress"):
            assert float(got.front @ want.front) > 0.99, obj.name
