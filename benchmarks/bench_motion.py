"""Speed of the motion-primitive model on CPU: primitives per second for batches of 1 and 256.

    python -m benchmarks.bench_motion [--weights models/motion_primitive.pt] [--threads 1]

One primitive is 10 frames at 30 fps (1/3 s of motion); "× real time" is how many seconds of
motion one second of compute makes, for one character (batch 1) or all characters (batch 256).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch

from benchmarks.report import markdown_table, write_section
from core.motion.generator import FPS, MotionPrimitiveModel
from core.paths import MODELS_DIR


def time_rollout(model: MotionPrimitiveModel, batch: int, n_primitives: int, foot_lock: bool,
                 repeats: int = 3) -> float:
    seed = model.example_seed("walk", batch)
    generator = torch.Generator().manual_seed(0)
    model.rollout(seed, "walk", 2, generator=generator, foot_lock=foot_lock)  # warm-up
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        model.rollout(seed, "walk", n_primitives, generator=generator, foot_lock=foot_lock)
        best = min(best, time.perf_counter() - start)
    return n_primitives * batch / best


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--weights", type=Path, default=MODELS_DIR / "motion_primitive.pt")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--no-report", action="store_true")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    model = MotionPrimitiveModel.load(args.weights)
    rows = []
    for batch, n in ((1, 90), (256, 6)):
        # Both variants in one run, so their ratio is not at the mercy of a busy machine.
        raw, locked = (time_rollout(model, batch, n, foot_lock) for foot_lock in (False, True))
        for name, rate in (("decoder only", raw), ("with foot lock", locked)):
            seconds_of_motion = rate * model.n_future / FPS
            rows.append([batch, name, f"{rate:,.0f}", f"{1000 * batch / rate:.2f}", f"{seconds_of_motion:,.0f}×",
                         f"{seconds_of_motion / batch:,.0f}×"])
            print(f"batch {batch}, {name}: {rate:,.0f} primitives/s, {seconds_of_motion:,.0f}× real time in all, "
                  f"{seconds_of_motion / batch:,.0f}× per character")
        print(f"batch {batch}: foot lock costs {raw / locked:.2f}× the time of the decoder alone")
    body = (f"Weights `{args.weights.name}`, {sum(v.numel() for v in model.net.parameters()) / 1e6:.2f} M parameters, "
            f"{args.threads} torch thread(s); full rollout API (decoder, seam blending, FK, frame changes).\n\n"
            + "Foot lock: the default rollout pins planted feet once the motion is decoded (core.motion.foot_lock).\n\n"
            + markdown_table(["batch", "rollout", "primitives/s", "ms per step", "× real time (all)", "× real time per character"],
                             rows))
    if not args.no_report:
        write_section("motion-speed", "Motion primitives: speed on CPU", body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
