"""A top-down picture of a room: object footprints with their names, both navmeshes, a
planned path, and a walkability map at a chosen body pose. The first thing to look at when
a path looks wrong.

    python -m core.viz.topdown --room-seed 4 --start X Y --goal X Y --body X Y HEADING_DEG --out room.png
    python -m core.viz.topdown --scene room.glb ...

HEADING_DEG is the direction the body faces, in degrees counter-clockwise from +x.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar  # noqa: E402

from core.errors import DimosError, NavigationError  # noqa: E402

COLOURS = {"tight": "#d6eaf8", "path": "#5dade2", "object": "#b9a48f", "wall": "#566573",
           "route": "#e67e22", "walkable": "#27ae60", "occupied": "#c0392b"}


def heading_vector(heading_deg: float) -> np.ndarray:
    angle = np.radians(heading_deg)
    return np.array([np.cos(angle), np.sin(angle)])


def draw_topdown(nav, out_path, start=None, goal=None, body=None, snap: bool = False,
                 title: Optional[str] = None) -> Path:
    """Draw `nav` (a SceneNavigation) and save a PNG at out_path.

    start, goal: (x, y) to plan and draw a path between (goal may be a sequence of goals,
    walked in order); body: (x, y, heading_deg) where the
    walkability map is drawn. A start or goal that cannot be used is drawn anyway, with the
    error message and, dashed, the path to the nearest reachable point.
    """
    from core.navigation.paths import find_path
    from core.navigation.walkability import CELL_SIZE, WalkabilityMapper, cell_centres_world

    scene = nav.scene
    lo, hi = scene.bounds[0, :2], scene.bounds[1, :2]
    span = hi - lo
    scale = 9.0 / max(span.max(), 1e-3)
    fig, ax = plt.subplots(figsize=(max(4.0, span[0] * scale) + 2.6, max(4.0, span[1] * scale) + 1.2), dpi=110)
    ax.set_facecolor("#fbfcfc")

    _draw_mesh(ax, nav.tight_mesh, COLOURS["tight"], "#aed6f1", zorder=1)
    _draw_mesh(ax, nav.path_mesh, COLOURS["path"], "white", zorder=2, alpha=0.55)
    _draw_objects(ax, nav)

    legend = [Patch(facecolor=COLOURS["tight"], edgecolor="#aed6f1", label="tight navmesh (r = 0.02 m)"),
              Patch(facecolor=COLOURS["path"], alpha=0.55, label="path navmesh (r = 0.2 m)"),
              Patch(facecolor=COLOURS["object"], edgecolor="#6e5a48", label="furniture"),
              Patch(facecolor=COLOURS["wall"], label="walls")]
    message = None
    if start is not None and goal is not None:
        # `goal` is one (x, y) or a sequence of them, walked in order: one leg each.
        goals = np.atleast_2d(np.asarray(goal, dtype=float))[:, :2]
        position, length, n_points, dashed = np.asarray(start, dtype=float)[:2], 0.0, 0, False
        for target in goals:
            try:
                path = find_path(nav, position, target, snap=snap)
            except NavigationError as error:
                message = message or str(error)
                path, dashed = find_path(nav, position, target, snap=True), True
            ax.plot(path[:, 0], path[:, 1], color=COLOURS["route"], lw=2.4, ls="--" if dashed else "-",
                    marker="o", ms=4, zorder=6)
            ax.plot(*target, marker="*", ms=17, color="#922b21", mec="white", mew=1.2, zorder=7)
            length += float(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1).sum())
            n_points += len(path)
            position = path[-1, :2]
        ax.plot(*np.asarray(start, dtype=float)[:2], marker="o", ms=11, color="#1e8449", mec="white", mew=1.5,
                zorder=7)
        legend += [Line2D([], [], color=COLOURS["route"], lw=2.4, marker="o", ms=4,
                          ls="--" if dashed else "-", label=f"path ({length:.2f} m, {n_points} waypoints)"),
                   Line2D([], [], ls="", marker="o", ms=9, color="#1e8449", label="start"),
                   Line2D([], [], ls="", marker="*", ms=13, color="#922b21",
                          label="goal" if len(goals) == 1 else f"goals ({len(goals)})")]

    if body is not None:
        pelvis, forward = np.array(body[:2], dtype=float), heading_vector(body[2])
        mapper = WalkabilityMapper(nav.tight_mesh)
        walk = mapper.maps(pelvis[None], forward[None])[0].reshape(-1)
        centres = cell_centres_world(pelvis[None], forward[None])[0].reshape(-1, 2)
        right = np.array([forward[1], -forward[0]])
        half = CELL_SIZE / 2 * 0.92
        offsets = np.array([-right - forward, right - forward, right + forward, -right + forward]) * half
        cells = centres[:, None, :] + offsets[None]
        colours = np.where(walk[:, None] > 0, matplotlib.colors.to_rgba_array(COLOURS["walkable"]),
                           matplotlib.colors.to_rgba_array(COLOURS["occupied"]))
        ax.add_collection(PolyCollection(cells, facecolors=colours, edgecolors="none", alpha=0.6, zorder=8))
        ax.annotate("", xy=pelvis + 0.55 * forward, xytext=pelvis, zorder=9,
                    arrowprops=dict(arrowstyle="-|>", color="black", lw=2))
        ax.plot(*pelvis, marker="o", ms=7, color="black", zorder=9)
        legend += [Patch(facecolor=COLOURS["walkable"], alpha=0.6, label="walkability map: walkable"),
                   Patch(facecolor=COLOURS["occupied"], alpha=0.6, label="walkability map: occupied"),
                   Line2D([], [], color="black", marker="o", ms=6, label=f"body, heading {body[2]:.0f}°")]

    margin = 0.25
    ax.set_xlim(lo[0] - margin, hi[0] + margin)
    ax.set_ylim(lo[1] - margin, hi[1] + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, color="#e5e8e8", lw=0.6, zorder=0)
    ax.add_artist(AnchoredSizeBar(ax.transData, 1.0, "1 m", loc="lower right", pad=0.4, sep=4,
                                  frameon=True, size_vertical=0.03, color="black"))
    ax.legend(handles=legend, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, frameon=False)
    heading = title or f"{scene.name}: top view"
    if message:
        heading += "\n" + _wrap(message, 95)
    ax.set_title(heading, fontsize=9.5 if message else 11, loc="left", color="#922b21" if message else "black")
    fig.tight_layout()
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out_path


def _draw_mesh(ax, mesh, face, edge, zorder, alpha=1.0):
    if len(mesh.triangles):
        ax.add_collection(PolyCollection(mesh.corners_xy, facecolors=face, edgecolors=edge, linewidths=0.4,
                                         alpha=alpha, zorder=zorder))


def _draw_objects(ax, nav):
    fp = nav.footprints
    for name, category, shape in zip(fp.names, fp.categories, fp.shapes):
        wall = category == "wall"
        for polygon in getattr(shape, "geoms", [shape]):
            if polygon.is_empty or polygon.geom_type != "Polygon":
                continue
            xy = np.asarray(polygon.exterior.coords)
            ax.fill(xy[:, 0], xy[:, 1], facecolor=COLOURS["wall" if wall else "object"],
                    edgecolor="#6e5a48" if not wall else "none", lw=0.8, alpha=0.95, zorder=4)
        if not wall:
            at = shapely.get_coordinates(shape.representative_point())[0]
            ax.text(at[0], at[1], name, ha="center", va="center", fontsize=7.5, zorder=5,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.75))


def _wrap(text: str, width: int) -> str:
    import textwrap
    return "\n".join(textwrap.wrap(text, width))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m core.viz.topdown", description=__doc__.split("\n\n")[0])
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--room-seed", type=int, help="draw a generated room (core.scene.synthetic)")
    source.add_argument("--scene", type=Path, help="draw a scene file (anything core.scene.loading reads)")
    parser.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"))
    parser.add_argument("--goal", type=float, nargs=2, metavar=("X", "Y"))
    parser.add_argument("--body", type=float, nargs=3, metavar=("X", "Y", "HEADING_DEG"),
                        help="pose for the walkability map; heading counter-clockwise from +x")
    parser.add_argument("--snap", action="store_true", help="move an unusable start/goal to the nearest reachable point")
    parser.add_argument("--out", type=Path, default=Path("topdown.png"))
    args = parser.parse_args(argv)
    if (args.start is None) != (args.goal is None):
        parser.error("--start and --goal go together")
    try:
        from core.navigation import SceneNavigation
        if args.room_seed is not None:
            from core.scene.synthetic import generate_room
            scene = generate_room(args.room_seed)
        else:
            from core.scene.loading import load_scene
            scene = load_scene(args.scene)
        nav = SceneNavigation.build(scene)
        out = draw_topdown(nav, args.out, start=args.start, goal=args.goal, body=args.body, snap=args.snap)
    except DimosError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
