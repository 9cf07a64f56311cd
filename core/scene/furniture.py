"""Procedural furniture with real-world dimensions, standing in for ShapeNet (not available).

Every piece is built in its own frame: Z up, floor at z = 0, centred on the origin in XY,
facing +Y (a seated person looks along +Y; a bed's foot end points along +Y). Parts are
closed boxes and cylinders merged into one mesh, so every edge is shared by exactly two
faces (watertight in trimesh's sense) even where parts overlap; overlapping closed shells
still give a correct inside/outside for winding-number SDFs.

`Furniture.placed(angle, offset)` moves a piece into the room, together with its surfaces,
front and footprint. The `sample_*` functions draw dimensions and variants from a numpy
Generator, so the same generator state always gives the same piece.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import shapely
import shapely.affinity
import trimesh
from shapely.geometry import Polygon, box as shapely_box

from core.scene.model import SceneObject, Surface

CYLINDER_SECTIONS = 24  # round tops and seats look round with few triangles
LEG_SECTIONS = 8        # thin legs need fewer


@dataclass
class _Part:
    mesh: trimesh.Trimesh
    footprint: Polygon  # XY outline, for overlap tests


@dataclass
class Furniture:
    """One piece of furniture: its mesh, what it is and how it is used."""
    category: str
    mesh: trimesh.Trimesh
    surfaces: list[Surface]
    front: np.ndarray            # unit 2D vector, world XY
    footprint: Polygon           # union of the parts' XY outlines
    variant: str = ""            # e.g. "two-seat", "double, headboard", for names and debugging
    dimensions: dict = field(default_factory=dict)  # the sampled measurements, metres

    def placed(self, angle: float, offset) -> "Furniture":
        """This piece rotated by `angle` (radians, about +Z through its origin), then moved by
        `offset` (x, y) in metres."""
        c, s = float(np.cos(angle)), float(np.sin(angle))
        rot2 = np.array([[c, -s], [s, c]])
        off = np.asarray(offset, dtype=float)[:2]
        matrix = np.eye(4)
        matrix[:2, :2] = rot2
        matrix[:2, 3] = off
        mesh = self.mesh.copy()
        mesh.apply_transform(matrix)
        surfaces = [Surface(kind=sf.kind, polygon=sf.polygon @ rot2.T + off, height=sf.height,
                            front=None if sf.front is None else rot2 @ sf.front)
                    for sf in self.surfaces]
        footprint = shapely.affinity.affine_transform(
            self.footprint, [c, -s, s, c, off[0], off[1]])
        return Furniture(self.category, mesh, surfaces, rot2 @ self.front, footprint,
                         self.variant, dict(self.dimensions))

    def to_scene_object(self, name: str) -> SceneObject:
        return SceneObject(name=name, mesh=self.mesh, category=self.category,
                           surfaces=list(self.surfaces), front=self.front.copy())


# ---------------------------------------------------------------- primitive parts

def _box(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> _Part:
    extents = [x1 - x0, y1 - y0, z1 - z0]
    centre = [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2]
    mesh = trimesh.creation.box(extents=extents,
                                transform=trimesh.transformations.translation_matrix(centre))
    return _Part(mesh, shapely_box(x0, y0, x1, y1))


def _cylinder(cx: float, cy: float, radius: float, z0: float, z1: float,
              sections: int = CYLINDER_SECTIONS) -> _Part:
    transform = trimesh.transformations.translation_matrix([cx, cy, (z0 + z1) / 2])
    mesh = trimesh.creation.cylinder(radius=radius, height=z1 - z0,
                                     sections=sections, transform=transform)
    return _Part(mesh, Polygon(_circle(cx, cy, radius, sections)))


def _circle(cx: float, cy: float, radius: float, n: int = CYLINDER_SECTIONS) -> np.ndarray:
    # Vertices of the inscribed polygon, matching trimesh's cylinder so surfaces lie on it.
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.stack([cx + radius * np.cos(t), cy + radius * np.sin(t)], axis=1)


def _rect(x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _assemble(category: str, parts: list[_Part], surfaces: list[Surface], variant: str,
              dimensions: dict, front=(0.0, 1.0)) -> Furniture:
    mesh = trimesh.util.concatenate([p.mesh for p in parts])
    footprint = shapely.union_all([p.footprint for p in parts])
    if footprint.geom_type != "Polygon":  # parts that only touch: keep one outline
        footprint = footprint.buffer(1e-6).buffer(-1e-6)
        if footprint.geom_type != "Polygon":
            footprint = footprint.convex_hull
    return Furniture(category, mesh, surfaces, np.asarray(front, dtype=float), footprint,
                     variant, {k: round(float(v), 4) for k, v in dimensions.items()})


def _legs(x0, x1, y0, y1, top: float, size: float, round_legs: bool, inset: float = 0.02):
    """Four legs under the rectangle [x0, x1] x [y0, y1], from the floor to `top`."""
    parts = []
    for x in (x0 + inset + size / 2, x1 - inset - size / 2):
        for y in (y0 + inset + size / 2, y1 - inset - size / 2):
            if round_legs:
                parts.append(_cylinder(x, y, size / 2, 0.0, top, LEG_SECTIONS))
            else:
                parts.append(_box(x - size / 2, x + size / 2, y - size / 2, y + size / 2, 0.0, top))
    return parts


# ---------------------------------------------------------------- builders (explicit sizes)

def make_chair(seat_width=0.45, seat_depth=0.45, seat_height=0.46, seat_thickness=0.05,
               back_height: float | None = 0.9, arms=False, arm_height=0.66,
               base="legs", leg_size=0.035, round_legs=False) -> Furniture:
    """A dining or desk chair. `back_height` is the top of the backrest above the floor
    (None: no backrest); `base` is "legs" or "solid" (a box under the seat)."""
    w2, d2 = seat_width / 2, seat_depth / 2
    seat_bottom = seat_height - seat_thickness
    parts = [_box(-w2, w2, -d2, d2, seat_bottom, seat_height)]
    if base == "legs":
        parts += _legs(-w2, w2, -d2, d2, seat_bottom, leg_size, round_legs)
    else:
        parts.append(_box(-w2 + 0.03, w2 - 0.03, -d2 + 0.03, d2 - 0.03, 0.0, seat_bottom))
    back_t = 0.04
    seat_y0 = -d2
    if back_height is not None:
        parts.append(_box(-w2, w2, -d2, -d2 + back_t, seat_height, back_height))
        seat_y0 = -d2 + back_t
    seat_x0, seat_x1 = -w2, w2
    if arms:
        arm_w = 0.05
        for x0, x1 in ((-w2, -w2 + arm_w), (w2 - arm_w, w2)):
            parts.append(_box(x0, x1, -d2, d2 - 0.03, seat_height, arm_height))
        seat_x0, seat_x1 = -w2 + arm_w, w2 - arm_w
    seat = Surface("seat", _rect(seat_x0, seat_x1, seat_y0, d2), seat_height, np.array([0.0, 1.0]))
    variant = ", ".join(v for v in ("backrest" if back_height else "no backrest",
                                    "arms" if arms else "", base) if v)
    return _assemble("chair", parts, [seat], variant,
                     dict(seat_width=seat_width, seat_depth=seat_depth, seat_height=seat_height,
                          back_height=back_height or 0.0, height=max(back_height or 0, seat_height,
                                                                     arm_height if arms else 0)))


def make_stool(seat_height=0.65, seat_size=0.36, round_seat=True, seat_thickness=0.04,
               base="legs", leg_size=0.03) -> Furniture:
    """A backless stool; `base` "legs" (four legs) or "solid" (a central pedestal)."""
    r = seat_size / 2
    bottom = seat_height - seat_thickness
    if round_seat:
        parts = [_cylinder(0, 0, r, bottom, seat_height)]
        polygon = _circle(0, 0, r)
    else:
        parts = [_box(-r, r, -r, r, bottom, seat_height)]
        polygon = _rect(-r, r, -r, r)
    if base == "legs":
        s = r * 0.62  # legs inside the seat outline
        parts += _legs(-s, s, -s, s, bottom, leg_size, round_legs=round_seat, inset=0.0)
    else:
        parts.append(_cylinder(0, 0, 0.04, 0.02, bottom, LEG_SECTIONS))
        parts.append(_cylinder(0, 0, r * 0.85, 0.0, 0.02))
    seat = Surface("seat", polygon, seat_height, np.array([0.0, 1.0]))
    return _assemble("stool", parts, [seat], f"{'round' if round_seat else 'square'}, {base}",
                     dict(seat_size=seat_size, seat_height=seat_height, height=seat_height))


def make_armchair(width=0.85, depth=0.85, seat_height=0.42, back_height=0.9, arm_height=0.62,
                  arm_width=0.16, base="solid", leg_height=0.12) -> Furniture:
    """An upholstered armchair: a seat block between two arms, a thick backrest."""
    w2, d2 = width / 2, depth / 2
    back_t = 0.18
    z0 = leg_height if base == "legs" else 0.0
    parts = [_box(-w2 + arm_width, w2 - arm_width, -d2 + back_t, d2, z0, seat_height),
             _box(-w2, w2, -d2, -d2 + back_t, z0, back_height)]
    for x0, x1 in ((-w2, -w2 + arm_width), (w2 - arm_width, w2)):
        parts.append(_box(x0, x1, -d2 + back_t, d2, z0, arm_height))
    if base == "legs":
        parts += _legs(-w2, w2, -d2, d2, z0 + 0.01, 0.04, round_legs=True, inset=0.03)
    seat = Surface("seat", _rect(-w2 + arm_width, w2 - arm_width, -d2 + back_t, d2), seat_height,
                   np.array([0.0, 1.0]))
    return _assemble("armchair", parts, [seat], base,
                     dict(width=width, depth=depth, seat_height=seat_height,
                          back_height=back_height, height=back_height))


def make_sofa(width=2.0, depth=0.9, seat_height=0.43, back_height=0.82, arm_height=0.6,
              arm_width=0.2, chaise_depth: float | None = None, chaise_side="right",
              base="solid", leg_height=0.1, seats=3) -> Furniture:
    """A sofa of `seats` seats; `chaise_depth` (total depth of the long arm of an L-shaped
    sofa, measured from the back) adds a chaise at `chaise_side` ("left" or "right")."""
    w2, d2 = width / 2, depth / 2
    back_t = 0.2
    z0 = leg_height if base == "legs" else 0.0
    ix0, ix1 = -w2 + arm_width, w2 - arm_width  # seat between the arms
    seat_y0 = -d2 + back_t
    parts = [_box(-w2, w2, -d2, seat_y0, z0, back_height),
             _box(ix0, ix1, seat_y0, d2, z0, seat_height)]
    surfaces = [Surface("seat", _rect(ix0, ix1, seat_y0, d2), seat_height, np.array([0.0, 1.0]))]
    arms = [(-w2, ix0), (ix1, w2)]
    outline_y1 = {"left": d2, "right": d2}
    if chaise_depth is not None and chaise_depth > depth:
        # The chaise replaces the arm on its side and reaches forward to -d2 + chaise_depth.
        cy1 = -d2 + chaise_depth
        if chaise_side == "right":
            cx0, cx1 = ix1 - 0.6, w2
            arms = [(-w2, ix0)]
        else:
            cx0, cx1 = -w2, ix0 + 0.6
            arms = [(ix1, w2)]
        parts.append(_box(cx0, cx1, d2, cy1, z0, seat_height))
        parts.append(_box(cx0, cx1, seat_y0, d2, z0, seat_height))  # under the seat corner
        surfaces.append(Surface("seat", _rect(cx0, cx1, d2, cy1), seat_height,
                                np.array([0.0, 1.0])))
        if chaise_side == "right":
            surfaces[0] = Surface("seat", _rect(ix0, cx1, seat_y0, d2), seat_height,
                                  np.array([0.0, 1.0]))
        else:
            surfaces[0] = Surface("seat", _rect(cx0, ix1, seat_y0, d2), seat_height,
                                  np.array([0.0, 1.0]))
        outline_y1[chaise_side] = cy1
    for x0, x1 in arms:
        parts.append(_box(x0, x1, seat_y0, d2, z0, arm_height))
    if base == "legs":
        parts += _legs(-w2, w2, -d2, d2, z0 + 0.01, 0.05, round_legs=False, inset=0.04)
        if chaise_depth is not None and chaise_depth > depth:
            x = w2 - 0.07 if chaise_side == "right" else -w2 + 0.07
            y = -d2 + chaise_depth - 0.07
            parts.append(_box(x - 0.025, x + 0.025, y - 0.025, y + 0.025, 0.0, z0 + 0.01))
    variant = {2: "two-seat", 3: "three-seat"}.get(seats, f"{seats}-seat")
    if chaise_depth is not None and chaise_depth > depth:
        variant = f"L-shaped ({chaise_side} chaise)"
    return _assemble("sofa", parts, surfaces, f"{variant}, {base}",
                     dict(width=width, depth=max(depth, chaise_depth or 0), seat_height=seat_height,
                          back_height=back_height, height=back_height))


def make_bed(width=1.6, length=2.05, mattress_top=0.55, mattress_thickness=0.22,
             headboard_height: float | None = 1.05, base="solid", leg_height=0.15) -> Furniture:
    """A bed with its head at -Y and its foot at +Y (its front). The mattress surface's front
    is +X, the long side a person lies down from."""
    w2, l2 = width / 2, length / 2
    frame_top = mattress_top - mattress_thickness
    head_t = 0.06
    y0 = -l2 + (head_t if headboard_height else 0.0)
    parts = []
    if base == "legs":
        parts.append(_box(-w2, w2, y0, l2, leg_height, frame_top))
        parts += _legs(-w2, w2, y0, l2, leg_height + 0.01, 0.06, round_legs=False, inset=0.03)
    else:
        parts.append(_box(-w2, w2, y0, l2, 0.0, frame_top))
    # The mattress sits 1 cm inside the frame on every side, as real mattresses do.
    parts.append(_box(-w2 + 0.01, w2 - 0.01, y0 + 0.01, l2 - 0.01, frame_top, mattress_top))
    if headboard_height:
        parts.append(_box(-w2, w2, -l2, -l2 + head_t, 0.0, headboard_height))
    mattress = Surface("mattress", _rect(-w2 + 0.01, w2 - 0.01, y0 + 0.01, l2 - 0.01),
                       mattress_top, np.array([1.0, 0.0]))
    size = "double" if width >= 1.3 else "single"
    variant = f"{size}, {'headboard' if headboard_height else 'no headboard'}, {base}"
    return _assemble("bed", parts, [mattress], variant,
                     dict(width=width, length=length, mattress_top=mattress_top,
                          height=max(headboard_height or 0.0, mattress_top)))


def make_desk(width=1.4, depth=0.7, height=0.75, top_thickness=0.03, base="legs",
              leg_size=0.04) -> Furniture:
    """A desk; the user sits on the +Y side. `base` "legs" or "solid" (two side panels
    and a modesty panel at the back, the knee space left open)."""
    w2, d2 = width / 2, depth / 2
    bottom = height - top_thickness
    parts = [_box(-w2, w2, -d2, d2, bottom, height)]
    if base == "legs":
        parts += _legs(-w2, w2, -d2, d2, bottom, leg_size, round_legs=False)
    else:
        panel = 0.025
        parts += [_box(-w2, -w2 + panel, -d2, d2, 0.0, bottom),
                  _box(w2 - panel, w2, -d2, d2, 0.0, bottom),
                  _box(-w2 + panel, w2 - panel, -d2, -d2 + panel, 0.25, bottom)]
    top = Surface("table", _rect(-w2, w2, -d2, d2), height, np.array([0.0, 1.0]))
    return _assemble("desk", parts, [top], base,
                     dict(width=width, depth=depth, height=height))


def make_table(width=1.2, depth=0.8, height=0.75, round_top=False, top_thickness=0.035,
               base="legs", leg_size=0.05) -> Furniture:
    """A dining table: rectangular (`width` x `depth`) or round (diameter `width`); `base`
    "legs" or "solid" (a central pedestal with a foot)."""
    bottom = height - top_thickness
    if round_top:
        r = width / 2
        parts = [_cylinder(0, 0, r, bottom, height)]
        polygon = _circle(0, 0, r)
        depth = width
    else:
        w2, d2 = width / 2, depth / 2
        parts = [_box(-w2, w2, -d2, d2, bottom, height)]
        polygon = _rect(-w2, w2, -d2, d2)
    half = min(width, depth) / 2
    if base == "legs":
        s = half * 0.7 if round_top else None
        if round_top:
            parts += _legs(-s, s, -s, s, bottom, leg_size, round_legs=True, inset=0.0)
        else:
            parts += _legs(-width / 2, width / 2, -depth / 2, depth / 2, bottom, leg_size,
                           round_legs=False, inset=0.04)
    else:
        parts.append(_cylinder(0, 0, 0.06, 0.03, bottom, LEG_SECTIONS * 2))
        parts.append(_cylinder(0, 0, half * 0.6, 0.0, 0.03))
    top = Surface("table", polygon, height, np.array([0.0, 1.0]))
    return _assemble("table", parts, [top], f"{'round' if round_top else 'rectangular'}, {base}",
                     dict(width=width, depth=depth, height=height))


# ---------------------------------------------------------------- random sampling

def sample_chair(rng: np.random.Generator) -> Furniture:
    arms = bool(rng.random() < 0.3)
    has_back = bool(rng.random() < 0.85)
    seat_height = rng.uniform(0.42, 0.48)
    return make_chair(seat_width=rng.uniform(0.42, 0.52) + (0.08 if arms else 0.0),
                      seat_depth=rng.uniform(0.40, 0.50), seat_height=seat_height,
                      seat_thickness=rng.uniform(0.03, 0.06),
                      back_height=rng.uniform(0.80, 1.00) if has_back else None,
                      arms=arms, arm_height=seat_height + rng.uniform(0.18, 0.24),
                      base="legs" if rng.random() < 0.8 else "solid",
                      leg_size=rng.uniform(0.03, 0.045), round_legs=bool(rng.random() < 0.4))


def sample_stool(rng: np.random.Generator) -> Furniture:
    bar = rng.random() < 0.4
    return make_stool(seat_height=rng.uniform(0.65, 0.78) if bar else rng.uniform(0.42, 0.50),
                      seat_size=rng.uniform(0.30, 0.40), round_seat=bool(rng.random() < 0.6),
                      base="legs" if rng.random() < 0.6 else "solid")


def sample_armchair(rng: np.random.Generator) -> Furniture:
    return make_armchair(width=rng.uniform(0.75, 0.95), depth=rng.uniform(0.75, 0.92),
                         seat_height=rng.uniform(0.38, 0.45), back_height=rng.uniform(0.75, 1.0),
                         arm_height=rng.uniform(0.55, 0.66), arm_width=rng.uniform(0.10, 0.20),
                         base="solid" if rng.random() < 0.5 else "legs",
                         leg_height=rng.uniform(0.08, 0.18))


def sample_sofa(rng: np.random.Generator) -> Furniture:
    kind = rng.choice(["two-seat", "three-seat", "L-shaped"], p=[0.4, 0.4, 0.2])
    depth = rng.uniform(0.80, 0.95)
    common = dict(depth=depth, seat_height=rng.uniform(0.40, 0.46),
                  back_height=rng.uniform(0.75, 0.90), arm_height=rng.uniform(0.55, 0.65),
                  arm_width=rng.uniform(0.12, 0.25),
                  base="solid" if rng.random() < 0.5 else "legs",
                  leg_height=rng.uniform(0.06, 0.14))
    if kind == "two-seat":
        return make_sofa(width=rng.uniform(1.40, 1.80), seats=2, **common)
    if kind == "three-seat":
        return make_sofa(width=rng.uniform(1.90, 2.40), seats=3, **common)
    return make_sofa(width=rng.uniform(2.0, 2.6), seats=3, chaise_depth=rng.uniform(1.4, 1.7),
                     chaise_side=str(rng.choice(["left", "right"])), **common)


def sample_bed(rng: np.random.Generator) -> Furniture:
    double = rng.random() < 0.5
    thickness = rng.uniform(0.18, 0.26)
    return make_bed(width=rng.uniform(1.40, 1.80) if double else rng.uniform(0.90, 1.00),
                    length=rng.uniform(1.95, 2.10) if double else rng.uniform(1.90, 2.00),
                    mattress_top=rng.uniform(0.45, 0.60), mattress_thickness=thickness,
                    headboard_height=rng.uniform(0.85, 1.20) if rng.random() < 0.7 else None,
                    base="solid" if rng.random() < 0.5 else "legs",
                    leg_height=rng.uniform(0.10, 0.18))


def sample_desk(rng: np.random.Generator) -> Furniture:
    return make_desk(width=rng.uniform(1.0, 1.6), depth=rng.uniform(0.55, 0.80),
                     height=rng.uniform(0.72, 0.76), top_thickness=rng.uniform(0.025, 0.04),
                     base="legs" if rng.random() < 0.6 else "solid")


def sample_table(rng: np.random.Generator) -> Furniture:
    round_top = bool(rng.random() < 0.35)
    base = "legs" if rng.random() < 0.65 else "solid"
    if round_top:
        return make_table(width=rng.uniform(0.6, 1.2), height=rng.uniform(0.72, 0.77),
                          round_top=True, base=base)
    return make_table(width=rng.uniform(0.8, 1.8), depth=rng.uniform(0.7, 1.0),
                      height=rng.uniform(0.72, 0.77), base=base)


SAMPLERS: dict[str, Callable[[np.random.Generator], Furniture]] = {
    "chair": sample_chair, "stool": sample_stool, "armchair": sample_armchair,
    "sofa": sample_sofa, "bed": sample_bed, "desk": sample_desk, "table": sample_table,
}

# Categories that take much of a small room; the generator caps how many it places.
LARGE_CATEGORIES = ("bed", "sofa")


def sample_furniture(category: str, rng: np.random.Generator) -> Furniture:
    """A random piece of `category` (one of SAMPLERS), in its own frame."""
    try:
        sampler = SAMPLERS[category]
    except KeyError:
        from core.errors import InputError
        raise InputError(f"unknown furniture category '{category}' "
                         f"(known: {', '.join(SAMPLERS)})") from None
    return sampler(rng)
