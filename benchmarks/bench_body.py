"""Body throughput: forward kinematics (torch and numpy, forward and backward), marker and dense
point skinning. Writes the "body" section of docs/BENCHMARKS.md.

    python benchmarks/bench_body.py [--threads 1] [--seconds 0.5]
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np
import torch

from benchmarks.report import markdown_table, write_section
from core.body import forward_kinematics as fk
from core.body import markers as mk
from core.body.model import BodyModel


def frames_per_second(run, batch: int, seconds: float, repeats: int = 3) -> float:
    """Best of `repeats` timings of `run` repeated for about `seconds` each."""
    run()  # warm up (caches, allocator)
    best = 0.0
    for _ in range(repeats):
        count, start = 0, time.perf_counter()
        while True:
            run()
            count += 1
            elapsed = time.perf_counter() - start
            if elapsed >= seconds:
                break
        best = max(best, count * batch / elapsed)
    return best


def parameters(batch: int, use_torch: bool, seed: int = 0, grad: bool = False):
    rng = np.random.default_rng(seed)
    arrays = [rng.normal(size=(batch, 3)), rng.normal(scale=0.5, size=(batch, 63)), rng.normal(size=(batch, 3))]
    if not use_torch:
        return arrays
    return [torch.tensor(a, dtype=torch.float32, requires_grad=grad) for a in arrays]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    parser.add_argument("--seconds", type=float, default=0.5, help="time per measurement")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()[0]
    body = BodyModel.load()
    betas = np.zeros(10)
    rows = []
    for batch in (1, 256, 4096):
        t_args = parameters(batch, True)
        n_args = parameters(batch, False)
        g_args = parameters(batch, True, grad=True)

        def torch_body():
            with torch.no_grad():
                fk.forward_kinematics(body, *t_args, betas)

        def torch_backward():
            fk.forward_kinematics(body, *g_args, betas).positions.sum().backward()

        def torch_all():
            with torch.no_grad():
                fk.forward_kinematics(body, *t_args, betas, joints="all")

        rows.append([batch,
                     round(frames_per_second(torch_body, batch, args.seconds)),
                     round(frames_per_second(torch_backward, batch, args.seconds)),
                     round(frames_per_second(torch_all, batch, args.seconds)),
                     round(frames_per_second(lambda: fk.forward_kinematics(body, *n_args, betas), batch, args.seconds)),
                     ])
        print("FK", rows[-1], flush=True)
    fk_table = markdown_table(
        ["batch", "torch 22 joints (frames/s)", "torch 22 joints fwd+bwd", f"torch all {body.num_joints} joints",
         "numpy 22 joints (float64)"], rows)

    markers, dense = mk.marker_set(body), mk.dense_surface_points(body)
    skin_rows = []
    for label, points in (("67 markers", markers), (f"{len(dense)} dense points", dense)):
        for batch in (256, 4096):
            t_args = parameters(batch, True)
            n_args = parameters(batch, False)

            def torch_points():
                with torch.no_grad():
                    mk.surface_point_positions(body, points, *t_args, betas)

            def numpy_points():
                mk.surface_point_positions(body, points, *n_args, betas)

            skin_rows.append([label, batch, round(frames_per_second(torch_points, batch, args.seconds)),
                              round(frames_per_second(numpy_points, batch, args.seconds))])
            print("skin", skin_rows[-1], flush=True)
    t_args = parameters(16, True)
    full_mesh = frames_per_second(lambda: fk.skin_vertices(body, *t_args, betas), 16, args.seconds)
    skin_table = markdown_table(["points", "batch", "torch (frames/s)", "numpy float64 (frames/s)"], skin_rows)

    load_after = os.getloadavg()[0]
    body_text = f"""
Body model: {body.source}, {body.num_joints} joints, {body.num_vertices} vertices. Random poses,
betas 0 (one shape for the batch: rest offsets are computed once per call). torch inputs are
float32; "fwd+bwd" includes the backward pass of the summed joint positions. Throughput is
frames per second (best of 3 runs of {args.seconds} s each) on {args.threads} torch thread(s).
Machine load average (1 min) {load_before:.1f} before and {load_after:.1f} after the run: on a
shared machine a load above the core count slows every number here by about that factor.

Forward kinematics:

{fk_table}

Skinning only the vertices that markers and dense points use (FK of all joints included):

{skin_table}

Full mesh ({body.num_vertices} vertices), torch, batch 16: {full_mesh:.0f} frames/s.
"""
    write_section("body", "SMPL-X body: forward kinematics and skinning", body_text)
    print(body_text)


if __name__ == "__main__":
    main()
