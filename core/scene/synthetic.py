"""Random furnished rooms for training, after the DIMOS appendix (A.1):

1. the room starts as a rectangle with edges of 2-7 m;
2. furniture is drawn from chairs (with stools and armchairs), beds, sofas, desks and tables,
   with a cap on the large pieces (beds, sofas) so people can still move;
3. each piece gets a random rotation and position, rejected while it comes closer than
   `object_gap` to a piece already placed;
4. the boundary is expanded so every piece keeps `wall_gap` to the walls.

Why the gaps guarantee a connected floor: footprints are simply connected and pairwise at
least `object_gap` apart, and at least `wall_gap` from the walls; with both gaps above the
agent's diameter, the grown footprints stay disjoint and off the walls, and a rectangle minus
disjoint simply connected islands is connected.

The same seed gives the same room, bit for bit: every random draw comes, in a fixed order,
from one numpy Generator.
"""
from __future__ import annotations

import numpy as np
import trimesh

from core.errors import InputError
from core.scene.furniture import LARGE_CATEGORIES, Furniture, sample_furniture
from core.scene.model import Scene, SceneObject

# How often each category is drawn (chairs, stools and armchairs together are "chairs").
CATEGORY_WEIGHTS = {"chair": 0.28, "stool": 0.07, "armchair": 0.10, "sofa": 0.14,
                    "bed": 0.12, "desk": 0.12, "table": 0.17}
EDGE_RANGE = (2.0, 7.0)      # initial room edges, metres (seed A.1)
WALL_HEIGHT = 2.5
WALL_THICKNESS = 0.1
PLACEMENT_TRIES = 60         # random poses tried per piece before it is left out


def generate_room(seed: int, size: tuple[float, float] | None = None, max_objects: int = 8,
                  min_objects: int = 1, max_large: int = 2, wall_gap: float = 0.6,
                  object_gap: float = 0.6, categories: dict[str, float] | None = None,
                  name: str | None = None) -> Scene:
    """A random furnished room, centred on the origin, floor at z = 0, walls as objects.

    size: initial (x, y) edges in metres; drawn from 2-7 m when None. The room grows beyond
    it where furniture near the edge needs `wall_gap`.
    max_objects / min_objects: how many pieces are drawn (fewer are placed when a piece
    finds no free spot); max_large: at most this many beds and sofas together.
    object_gap / wall_gap: the least free distance between pieces and to the walls; keep
    both above twice the navigation agent radius (0.2 m) so the floor stays connected.
    categories: category -> weight, defaults to CATEGORY_WEIGHTS.
    """
    _check_arguments(seed, size, max_objects, min_objects, max_large, wall_gap, object_gap)
    weights = dict(CATEGORY_WEIGHTS if categories is None else categories)
    unknown = set(weights) - set(CATEGORY_WEIGHTS)
    if unknown or not weights or min(weights.values()) < 0 or sum(weights.values()) <= 0:
        raise InputError(f"generate_room: categories must map some of {sorted(CATEGORY_WEIGHTS)} "
                         f"to non-negative weights, got {categories}")

    rng = np.random.default_rng(seed)
    if size is None:
        size = tuple(float(v) for v in rng.uniform(*EDGE_RANGE, size=2))
    half = np.asarray(size, dtype=float) / 2
    count = int(rng.integers(min_objects, max_objects + 1))

    placed: list[Furniture] = []
    large = 0
    for _ in range(count):
        category = _draw_category(rng, weights, allow_large=large < max_large)
        if category is None:
            break
        piece = sample_furniture(category, rng)
        moved = _place(piece, placed, half, object_gap, rng)
        if moved is not None:
            placed.append(moved)
            large += category in LARGE_CATEGORIES

    lo, hi = _expanded_bounds(placed, half, wall_gap)
    centre = (lo + hi) / 2  # keep the room centred on the origin
    placed = [p.placed(0.0, -centre) for p in placed]
    lo, hi = lo - centre, hi - centre

    objects = _name_objects(placed) + _walls(lo, hi)
    floor = _floor(lo, hi)
    metadata = {"generator": "synthetic", "seed": int(seed),
                "initial_size": [float(v) for v in size],
                "size": [float(hi[0] - lo[0]), float(hi[1] - lo[1])],
                "object_gap": float(object_gap), "wall_gap": float(wall_gap),
                "variants": {o.name: p.variant for o, p in zip(objects, placed)}}
    return Scene(objects=objects, floor=floor, name=name or f"room-{seed}", metadata=metadata)


