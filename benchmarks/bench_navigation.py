"""Navigation benchmarks: navmesh bake time (both radii) for small, medium and large rooms,
walkability-map throughput (raster lookup vs exact tests), path query time.

    python -m benchmarks.bench_navigation [--repeats N]

Targets (issue 2): both navmeshes of a 7 x 7 m room with 8 objects in at most 10 s;
at least 20,000 walkability maps per second at batch 256; a path query in at most 5 ms.
"""
from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from benchmarks.report import markdown_table, write_section
from core.navigation import PATH_PARAMS, TIGHT_PARAMS, SceneNavigation, WalkabilityMapper, bake_navmesh, find_path
from core.scene.synthetic import generate_room

ROOMS = [("small", 4.0, 2), ("medium", 5.5, 5), ("large", 7.0, 8)]


def room_of_extent(extent: float, n_objects: int):
    """A generated room whose final extent (after the wall-gap growth) is close to extent x extent
    with exactly n_objects pieces: the generator grows rooms, so search asked sizes and seeds."""
    best = None
    for asked in np.arange(extent, extent - 2.01, -0.25):
        for seed in range(12):
            scene = generate_room(seed=seed, size=(asked, asked), max_objects=n_objects, min_objects=n_objects)
            placed = sum(o.category not in ("wall", "floor") for o in scene.objects)
            size = np.ptp(scene.bounds[:, :2], axis=0)
            if placed == n_objects:
                miss = float(np.abs(size - extent).max())
                if best is None or miss < best[0]:
                    best = (miss, scene)
                if miss <= 0.25:
                    return scene
    return best[1]


def bake_times(repeats: int):
    rows, navs = [], {}
    for label, extent_asked, n_objects in ROOMS:
        scene = room_of_extent(extent_asked, n_objects)
        placed = sum(o.category not in ("wall", "floor") for o in scene.objects)
        extent = np.ptp(scene.bounds[:, :2], axis=0)
        times = {}
        for name, params in (("path", PATH_PARAMS), ("tight", TIGHT_PARAMS)):
            samples = []
            for _ in range(repeats):
                t0 = time.process_time()  # one thread: CPU time is immune to a busy shared machine
                mesh = bake_navmesh(scene, params, use_cache=False)
                samples.append(time.process_time() - t0)
            times[name] = (min(samples), mesh)
        navs[label] = SceneNavigation(scene, times["path"][1], times["tight"][1])
        rows.append([label, f"{extent[0]:.1f} x {extent[1]:.1f}", placed,
                     times["path"][0], len(times["path"][1].triangles),
                     times["tight"][0], len(times["tight"][1].triangles),
                     times["path"][0] + times["tight"][0]])
    return rows, navs


def walkability_throughput(nav, batch=256, rounds=40):
    rng = np.random.default_rng(0)
    mapper = WalkabilityMapper(nav.tight_mesh)
    pelvis, _ = nav.tight_mesh.sample_points(batch, rng)
    angle = rng.uniform(0, 2 * np.pi, batch)
    forward = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    result = {}
    for exact in (False, True):
        n = rounds if not exact else max(rounds // 8, 3)
        mapper.maps(pelvis[:, :2], forward, exact=exact)
        t0 = time.process_time()
        for _ in range(n):
            maps = mapper.maps(pelvis[:, :2], forward, exact=exact)
        result[exact] = batch * n / (time.process_time() - t0), maps
    agreement = float(np.mean(result[False][1] == result[True][1]))
    return result[False][0], result[True][0], agreement, mapper.raster.shape


def path_query_times(nav, n_queries=200):
    rng = np.random.default_rng(1)
    points, _ = nav.path_mesh.sample_points(2 * n_queries, rng)
    find_path(nav, points[0], points[1])
    times = []
    for start, goal in zip(points[0::2], points[1::2]):
        t0 = time.process_time()
        find_path(nav, start, goal)
        times.append(time.process_time() - t0)
    return np.array(times) * 1e3


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=2, help="bakes per room and radius (the fastest is kept)")
    args = parser.parse_args()
    import os
    os.environ.setdefault("DIMOS_CACHE", tempfile.mkdtemp(prefix="bench-nav-"))

    bake_rows, navs = bake_times(args.repeats)
    for row in bake_rows:
        print("bake", row)
    walk_rows, query_rows = [], []
    for label, nav in navs.items():
        fast, exact, agreement, raster = walkability_throughput(nav)
        walk_rows.append([label, f"{fast:,.0f}", f"{exact:,.0f}", f"{fast / exact:.1f}x", f"{agreement:.4%}",
                          f"{raster[1]} x {raster[0]}"])
        q = path_query_times(nav)
        query_rows.append([label, float(np.median(q)), float(np.percentile(q, 95)), float(q.max())])
        print("walk", walk_rows[-1], "query", query_rows[-1])

    body = f"""Rooms from `generate_room` with exactly n objects, walls included, chosen (asked size and
seed searched) so that the final extent is close to 4 x 4, 5.5 x 5.5 and 7 x 7 m.
Bake times are CPU seconds, the fastest of {args.repeats} uncached bakes; pynavmesh is pure Python, so
they scale with the number of Recast cells (path mesh: 0.05 m cells, tight mesh: 0.03 m).

### Navmesh bake time (s)
{markdown_table(["room", "extent (m)", "objects", "path r=0.2 (s)", "path triangles", "tight r=0.02 (s)", "tight triangles", "both (s)"], bake_rows)}

Target: both navmeshes of a 7 x 7 m room with 8 objects in at most 10 s (the "large" row).

### Walkability maps (16 x 16 cells, batch 256, one thread, CPU time)
{markdown_table(["room", "raster maps/s", "exact maps/s", "raster / exact", "cells agreeing", "raster (px)"], walk_rows)}

Raster: 5 mm pixels of the tight navmesh, exact tests at pixel centres, one lookup per cell.
Exact: binned point-in-triangle edge tests. Target: at least 20,000 maps/s at batch 256.

### Path query time (CPU ms, 200 random start/goal pairs on the path navmesh)
{markdown_table(["room", "median (ms)", "95th percentile (ms)", "max (ms)"], query_rows)}

pynavmesh `search_path` with `length_limit_coefficient=1.2`, plus our checks of start and
goal (point location, island). Target: at most 5 ms per query.
"""
    write_section("navigation", "Navigation: navmesh baking, walkability maps, path queries", body,
                  command="python -m benchmarks.bench_navigation")
    print(body)


if __name__ == "__main__":
    main()
