"""SDF grids: time per backend and mesh size, error against the exact reference, sampling speed.

Writes the "sdf" section of docs/BENCHMARKS.md. Meshes: generated furniture
(core.scene.furniture) and irregular meshes (open, holed, non-manifold, inconsistently
oriented), plus icospheres of growing size for the time per face count. The reference is
core.geometry.sdf_reference (brute-force exact distance, exact generalized winding number).

    python -m benchmarks.bench_sdf            # about 5-10 minutes on two cores
    python -m benchmarks.bench_sdf --quick    # smaller grids, for a look
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np
import torch
import trimesh
from tqdm import tqdm

from benchmarks.report import markdown_table, write_section
from core.geometry import compute_sdf_grid, signed_distance
from core.geometry import sdf_backends
from core.geometry.sdf_backends import EXACT_BAND
from core.geometry.sdf_grid import SDFGrid, grid_node_positions
from core.geometry.sdf_reference import reference_distance_and_winding
from core.scene.furniture import sample_furniture


def furniture_meshes() -> dict[str, trimesh.Trimesh]:
    meshes = {}
    for i, category in enumerate(("chair", "armchair", "sofa", "bed", "table")):
        piece = sample_furniture(category, np.random.default_rng(10 + i))
        meshes[f"{category} ({piece.variant})"] = piece.mesh
    return meshes


FLIPPED = "armchair, 30% faces flipped"


def irregular_meshes() -> dict[str, tuple[trimesh.Trimesh, trimesh.Trimesh]]:
    """name -> (mesh, mesh whose winding number defines inside for the reference)."""
    rng = np.random.default_rng(0)
    chair = sample_furniture("armchair", np.random.default_rng(3)).mesh
    box = trimesh.creation.box((0.8, 0.5, 0.45), trimesh.transformations.translation_matrix((0, 0, 0.225)))
    open_top = trimesh.Trimesh(box.vertices, box.faces[box.face_normals[:, 2] < 0.5], process=False)
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.4)
    sphere.apply_translation((0, 0, 0.4))
    holed = trimesh.Trimesh(sphere.vertices, sphere.faces[rng.random(len(sphere.faces)) > 0.1], process=False)
    flipped_faces = chair.faces.copy()
    flip = rng.random(len(flipped_faces)) < 0.3
    flipped_faces[flip] = flipped_faces[flip][:, ::-1]
    flipped = trimesh.Trimesh(chair.vertices, flipped_faces, process=False)
    # furniture exported without its hidden faces: the undersides of every part are missing
    no_bottoms = trimesh.Trimesh(chair.vertices, chair.faces[chair.face_normals[:, 2] > -0.5], process=False)
    a = trimesh.creation.box((0.6, 0.6, 0.3), trimesh.transformations.translation_matrix((0, 0, 0.3)))
    b = trimesh.creation.box((0.3, 0.3, 0.7), trimesh.transformations.translation_matrix((0.15, 0.15, 0.5)))
    fin = trimesh.Trimesh([[0.3, 0.3, 0.15], [0.3, 0.3, 0.45], [0.7, 0.7, 0.3]], [[0, 1, 2]], process=False)
    non_manifold = trimesh.util.concatenate([a, b, fin])
    # Flipping faces changes no geometry: the true inside is still the armchair's.
    return {"open box (no top)": (open_top, open_top), "sphere with 10% of faces removed": (holed, holed),
            FLIPPED: (flipped, chair), "armchair without undersides": (no_bottoms, no_bottoms),
            "interpenetrating boxes + fin (non-manifold)": (non_manifold, non_manifold)}


def query_points(mesh: trimesh.Trimesh, count: int, seed: int) -> np.ndarray:
    """Half uniform over the grid's box (0.5 m margin), half within a few cm of the surface."""
    rng = np.random.default_rng(seed)
    surface, _ = trimesh.sample.sample_surface(mesh, count // 2, seed=seed)
    near = surface + rng.normal(scale=0.03, size=surface.shape)
    uniform = rng.uniform(mesh.bounds[0] - 0.5, mesh.bounds[1] + 0.5, (count - count // 2, 3))
    return np.concatenate([uniform, near])


def errors(values: np.ndarray, reference: np.ndarray) -> list:
    error = np.abs(values - reference)
    wrong = (values < 0) != (reference < 0)
    return [f"{1000 * error.mean():.2f}", f"{1000 * error.max():.1f}", f"{100 * wrong.mean():.2f}",
            f"{100 * wrong[np.abs(reference) > 0.01].mean():.2f}"]


def subdivided(mesh: trimesh.Trimesh, faces: int) -> trimesh.Trimesh:
    """Midpoint-subdivided until it has at least `faces` triangles: same shape, high poly, like
    modelled or scanned furniture (closed, flat faces split into many small triangles)."""
    while len(mesh.faces) < faces:
        vertices, triangles = trimesh.remesh.subdivide(mesh.vertices, mesh.faces)
        mesh = trimesh.Trimesh(vertices, triangles, process=False)
    return mesh


def per_node_grid(mesh: trimesh.Trimesh, resolution: int, margin: float = 0.5) -> SDFGrid:
    """The grid as it was built before the fast path: signed_distance at every node."""
    box_min, box_max = mesh.vertices.min(axis=0) - margin, mesh.vertices.max(axis=0) + margin
    nodes = grid_node_positions(box_min, box_max, resolution).reshape(-1, 3)
    values, gradients = signed_distance(mesh, nodes)
    r = resolution
    return SDFGrid(values.reshape(r, r, r), gradients.reshape(r, r, r, 3), box_min, box_max)


def timed(function, *args, **kwargs):
    """Result, wall seconds, CPU seconds of this process (all threads: steadier on a shared machine)."""
    start, cpu = time.perf_counter(), time.process_time()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start, time.process_time() - cpu


def body_markers(rng, bodies: int, around_min, around_max) -> np.ndarray:
    """67 markers per body spread over a person-sized box placed at random near the object:
    as spatially coherent as real markers, unlike uniform random points."""
    centres = rng.uniform(around_min, around_max, (bodies, 1, 3))
    return (centres + rng.uniform(-0.5, 0.5, (bodies, 67, 3)) * [0.5, 0.3, 1.7]).astype(np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="64^3 grids and fewer points")
    parser.add_argument("--points", type=int, default=4000, help="query points per mesh for the error")
    args = parser.parse_args()
    resolution = 64 if args.quick else 128
    count = 1000 if args.quick else args.points
    torch.set_num_threads(2)

    load_before = os.getloadavg()[0]
    furniture, irregular = furniture_meshes(), irregular_meshes()
    cases = {name: (mesh, mesh) for name, mesh in furniture.items()} | irregular
    m2s_options = dict(surface_point_method="sample", sample_point_count=500_000)
    variants = (("igl, auto (default)", "igl", {"sign": "auto"}),
                ("igl, fast winding", "igl", {"sign": "fast_winding_number"}),
                ("igl, exact winding", "igl", {"sign": "winding_number"}),
                ("mesh_to_sdf sample (500k)", "mesh_to_sdf", m2s_options))

    # ---- error of each backend against the reference, at points off the grid nodes
    error_rows, grid_rows = [], []
    summary: dict[str, list] = {}  # backend label -> (mesh, max error, sign error rate)
    furniture_grid_seconds, grid_means, cpu_seconds = [], [], {}
    for name, (mesh, truth) in tqdm(cases.items(), desc="error vs reference"):
        points = query_points(mesh, count, seed=1)
        distance, _ = reference_distance_and_winding(mesh, points, name)
        _, winding = reference_distance_and_winding(truth, points, name)
        reference = np.where(winding > 0.5, -distance, distance)
        kind = "furniture" if name in furniture else "irregular"
        for label, backend, options in variants:
            values, _ = signed_distance(mesh, points, backend=backend, include_floor=False, name=name, **options)
            error_rows.append([name, kind, len(mesh.faces), label] + errors(values, reference))
            summary.setdefault(label, []).append((name, np.abs(values - reference).max(),
                                                  np.mean((values < 0) != (reference < 0))))
        # what the policy sees: the default grid, sampled trilinearly at the same points
        grid, seconds, cpu = timed(compute_sdf_grid, mesh, resolution=resolution, include_floor=False, name=name,
                                   progress=False)
        sampled, _ = grid.sample(points)
        if name in furniture:
            grid_means.append(float(np.abs(sampled - reference).mean()))
        grid_rows.append([name, len(mesh.faces), f"{seconds:.2f}", f"{cpu:.2f}", f"{1000 * grid.spacing.max():.1f}"]
                         + errors(sampled.astype(np.float64), reference))

    # ---- grid time per backend and per mesh size
    time_rows = []
    sizes = {f"icosphere, {20 * 4 ** s} faces": trimesh.creation.icosphere(subdivisions=s, radius=0.5)
             for s in ((2, 3, 4) if args.quick else (2, 3, 4, 5))}
    for mesh in sizes.values():
        mesh.apply_translation((0, 0, 0.5))
    timing_meshes = {**furniture, **sizes}
    for name, mesh in tqdm(timing_meshes.items(), desc=f"{resolution}^3 grids"):
        # the largest mesh with the default only: the comparison is made on the others
        for label, _, options in (variants[:1] if len(mesh.faces) > 10_000 else variants[:3]):
            _, seconds, cpu = timed(compute_sdf_grid, mesh, resolution=resolution, name=name, progress=False, **options)
            time_rows.append([name, len(mesh.faces), label, resolution, f"{seconds:.2f}", f"{cpu:.2f}"])
            cpu_seconds[(name, label)] = cpu
            if name in furniture and label == variants[0][0]:
                furniture_grid_seconds.append(seconds)
    chair_name = next(iter(furniture))
    chair = furniture[chair_name]
    _, seconds, cpu = timed(compute_sdf_grid, chair, resolution=resolution, backend="mesh_to_sdf", name=chair_name,
                            progress=True, **m2s_options)
    m2s_grid_seconds = seconds
    time_rows.append([chair_name, len(chair.faces), "mesh_to_sdf sample (500k)", resolution, f"{seconds:.2f}",
                      f"{cpu:.2f}"])
    try:
        _, seconds, cpu = timed(compute_sdf_grid, chair, resolution=64, backend="mesh_to_sdf", name=chair_name,
                                progress=True, surface_point_method="scan")
        time_rows.append([chair_name, len(chair.faces), "mesh_to_sdf scan (EGL, 100 scans)", 64, f"{seconds:.2f}",
                          f"{cpu:.2f}"])
    except Exception as error:  # report, do not hide, that scanning is unavailable here
        time_rows.append([chair_name, len(chair.faces), "mesh_to_sdf scan", 64, f"unavailable: {error}"[:120], ""])

    # ---- the default (fast) grid against the per-node computation it replaced, same run
    speed_rows, speedups = [], {}
    sofa = sample_furniture("sofa", np.random.default_rng(12)).mesh
    high_poly = {"sofa, subdivided": subdivided(sofa, 20_000), "sofa, subdivided more": subdivided(sofa, 90_000),
                 "icosphere": sizes.get("icosphere, 20480 faces", sizes[max(sizes)])}
    high_poly["armchair (solid)"] = furniture[next(n for n in furniture if n.startswith("armchair"))]
    for name, mesh in tqdm(high_poly.items(), desc="fast vs per-node grids"):
        old, old_seconds, old_cpu = timed(per_node_grid, mesh, resolution)
        sdf_backends.LAST_GRID_TIMINGS.clear()
        new, new_seconds, new_cpu = timed(compute_sdf_grid, mesh, resolution=resolution, name=name, progress=False)
        steps = dict(sdf_backends.LAST_GRID_TIMINGS)
        split = "per-node path (below 2000 faces)" if not steps else ", ".join(
            f"{step} {seconds:.2f}" for step, seconds in steps.items() if isinstance(seconds, float))
        diagonal = float(np.linalg.norm(new.spacing))
        band = old.values <= EXACT_BAND + diagonal
        slack = (new.values - old.values)[~band]
        clipped = np.abs(np.clip(new.values, -EXACT_BAND, EXACT_BAND) - np.clip(old.values, -EXACT_BAND, EXACT_BAND))
        speedups[name] = (len(mesh.faces), old_seconds, new_seconds)
        speed_rows.append([name, len(mesh.faces), f"{old_seconds:.2f}", f"{new_seconds:.2f}",
                           f"{old_seconds / new_seconds:.2f}", f"{old_cpu / new_cpu:.2f}", f"{100 * band.mean():.0f}",
                           f"{np.abs(new.values - old.values)[band].max():.1e}",
                           f"{np.abs(new.gradients - old.gradients)[band].max():.1e}",
                           f"{1000 * slack.max():.2f}" if slack.size else "-", f"{clipped.max():.1e}", split])

    # ---- sampling throughput: bodies x 67 markers
    grid = compute_sdf_grid(furniture[chair_name], resolution=resolution, name=chair_name, progress=False)
    rng = np.random.default_rng(2)
    sample_rows = []
    batches = [("markers", b, body_markers(rng, b, grid.box_min, grid.box_max)) for b in (1, 256, 4096)]
    batches.append(("uniform random", 256, rng.uniform(grid.box_min, grid.box_max, (256, 67, 3)).astype(np.float32)))
    for layout, bodies, points in batches:
        for threads in (1, 2):
            torch.set_num_threads(threads)
            for label, batch in (("numpy", points), ("torch", torch.from_numpy(points))):
                grid.sample(batch)
                repeats = max(5, 4000 // bodies)
                start = time.perf_counter()
                for _ in range(repeats):
                    grid.sample(batch, clip=0.5, normalize_gradients=True)
                per_call = (time.perf_counter() - start) / repeats
                sample_rows.append([f"{bodies} x 67, {layout}", label, threads, f"{1000 * per_call:.3f}",
                                    f"{bodies * 67 / per_call / 1e6:.2f}"])
    torch.set_num_threads(2)
    load_after = os.getloadavg()[0]

    oriented = [row for row in summary[variants[0][0]] if row[0] != FLIPPED]
    m2s = [row for row in summary[variants[3][0]] if row[0] != FLIPPED]
    large = [name for name, mesh in sizes.items() if 1000 < len(mesh.faces) <= 10_000]
    furniture_ratio = float(np.mean([cpu_seconds[(n, variants[1][0])] / cpu_seconds[(n, variants[2][0])]
                                     for n in furniture]))
    fast_cheaper = sum(cpu_seconds[(n, variants[1][0])] < cpu_seconds[(n, variants[2][0])] for n in large)
    slowest = max(furniture_grid_seconds)
    speed_text = "; ".join(f"{name} ({faces} faces) {new:.1f} s, was {old:.1f} s" for name, (faces, old, new)
                           in speedups.items())
    choice = f"""
### Choice of default: igl, sign "auto"
- Accuracy: on every mesh with consistently oriented faces (closed, open, holed, non-manifold)
  igl's largest error was {max(r[1] for r in oriented):.1e} m with
  {100 * max(r[2] for r in oriented):.2f} % sign errors; mesh_to_sdf ("sample", the method that
  needs no OpenGL) reached up to {max(r[1] for r in m2s):.2f} m and
  {100 * max(r[2] for r in m2s):.1f} % sign errors. Neither recovers the inside of the armchair
  whose faces were flipped at random (igl {100 * dict((r[0], r[2]) for r in summary[variants[0][0]])[FLIPPED]:.0f} %,
  mesh_to_sdf {100 * dict((r[0], r[2]) for r in summary[variants[3][0]])[FLIPPED]:.0f} % sign errors): fix the
  orientation before computing a field.
- Time: a {resolution}^3 igl grid of each generated piece of furniture took at most
  {slowest:.1f} s wall ({"within" if slowest <= 5 else "over"} the 5 s target); mesh_to_sdf
  "sample" took {m2s_grid_seconds:.0f} s for the chair; "scan" needs EGL or OSMesa. High-poly
  meshes, default grid against the per-node computation it replaced (same run): {speed_text}.
- "auto" means the exact winding number up to 500 triangles and libigl's fast (Barnes-Hut)
  winding number above (on the furniture the fast one used {furniture_ratio:.2f} times the CPU of
  the exact one, on average; it used less on {fast_cheaper} of the {len(large)} spheres of
  1,000-10,000 triangles). The grid's own trilinear error on furniture: {1000 * min(grid_means):.2f}-{1000 * max(grid_means):.2f} mm
  mean (second table).
"""
    error_headers = ["mean |err| (mm)", "max |err| (mm)", "sign errors (%)", "sign errors beyond 1 cm (%)"]
    body = f"""
Reference: `core.geometry.sdf_reference`, brute force over every triangle (exact point-triangle
distance, exact generalized winding number, inside where it exceeds 1/2), sharing no code with
the backends. {count} query points per mesh, half uniform over the box grown by 0.5 m, half
within a few centimetres of the surface (normal, sigma 3 cm). Floor left out here so that it
cannot hide errors under z = 0 (the grids include it by default). For the mesh with flipped
faces the sign is judged by the unflipped armchair (same geometry). The machine is shared:
load average {load_before:.1f} at the start and {load_after:.1f} at the end on 2 cores, so wall
times are inflated; CPU time (all threads of this process) is the steadier measure of work.

{choice}
### Backend error at the query points (direct evaluation, no grid)
{markdown_table(["mesh", "kind", "faces", "backend"] + error_headers, error_rows)}

### Default grid ({resolution}^3, igl auto) sampled trilinearly at the same points
{markdown_table(["mesh", "faces", "grid wall (s)", "grid CPU (s)", "node spacing (mm)"] + error_headers, grid_rows)}

### Grid time per backend and mesh size (floor included)
{markdown_table(["mesh", "faces", "backend", "grid", "wall (s)", "CPU (s)"], time_rows)}

### Default grid against the per-node computation it replaced ({resolution}^3, floor included, same run)
Before, every node was one libigl query (distance and, inside the mesh's box, winding-number
sign). Now an exact coarse sub-grid (every 4th node) bounds every node's distance: nodes whose
lower bound exceeds the 0.5 m band plus one cell diagonal (all outside the mesh's box) take
the nearest of their coarse corners' closest surface points, an upper bound; all other nodes
get the same libigl query as before, without the sign; on closed, consistently oriented
surfaces the sign comes from one exact winding number per connected region of nodes farther
than a node spacing from the surface, and libigl's winding number only for the nodes nearer.
Meshes under 2000 triangles keep the per-node path (there it is as fast). "band" is the share
of nodes within 0.5 m plus a diagonal; the differences are new minus old, in float32 as stored.
{markdown_table(["mesh", "faces", "per-node wall (s)", "default wall (s)", "wall ratio", "CPU ratio", "band (% of nodes)",
                 "max value diff in band (m)", "max gradient diff in band", "max over-estimate beyond band (mm)",
                 "max diff clipped at 0.5 m (m)", "default: seconds per step"], speed_rows)}

### Sampling throughput (value + gradient, clip 0.5 m, normalised gradients, CPU)
{markdown_table(["points", "input", "torch threads", "ms per call", "million points/s"], sample_rows)}
"""
    write_section("sdf", "SDF grids", body, command="python -m benchmarks.bench_sdf" + (" --quick" if args.quick else ""))
    print(body)


if __name__ == "__main__":
    main()