def _check_arguments(seed, size, max_objects, min_objects, max_large, wall_gap, object_gap):
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise InputError(f"generate_room: seed must be a non-negative integer, got {seed!r}")
    if size is not None:
        edges = np.asarray(size, dtype=float)
        if edges.shape != (2,) or not np.all(np.isfinite(edges)) or np.any(edges < 1.0) \
                or np.any(edges > 50.0):
            raise InputError(f"generate_room: size must be two edges of 1-50 m, got {size!r}")
    if not 0 <= min_objects <= max_objects:
        raise InputError(f"generate_room: need 0 <= min_objects <= max_objects, got "
                         f"min_objects={min_objects}, max_objects={max_objects}")
    if max_large < 0:
        raise InputError(f"generate_room: max_large must be >= 0, got {max_large}")
    if wall_gap < 0 or object_gap < 0:
        raise InputError(f"generate_room: gaps must be >= 0, got wall_gap={wall_gap}, "
                         f"object_gap={object_gap}")


def _draw_category(rng, weights: dict[str, float], allow_large: bool) -> str | None:
    names = [c for c in weights if allow_large or c not in LARGE_CATEGORIES]
    p = np.array([weights[c] for c in names], dtype=float)
    if p.sum() <= 0:
        return None
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def _place(piece: Furniture, placed: list[Furniture], half: np.ndarray, object_gap: float,
           rng: np.random.Generator) -> Furniture | None:
    """A random pose of `piece` with its centre inside the initial rectangle, clear of the
    pieces already placed; None when every try collides."""
    for _ in range(PLACEMENT_TRIES):
        angle = float(rng.uniform(0.0, 2 * np.pi))
        offset = rng.uniform(-half, half)
        candidate = piece.placed(angle, offset)
        if all(candidate.footprint.distance(other.footprint) >= object_gap for other in placed):
            return candidate
    return None


def _expanded_bounds(placed: list[Furniture], half: np.ndarray, wall_gap: float):
    lo, hi = -half.copy(), half.copy()
    for piece in placed:
        x0, y0, x1, y1 = piece.footprint.bounds
        lo = np.minimum(lo, [x0 - wall_gap, y0 - wall_gap])
        hi = np.maximum(hi, [x1 + wall_gap, y1 + wall_gap])
    return lo, hi


def _name_objects(placed: list[Furniture]) -> list[SceneObject]:
    """Blender-style names, numbered per category in placement order: Chair.001, Bed.001."""
    counts: dict[str, int] = {}
    objects = []
    for piece in placed:
        counts[piece.category] = counts.get(piece.category, 0) + 1
        objects.append(piece.to_scene_object(f"{piece.category.capitalize()}."
                                             f"{counts[piece.category]:03d}"))
    return objects


def _walls(lo: np.ndarray, hi: np.ndarray) -> list[SceneObject]:
    """Four boxes just outside the floor rectangle; north and south ones cover the corners."""
    t, h = WALL_THICKNESS, WALL_HEIGHT
    spans = [(lo[0] - t, hi[0] + t, lo[1] - t, lo[1]),   # south
             (lo[0] - t, hi[0] + t, hi[1], hi[1] + t),   # north
             (lo[0] - t, lo[0], lo[1], hi[1]),           # west
             (hi[0], hi[0] + t, lo[1], hi[1])]           # east
    walls = []
    for i, (x0, x1, y0, y1) in enumerate(spans, start=1):
        mesh = trimesh.creation.box(
            extents=[x1 - x0, y1 - y0, h],
            transform=trimesh.transformations.translation_matrix([(x0 + x1) / 2, (y0 + y1) / 2,
                                                                  h / 2]))
        walls.append(SceneObject(name=f"Wall.{i:03d}", mesh=mesh, category="wall"))
    return walls


def _floor(lo: np.ndarray, hi: np.ndarray) -> trimesh.Trimesh:
    vertices = np.array([[lo[0], lo[1], 0.0], [hi[0], lo[1], 0.0],
                         [hi[0], hi[1], 0.0], [lo[0], hi[1], 0.0]])
    return trimesh.Trimesh(vertices=vertices, faces=[[0, 1, 2], [0, 2, 3]], process=False)
