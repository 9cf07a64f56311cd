"""The main job on the bundled default room, from the command line:

    python -m core.demo --out demo_output [--directions examples/directions/default_room.json]

It does for real what the core can do today: read the directions, load the room, bake both
navmeshes, plan the walk of every walk step from the character's start, check that every
sit/lie target has a usable surface, and draw the top-down picture of the room with the route
and the walkability map at the start pose. The results (plan.json, topdown.png) go to --out.
Motion generation joins this job when the locomotion and interaction policies exist.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from core.errors import DimosError, InputError
from core.jobs import directions as directions_mod
from core.paths import REPO_ROOT

DEFAULT_DIRECTIONS = REPO_ROOT / "examples" / "directions" / "default_room.json"

# Which surfaces an action can use: sitting works on seats and on the edge of a bed; lying
# needs a mattress (a sofa seat long enough for a body also counts).
SURFACES_FOR = {"sit": ("seat", "mattress"), "lie": ("mattress", "seat")}
MIN_LIE_LENGTH = 1.5


def usable_surface(scene, step, source: str):
    """The surface a sit/lie step will use; InputError naming the object when there is none."""
    obj = scene.object(step.object)
    for kind in SURFACES_FOR[step.kind]:
        for surface in obj.surfaces_of(kind):
            extent = np.ptp(np.asarray(surface.polygon), axis=0)
            if step.kind == "lie" and kind == "seat" and extent.max() < MIN_LIE_LENGTH:
                continue
            return surface
    wanted = "a seat or mattress" if step.kind == "sit" else f"a mattress (or a seat at least {MIN_LIE_LENGTH} m long)"
    raise InputError(f"{source}: object '{obj.name}' ({obj.category}) has no surface to {step.kind} on: "
                     f"it needs {wanted}")


def plan_directions(directions, directions_path: Path, progress) -> dict:
    """Plan every walk step and check every sit/lie target; returns the plan as plain data."""
    from core.navigation import SceneNavigation, find_path, path_length
    from core.scene.loading import load_scene

    if directions.scene is None:
        raise InputError(f"{directions_path}: field 'scene' must name the room file")
    progress("loading the room")
    scene = load_scene(directions_path.parent / directions.scene)
    progress(f"baking both navmeshes of {len(scene.objects)} objects")
    started = time.perf_counter()
    nav = SceneNavigation.build(scene)
    _ = nav.tight_mesh
    bake_seconds = time.perf_counter() - started
    progress("planning the walk")
    position = np.asarray(directions.character.start, dtype=float)
    steps = []
    for index, step in enumerate(directions.steps):
        if step.kind == "walk":
            legs = []
            for goal in step.points:
                path = find_path(nav, position, goal)
                legs.append({"goal": list(goal), "waypoints": path.tolist(), "length_m": path_length(path)})
                position = path[-1, :2]
            steps.append({"step": index, "kind": "walk", "legs": legs})
        elif step.kind in SURFACES_FOR:
            surface = usable_surface(scene, step, f"{directions_path}: steps[{index}]")
            steps.append({"step": index, "kind": step.kind, "object": step.object,
                          "surface": surface.kind, "surface_height_m": float(surface.height)})
        else:
            steps.append({"step": index, "kind": step.kind})
    return {"scene": scene.name, "navmesh_bake_seconds": bake_seconds,
            "path_triangles": int(len(nav.path_mesh.triangles)),
            "tight_triangles": int(len(nav.tight_mesh.triangles)), "steps": steps, "_nav": nav}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m core.demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--directions", type=Path, default=DEFAULT_DIRECTIONS)
    parser.add_argument("--out", type=Path, default=Path("demo_output"))
    args = parser.parse_args(argv)
    stages = tqdm(total=5, desc="demo", unit="stage", bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} {postfix}")

    def progress(text: str) -> None:
        stages.set_postfix_str(text)
        stages.update(1)

    try:
        directions = directions_mod.load(args.directions)
        plan = plan_directions(directions, args.directions, progress)
        nav = plan.pop("_nav")
        progress("drawing the top-down picture")
        from core.viz.topdown import draw_topdown
        goals = [leg["goal"][:2] for s in plan["steps"] if s["kind"] == "walk" for leg in s["legs"]]
        start = directions.character.start
        heading_deg = math.degrees(directions.character.heading)
        args.out.mkdir(parents=True, exist_ok=True)
        picture = draw_topdown(nav, args.out / "topdown.png", start=start, goal=goals,
                               body=(start[0], start[1], heading_deg),
                               title=f"{plan['scene']}: planned route of {args.directions.name}")
        (args.out / "plan.json").write_text(json.dumps(plan, indent=2) + "\n")
    except DimosError as error:
        stages.close()
        print(f"demo: {error}", file=sys.stderr)
        return 1
    stages.close()
    walked = sum(leg["length_m"] for s in plan["steps"] if s["kind"] == "walk" for leg in s["legs"])
    print(f"planned {len(goals)} walk goals ({walked:.2f} m) in '{plan['scene']}'; navmeshes baked in "
          f"{plan['navmesh_bake_seconds']:.1f} s")
    print(f"wrote {args.out / 'plan.json'} and {picture}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
