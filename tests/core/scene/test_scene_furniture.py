"""Procedural furniture: real-world sizes, variety, closed meshes, surfaces on the mesh tops,
fronts, determinism."""
import numpy as np
import pytest
import shapely

from core.errors import InputError
from core.scene.furniture import SAMPLERS, make_sofa, sample_furniture

# (category) -> {measure: (low, high)} in metres, from furniture catalogues and standards
RANGES = {
    "chair": {"seat_height": (0.40, 0.50), "height": (0.42, 1.05), "footprint": (0.38, 0.62)},
    "stool": {"seat_height": (0.40, 0.80), "footprint": (0.28, 0.42)},
    "armchair": {"seat_height": (0.36, 0.47), "height": (0.70, 1.05),
                 "footprint": (0.70, 0.96)},
    "sofa": {"seat_height": (0.38, 0.48), "height": (0.70, 0.95), "footprint": (1.35, 2.65)},
    "bed": {"mattress_top": (0.40, 0.65), "width": (0.88, 1.82), "length": (1.88, 2.12)},
    "desk": {"height": (0.70, 0.78), "width": (0.98, 1.62), "depth": (0.53, 0.82)},
    "table": {"height": (0.70, 0.78), "width": (0.58, 1.82)},
}
SURFACE_KIND = {"chair": "seat", "stool": "seat", "armchair": "seat", "sofa": "seat",
                "bed": "mattress", "desk": "table", "table": "table"}


def _pieces(category, n=12, seed=0):
    rng = np.random.default_rng(seed)
    return [sample_furniture(category, rng) for _ in range(n)]


def _top_heights(mesh, points, start=3.0):
    """The z of the first hit of a ray cast straight down at each XY point (NaN: miss)."""
    origins = np.column_stack([points, np.full(len(points), start)])
    directions = np.tile([0.0, 0.0, -1.0], (len(points), 1))
    locations, index_ray, _ = mesh.ray.intersects_location(origins, directions,
                                                           multiple_hits=True)
    tops = np.full(len(points), np.nan)
    for ray in range(len(points)):
        hits = locations[index_ray == ray]
        if len(hits):
            tops[ray] = hits[:, 2].max()
    return tops


def _inner_points(polygon, rng, n=25):
    shape = shapely.Polygon(polygon).buffer(-0.01)
    x0, y0, x1, y1 = shape.bounds
    points = rng.uniform([x0, y0], [x1, y1], size=(400, 2))
    inside = points[shapely.contains_xy(shape, points[:, 0], points[:, 1])]
    return inside[:n]


@pytest.mark.parametrize("category", sorted(SAMPLERS))
def test_dimensions_are_real_world(category):
    for piece in _pieces(category, n=40):
        assert piece.category == category
        dims = dict(piece.dimensions)
        extent = piece.mesh.extents
        dims["height"] = dims.get("height", extent[2])
        dims["footprint"] = max(extent[0], extent[1]) if category != "sofa" else extent[0]
        for measure, (low, high) in RANGES[category].items():
            assert low <= dims[measure] <= high, (category, piece.variant, measure, dims)
        assert piece.mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)  # stands on the floor
        assert abs(piece.mesh.bounds[:, :2].mean(axis=0)).max() < 0.5  # roughly centred


@pytest.mark.parametrize("category", sorted(SAMPLERS))
def test_meshes_are_closed_and_outward(category):
    for piece in _pieces(category, n=8, seed=1):
        assert piece.mesh.is_watertight, (category, piece.variant)
        assert piece.mesh.volume > 0  # outward normals
        assert piece.footprint.geom_type == "Polygon" and piece.footprint.is_valid


@pytest.mark.parametrize("category", sorted(SAMPLERS))
def test_surfaces_lie_on_the_mesh_top(category):
    rng = np.random.default_rng(7)
    for piece in _pieces(category, n=6, seed=2):
        moved = piece.placed(float(rng.uniform(0, 2 * np.pi)), rng.uniform(-3, 3, size=2))
        for item in (piece, moved):
            surfaces = item.surfaces
            assert surfaces and all(s.kind == SURFACE_KIND[category] for s in surfaces)
            for surface in surfaces:
                points = _inner_points(surface.polygon, rng)
                assert len(points) >= 10
                tops = _top_heights(item.mesh, points)
                # nothing above the surface, and the mesh top is at its height
                np.testing.assert_allclose(tops, surface.height, atol=1e-6,
                                           err_msg=f"{category} {item.variant}")
                assert np.linalg.norm(surface.front) == pytest.approx(1.0)
                assert shapely.Polygon(surface.polygon).within(item.footprint.buffer(1e-6))


def test_fronts_point_away_from_the_backrest():
    for category in ("chair", "armchair", "sofa"):
        for piece in _pieces(category, n=10, seed=3):
            moved = piece.placed(1.0, (0.5, -0.5))
            v = moved.mesh.vertices
            seat = moved.surfaces[0]
            high = v[v[:, 2] > seat.height + 0.15]
            if len(high) == 0:
                continue  # a chair without backrest or arms
            centre = np.asarray(shapely.Polygon(seat.polygon).centroid.coords[0])
            # what rises above the seat is on average behind its centre, not in front
            assert np.dot(high[:, :2].mean(axis=0) - centre, moved.front) < 0.0


def test_bed_front_is_the_foot_end():
    for piece in _pieces("bed", n=10, seed=4):
        v = piece.mesh.vertices
        if piece.dimensions["height"] > piece.dimensions["mattress_top"] + 0.1:  # headboard
            head = v[v[:, 2] > piece.dimensions["mattress_top"] + 0.05]
            assert np.dot(head[:, :2].mean(axis=0), piece.front) < 0


def test_variety():
    seen = {c: {p.variant for p in _pieces(c, n=60, seed=5)} for c in SAMPLERS}
    words = {c: " | ".join(sorted(v)) for c, v in seen.items()}
    for category, needed in {
        "chair": ["no backrest", "backrest", "arms", "legs", "solid"],
        "stool": ["round", "square", "legs", "solid"],
        "armchair": ["legs", "solid"],
        "sofa": ["two-seat", "three-seat", "L-shaped"],
        "bed": ["single", "double", "no headboard", "headboard", "legs", "solid"],
        "desk": ["legs", "solid"],
        "table": ["round", "rectangular", "legs", "solid"],
    }.items():
        for word in needed:
            assert word in words[category], (category, word, words[category])


def test_l_shaped_sofa_has_an_l_footprint():
    sofa = make_sofa(width=2.4, depth=0.9, chaise_depth=1.6, chaise_side="left")
    hull = sofa.footprint.convex_hull
    assert sofa.footprint.area < 0.9 * hull.area  # not a rectangle
    assert len(sofa.surfaces) == 2


def test_deterministic_from_the_generator():
    for category in SAMPLERS:
        a = sample_furniture(category, np.random.default_rng(11))
        b = sample_furniture(category, np.random.default_rng(11))
        assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
        assert np.array_equal(a.mesh.faces, b.mesh.faces)


def test_unknown_category():
    with pytest.raises(InputError, match="unknown furniture category 'lamp'"):
        sample_furniture("lamp", np.random.default_rng(0))
