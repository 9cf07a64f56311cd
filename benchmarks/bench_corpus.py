"""BVH parsing speed, per-clip retargeting cost and the full corpus build time.

    python benchmarks/bench_corpus.py [--mocap PATH] [--skip-build]

Writes the "corpus" section of docs/BENCHMARKS.md.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.report import markdown_table, write_section  # noqa: E402
from core import paths  # noqa: E402
from core.body.model import BodyModel  # noqa: E402
from core.mocap.bvh import read_bvh  # noqa: E402
from core.mocap.corpus import build_corpus  # noqa: E402
from core.mocap.feet import clean_feet  # noqa: E402
from core.mocap.retarget import retarget  # noqa: E402
from core.mocap.source import load_source_motion  # noqa: E402


def best_of(fn, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--mocap", default=None)
    parser.add_argument("--skip-build", action="store_true", help="leave out the full corpus build")
    args = parser.parse_args()
    mocap = Path(args.mocap) if args.mocap else paths.mocap_dir()
    rows = []
    samples = {"CMU 43-joint, 120 fps (largest walk file)": max((mocap / "cmu" / "walk").glob("0[78]_*.bvh"),
                                                                 key=lambda p: p.stat().st_size),
               "CMU 31-joint, 60 fps (143_19)": mocap / "cmu" / "interaction" / "143_19.bvh",
               "Bandai, 30 fps": sorted((mocap / "bandai" / "dataset-2" / "data").glob("*.bvh"))[0]}
    body = BodyModel.load()
    rest = body.rest_joints()[:22]
    for label, path in samples.items():
        bvh = read_bvh(path)
        parse = best_of(lambda: read_bvh(path))
        fk = best_of(lambda: bvh.forward_kinematics())
        source = load_source_motion(bvh, rest)
        to_source = best_of(lambda: load_source_motion(bvh, rest))
        fit = best_of(lambda: retarget(source, body))
        motion = retarget(source, body)
        feet = best_of(lambda: clean_feet(motion, source, body))
        rows.append([label, bvh.n_frames, f"{bvh.n_frames * len(bvh.joint_names):,}", f"{parse * 1000:.1f}",
                     f"{bvh.n_frames / parse:,.0f}", f"{fk * 1000:.1f}", f"{to_source * 1000:.1f}",
                     f"{fit * 1000:.1f}", f"{feet * 1000:.1f}"])
    body_md = [markdown_table(["file", "frames", "joint-frames", "parse (ms)", "parse (frames/s)", "FK (ms)",
                               "to 30 fps Z-up m (ms)", "retarget (ms)", "foot cleanup (ms)"], rows)]
    files = sorted(mocap.rglob("*.bvh"))
    start = time.perf_counter()
    for path in files:
        read_bvh(path)
    body_md.append(f"\nParsing all {len(files)} BVH files of the mocap folder: {time.perf_counter() - start:.1f} s.")
    if not args.skip_build:
        start = time.perf_counter()
        corpus = build_corpus(mocap, progress=False)
        elapsed = time.perf_counter() - start
        with tempfile.TemporaryDirectory() as tmp:
            size = corpus.save(Path(tmp) / "corpus.npz").stat().st_size
        minutes = sum(c.duration for c in corpus.clips if not c.mirrored) / 60
        frames = sum(c.n_frames for c in corpus.clips)
        body_md.append(f"\nFull corpus build (one process, mirrors included): {elapsed:.0f} s for "
                       f"{corpus.info['clips_found']} clips, {minutes:.1f} min of motion kept "
                       f"({frames:,} frames with mirrors), file {size / 2**20:.0f} MiB.")
    body_md.append("\nTimes are the best of 5 runs; the machine is shared, so expect noise.")
    write_section("corpus", "Mocap: BVH parsing and corpus build", "\n".join(body_md))
    print("\n".join(body_md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
