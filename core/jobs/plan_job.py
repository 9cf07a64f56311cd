"""The "plan" job: bake the navmeshes of the exported scene and find the path of every walk
goal, in order, from the character's start. An unreachable goal does not fail the job: it
is reported with the reason and the nearest reachable point, so the user can fix it."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError, UnusablePointError
from . import directions as directions_mod
from .job_files import write_json_atomic

PLAN_FILE = "plan.json"


def run_plan(job_dir: Path, inputs: dict, progress) -> dict:
    from ..navigation import SceneNavigation, find_path, path_length
    from ..scene.loading import load_scene

    name = inputs.get("directions")
    if not isinstance(name, str):
        raise InputError(f"{job_dir / 'job.json'}: inputs.directions must name the directions file")
    directions_path = job_dir / name
    directions = directions_mod.load(directions_path)
    if directions.scene is None:
        raise InputError(f"{directions_path}: field 'scene' is required to plan (the exported scene)")
    progress.report("scene", 0.05, "reading the exported scene")
    scene = load_scene(directions_path.parent / directions.scene)
    # The loader puts the floor at z = 0; paths go back to the exported scene's frame.
    floor_offset = float(scene.metadata.get("floor_offset", 0.0))
    progress.report("navmesh", 0.1, f"baking the navmeshes of {len(scene.objects)} objects")
    nav = SceneNavigation.build(scene)
    progress.report("paths", 0.8, "finding the paths")

    start = np.array(directions.character.start, dtype=np.float64)
    problems = []
    try:
        find_path(nav, start, start)
    except UnusablePointError as exc:
        snapped = find_path(nav, start, start, snap=True)[0]
        problems.append({"step": None, "goal": None, "message": f"the character's {exc}",
                         "nearest": _world(snapped[None], floor_offset)[0]})
        start = snapped[:2]

    walks = []
    walk_steps = directions.walk_steps()
    position = start
    for count, (index, step) in enumerate(walk_steps):
        segments = []
        for goal_index, goal in enumerate(step.points):
            progress.report("paths", 0.8 + 0.2 * count / max(len(walk_steps), 1),
                            f"step {index + 1}, goal {goal_index + 1}")
            try:
                path = find_path(nav, position, goal)
            except UnusablePointError as exc:
                path = find_path(nav, position, goal, snap=True)
                problems.append({"step": index, "goal": goal_index,
                                 "message": f"step {index + 1}, goal {goal_index + 1}: {exc}",
                                 "nearest": _world(path[-1:], floor_offset)[0]})
            segments.append({"goal": goal_index, "points": _world(path, floor_offset), "length": path_length(path)})
            position = path[-1][:2]
        walks.append({"step": index, "segments": segments})
    write_json_atomic(job_dir / PLAN_FILE, {
        "walks": walks, "problems": problems,
        "navmesh": {"path_triangles": int(len(nav.path_mesh.triangles)),
                    "tight_triangles": int(len(nav.tight_mesh.triangles)),
                    "path_area": float(nav.path_mesh.area)}})
    return {"plan": PLAN_FILE, "problems": len(problems), "walks": len(walks)}


def _world(points: np.ndarray, floor_offset: float) -> list:
    points = np.array(points, dtype=np.float64)
    points[:, 2] += floor_offset
    return points.tolist()
