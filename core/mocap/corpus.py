"""The SMPL-X training corpus built from the mocap folder.

    python -m core.mocap.corpus build [--mocap PATH] [--out FILE] [--limit N]

Every BVH clip is retargeted onto the neutral SMPL-X body (core.mocap.retarget), its feet are
cleaned (core.mocap.feet), it is measured (core.metrics) and either kept, with per-frame
labels and a left/right mirrored copy, or dropped with the reason. The result is one cache file
(npz), never part of the repository:

    corpus = load_or_build_corpus()
    for clip in corpus.split("train"): clip.joints, clip.labels, ...
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core import paths
from core.body.forward_kinematics import forward_kinematics, mirror_parameters
from core.body.model import BodyModel
from core.body.skeleton import BODY_JOINT_NAMES
from core.errors import DimosError, InputError
from core.metrics.motion_quality import foot_sliding, lowest_foot_height, motion_quality
from core.mocap.bvh import read_bvh
from core.mocap.feet import clean_feet
from core.mocap.labels import (MOTION_LABELS, interaction_labels, locomotion_labels,
                               mirror_labels)
from core.mocap.retarget import bone_errors, rest_floor_heights, retarget
from core.mocap.source import load_source_motion
from core.mocap.vocabulary import STYLES

__all__ = ["MOTION_LABELS", "STYLES", "Clip", "Corpus", "build_corpus", "load_or_build_corpus", "default_path"]

CORPUS_VERSION = 1
FPS = 30.0
SEED = 20230601
VAL_FRACTION = 0.1

# Bandai styles, dataset-1's then dataset-2's new ones, as the datasets name them; "none" for CMU.

# Bandai content labels that are motions of the corpus, and what they are.
BANDAI_CONTENT = {"walk": "walk", "walk-back": "walk_back", "walk-left": "side_step", "walk-right": "side_step",
                  "walk-turn-left": "turn_left", "walk-turn-right": "turn_right"}

LICENSES = {
    "bandai": "CC BY-NC 4.0, (c) 2022 Bandai Namco Research Inc. (Bandai Namco Research Motion Dataset, "
              "arXiv:2306.08861); non-commercial",
    "cmu": "CMU Graphics Lab Motion Capture Database (mocap.cs.cmu.edu, NSF EIA-0196217); free for research "
           "and commercial use, not to be resold",
}

# Gates a clip must pass to be kept (measured after foot cleanup).
MAX_BONE_ERROR_DEG = 5.0       # mean over fitted bones and frames
MAX_FOOT_SLIDING_CM = 1.0      # per contact frame
MIN_LOWEST_FOOT_M = -0.005     # a foot joint under its planted height (penetration)
MIN_CONTACT_SCORE = 0.6        # DIMOS contact score
MAX_FLIGHT_S = 0.25            # both feet off the floor longer than this: a jump, which no label covers
MIN_DURATION_S = 1.0


@dataclass
class Clip:
    name: str
    source: str            # "bandai" | "cmu"
    license: str
    fps: float
    betas: np.ndarray      # (10,)
    trans: np.ndarray      # (T, 3)
    root_orient: np.ndarray  # (T, 3)
    pose_body: np.ndarray  # (T, 63)
    joints: np.ndarray     # (T, 22, 3); float64 when built, float32 when loaded from the file
    labels: np.ndarray     # (T,) indices into MOTION_LABELS
    style: str
    split: str             # "train" | "val"
    mirrored: bool
    quality: dict = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(self.trans.shape[0])

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps


@dataclass
class Corpus:
    clips: list[Clip]
    dropped: list[dict]    # {"name", "reason"}
    info: dict             # version, build time, counts

    def split(self, which: str) -> list[Clip]:
        if which not in ("train", "val"):
            raise ValueError(f"split must be 'train' or 'val', got {which!r}")
        return [c for c in self.clips if c.split == which]

    # ---------------------------------------------------------------- file
    _ARRAYS = ("trans", "root_orient", "pose_body", "joints", "labels")

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        # float32 on disk halves the file; it keeps positions to well under a millimetre.
        arrays = {key: np.concatenate([getattr(c, key) for c in self.clips]) if self.clips else np.zeros(0)
                  for key in self._ARRAYS}
        arrays = {k: v.astype(np.float32) if v.dtype.kind == "f" else v for k, v in arrays.items()}
        arrays["betas"] = np.stack([c.betas for c in self.clips]) if self.clips else np.zeros((0, 10))
        arrays["lengths"] = np.array([c.n_frames for c in self.clips], dtype=np.int64)
        meta = {"clips": [{"name": c.name, "source": c.source, "license": c.license, "fps": c.fps, "style": c.style,
                           "split": c.split, "mirrored": c.mirrored, "quality": c.quality} for c in self.clips],
                "dropped": self.dropped, "info": self.info, "labels": list(MOTION_LABELS), "styles": list(STYLES)}
        tmp = path.with_name(path.name + ".partial.npz")
        np.savez_compressed(tmp, meta=np.array(json.dumps(meta)), **arrays)
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Corpus":
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                arrays = {k: data[k] for k in cls._ARRAYS + ("betas", "lengths")}
        except (OSError, KeyError, ValueError) as error:
            raise InputError(f"{path}: not a readable corpus file ({error})") from None
        if meta.get("info", {}).get("version") != CORPUS_VERSION:
            raise InputError(f"{path}: corpus version {meta.get('info', {}).get('version')}, expected {CORPUS_VERSION}"
                             " (rebuild it with python -m core.mocap.corpus build)")
        if meta["labels"] != list(MOTION_LABELS):
            raise InputError(f"{path}: built with other motion labels; rebuild it")
        offsets = np.concatenate([[0], np.cumsum(arrays["lengths"])])
        clips = []
        for i, m in enumerate(meta["clips"]):
            a, b = offsets[i], offsets[i + 1]
            clips.append(Clip(name=m["name"], source=m["source"], license=m["license"], fps=m["fps"],
                              betas=arrays["betas"][i], style=m["style"], split=m["split"], mirrored=m["mirrored"],
                              quality=m["quality"], **{k: arrays[k][a:b] for k in cls._ARRAYS}))
        return cls(clips=clips, dropped=meta["dropped"], info=meta["info"])


def default_path() -> Path:
    return paths.cache_dir() / "corpus" / f"corpus-v{CORPUS_VERSION}.npz"


# -------------------------------------------------------------------- sources

@dataclass(frozen=True)
class ClipFile:
    path: Path
    source: str           # bandai | cmu
    group: str            # bandai | cmu_walk | cmu_interaction (the split is stratified by group)
    kind: str | None      # locomotion kind from the dataset's label, or None (from content)
    style: str
    interaction: bool


def find_clips(mocap: Path) -> list[ClipFile]:
    """Every usable BVH under the mocap folder, with what its dataset says about it."""
    mocap = Path(mocap)
    if not (mocap / "bandai").is_dir() and not (mocap / "cmu").is_dir():
        raise InputError(f"{mocap}: not a mocap folder (no bandai/ or cmu/ inside)")
    found = []
    for dataset in sorted((mocap / "bandai").glob("dataset-*")):
        contents = _label_lines(dataset / "cfg" / "content_label.txt", dataset.name)
        styles = _label_lines(dataset / "cfg" / "style_label.txt", dataset.name)
        for bvh in sorted((dataset / "data").glob("*.bvh")):
            label_file = bvh.with_suffix(".json")
            try:
                label = json.loads(label_file.read_text())
                content, style = contents[int(label["content"])], styles[int(label["style"])]
            except (OSError, ValueError, KeyError, IndexError) as error:
                raise InputError(f"{label_file}: unreadable label ({error})") from None
            if content not in BANDAI_CONTENT:
                continue
            if style not in STYLES:
                raise InputError(f"{label_file}: style {style!r} is not among the corpus STYLES")
            found.append(ClipFile(bvh, "bandai", "bandai", BANDAI_CONTENT[content], style, False))
    for bvh in sorted((mocap / "cmu" / "walk").glob("*.bvh")):
        found.append(ClipFile(bvh, "cmu", "cmu_walk", "walk", "none", False))
    for bvh in sorted((mocap / "cmu" / "interaction").glob("*.bvh")):
        found.append(ClipFile(bvh, "cmu", "cmu_interaction", None, "none", True))
    return found


def _label_lines(path: Path, dataset: str) -> list[str]:
    try:
        lines = [line.strip() for line in path.read_text().splitlines() if line.strip()]
    except OSError as error:
        raise InputError(f"{path}: cannot read ({error.strerror})") from None
    prefix = dataset + "_"
    return [line[len(prefix):] if line.startswith(prefix) else line for line in lines]


# -------------------------------------------------------------------- one clip

def process_clip(item: ClipFile, body: BodyModel, betas: np.ndarray) -> tuple[dict | None, str | None]:
    """Retarget, clean, measure and label one clip: (record, None) or (None, reason dropped)."""
    try:
        bvh = read_bvh(item.path)
        source = load_source_motion(bvh, body.rest_joints(betas)[:22], name=item.path.stem, fps=FPS)
    except DimosError as error:
        return None, f"unreadable: {error}"
    raw = retarget(source, body, betas)
    motion = clean_feet(raw, source, body)
    quality = measure(motion.joints, source, motion, body, betas)
    quality["foot_sliding_before_cm"] = foot_sliding(raw.joints, FPS, BODY_JOINT_NAMES, source.contacts)
    quality["lowest_foot_before_m"] = float(lowest_foot_height(raw.joints, BODY_JOINT_NAMES).min())
    quality["bone_error_before_deg"] = float(bone_errors(raw, source).mean())
    reason = gate(quality, motion.n_frames / FPS, interaction=item.interaction)
    if reason:
        return None, reason
    if item.interaction:
        labels = interaction_labels(motion.joints, FPS, feet_down=source.contacts.any(axis=1))
    else:
        labels = locomotion_labels(motion.joints, FPS, item.kind)
    record = dict(name=item.path.stem, source=item.source, group=item.group, license=LICENSES[item.source],
                  fps=FPS, betas=betas, trans=motion.trans, root_orient=motion.root_orient,
                  pose_body=motion.pose_body, joints=motion.joints, labels=labels, style=item.style,
                  quality=quality)
    return record, None


def measure(joints: np.ndarray, source, motion, body: BodyModel, betas: np.ndarray) -> dict:
    """The per-clip quality numbers (floats, JSON-ready)."""
    q = motion_quality(joints, FPS, BODY_JOINT_NAMES, contacts=source.contacts)
    errors = bone_errors(motion, source)
    heights = rest_floor_heights(body, betas)
    planted = np.array([heights[n] for n in ("left_ankle", "right_ankle", "left_foot", "right_foot")])
    feet = joints[:, [7, 8, 10, 11], 2] - planted
    # Feet in the air count as flight only while the pelvis is up at standing height (or above):
    # a person perched on a high stool has both feet off the floor too, with the pelvis lowered.
    pelvis_z = joints[:, 0, 2]
    supported = source.contacts.any(axis=1)
    standing = np.median(pelvis_z[supported]) if supported.any() else np.median(pelvis_z)
    airborne = (feet > 0.10).all(axis=1) & (pelvis_z > standing - 0.05)
    longest, run = 0, 0
    for flag in airborne:
        run = run + 1 if flag else 0
        longest = max(longest, run)
    return {
        "bone_error_deg": float(errors.mean()),
        "bone_error_p95_deg": float(np.percentile(errors, 95)),
        "foot_sliding_cm": q["foot_sliding_cm"],
        "lowest_foot_m": q["lowest_foot_m"],
        "foot_below_planted_m": float(min(feet.min(), 0.0)),
        "contact_score": q["contact_score"],
        "contact_fraction": q["contact_fraction"],
        "longest_flight_s": longest / FPS,
        "source_unit": source.unit,
        "source_up": source.up_axis,
        "source_skeleton": source.skeleton,
        "source_leg_m": source.leg_length,
    }


def gate(q: dict, duration: float, interaction: bool = False) -> str | None:
    """Why a clip is dropped, or None. Interaction clips may have both feet off the floor (on a
    stool's rail, or lying) and are not tested for flight or contact score."""
    if duration < MIN_DURATION_S:
        return f"too short ({duration:.2f} s)"
    if not interaction and q["longest_flight_s"] > MAX_FLIGHT_S:
        return f"both feet off the floor for {q['longest_flight_s']:.2f} s (a jump; no label for it)"
    if q["bone_error_deg"] > MAX_BONE_ERROR_DEG:
        return f"bone-direction error {q['bone_error_deg']:.1f} deg > {MAX_BONE_ERROR_DEG}"
    if q["foot_sliding_cm"] > MAX_FOOT_SLIDING_CM:
        return f"foot sliding {q['foot_sliding_cm']:.2f} cm/contact frame > {MAX_FOOT_SLIDING_CM}"
    if q["foot_below_planted_m"] < MIN_LOWEST_FOOT_M:
        return f"foot {-q['foot_below_planted_m'] * 100:.1f} cm under the floor"
    if not interaction and q["contact_score"] < MIN_CONTACT_SCORE:
        return f"contact score {q['contact_score']:.2f} < {MIN_CONTACT_SCORE}"
    return None


def mirrored_record(record: dict, body: BodyModel) -> dict:
    root, pose, trans, _ = mirror_parameters(body, record["root_orient"], record["pose_body"], record["trans"],
                                             record["betas"])
    joints = forward_kinematics(body, root, pose, trans, record["betas"]).positions
    out = dict(record)
    out.update(name=record["name"] + "_mirror", root_orient=root, pose_body=pose, trans=trans, joints=joints,
               labels=mirror_labels(record["labels"]))
    return out


def assign_splits(records: list[dict], seed: int = SEED, val_fraction: float = VAL_FRACTION) -> dict[str, str]:
    """Clip name -> split. Per group (Bandai, CMU walk, CMU interaction) a fixed share of clips,
    chosen by a seeded shuffle of the sorted names, goes to validation (at least one where a
    group has five or more clips)."""
    rng = np.random.default_rng(seed)
    split = {}
    for group in sorted({r["group"] for r in records}):
        names = sorted(r["name"] for r in records if r["group"] == group)
        order = rng.permutation(len(names))
        n_val = int(round(val_fraction * len(names)))
        if len(names) >= 5:
            n_val = max(n_val, 1)
        for rank, i in enumerate(order):
            split[names[i]] = "val" if rank < n_val else "train"
    return split


# -------------------------------------------------------------------- build

def build_corpus(mocap: str | Path | None = None, limit: int | None = None, progress: bool = True) -> Corpus:
    """Build the corpus from a mocap folder (default core.paths.mocap_dir()). `limit` takes
    the first N clips of each group (for quick builds)."""
    from tqdm import tqdm

    mocap = Path(mocap) if mocap else paths.mocap_dir()
    items = find_clips(mocap)
    if limit is not None:
        items = [it for g in ("bandai", "cmu_walk", "cmu_interaction") for it in [i for i in items if i.group == g][:limit]]
    body = BodyModel.load()
    betas = np.zeros(10)
    started = time.perf_counter()
    records, dropped = [], []
    for item in tqdm(items, desc="retargeting mocap", unit="clip", disable=not progress):
        record, reason = process_clip(item, body, betas)
        if record is None:
            dropped.append({"name": item.path.stem, "source": item.source, "reason": reason})
        else:
            records.append(record)
    split = assign_splits(records)
    clips = []
    for record in records:
        for rec, mirrored in ((record, False), (mirrored_record(record, body), True)):
            clips.append(Clip(name=rec["name"], source=rec["source"], license=rec["license"], fps=rec["fps"],
                              betas=rec["betas"], trans=rec["trans"], root_orient=rec["root_orient"],
                              pose_body=rec["pose_body"], joints=rec["joints"], labels=rec["labels"],
                              style=rec["style"], split=split[record["name"]], mirrored=mirrored,
                              quality=rec["quality"]))
    info = {"version": CORPUS_VERSION, "fps": FPS, "seed": SEED, "betas": "neutral (zeros)",
            "clips_found": len(items), "clips_kept": len(records), "clips_dropped": len(dropped),
            "limit": limit, "build_seconds": round(time.perf_counter() - started, 1),
            "body": body.source, "fingerprint": _fingerprint(clips)}
    return Corpus(clips=clips, dropped=dropped, info=info)


def _fingerprint(clips: list[Clip]) -> str:
    """A hash of every array and label of the corpus (equal for equal builds)."""
    h = hashlib.sha256()
    for c in clips:
        h.update(c.name.encode())
        for key in ("trans", "root_orient", "pose_body", "joints"):
            h.update(np.round(getattr(c, key), 6).tobytes())
        h.update(c.labels.tobytes())
        h.update(c.split.encode())
    return h.hexdigest()[:16]


def load_or_build_corpus(mocap: str | Path | None = None, path: str | Path | None = None) -> Corpus:
    """The cached corpus at `path` (default default_path()), built first if it is not there."""
    path = Path(path) if path else default_path()
    if path.is_file():
        try:
            return Corpus.load(path)
        except InputError:
            pass  # an old or broken cache is rebuilt
    corpus = build_corpus(mocap)
    corpus.save(path)
    return corpus


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m core.mocap.corpus", description="Build the SMPL-X mocap corpus.")
    sub = parser.add_subparsers(dest="command", required=True)
    build = sub.add_parser("build", help="retarget every clip of the mocap folder into the corpus cache file")
    build.add_argument("--mocap", default=None, help="mocap folder (default: core.paths.mocap_dir())")
    build.add_argument("--out", default=None, help="corpus file (default: <cache>/corpus/corpus-v1.npz)")
    build.add_argument("--limit", type=int, default=None, help="only the first N clips of each group")
    export = sub.add_parser("export", help="write one corpus clip as an AMASS-style SMPL-X .npz (for Blender)")
    export.add_argument("clip", help="clip name, e.g. dataset-2_walk_normal_001 (add --mirrored for its mirror)")
    export.add_argument("--out", required=True, help="the .npz to write")
    export.add_argument("--mirrored", action="store_true", help="the left-right mirrored copy")
    export.add_argument("--corpus", default=None, help="corpus file (default: built or loaded from the cache)")
    export.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"),
                        help="move the clip so its first frame stands here (metres)")
    export.add_argument("--heading", type=float, default=90.0,
                        help="with --start: direction of the first frame, degrees counter-clockwise from +x")
    export.add_argument("--seconds", type=float, default=None, help="keep only the first SECONDS")
    args = parser.parse_args(argv)
    if args.command == "export":
        return _export_clip(args)
    try:
        corpus = build_corpus(args.mocap, args.limit)
        out = corpus.save(args.out or default_path())
    except DimosError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted; nothing written", file=sys.stderr)
        return 130
    minutes = sum(c.duration for c in corpus.clips if not c.mirrored) / 60
    print(f"{out}: {corpus.info['clips_kept']} clips kept ({minutes:.1f} min, x2 with mirrors), "
          f"{corpus.info['clips_dropped']} dropped, {corpus.info['build_seconds']} s")
    for d in corpus.dropped:
        print(f"  dropped {d['name']}: {d['reason']}")
    return 0


def clip_motion(clip: Clip):
    """A corpus clip as a core.body Motion (what AMASS-style files and the Blender bake read)."""
    from core.body.motion_io import Motion
    return Motion(trans=np.asarray(clip.trans, np.float64), root_orient=np.asarray(clip.root_orient, np.float64),
                  pose_body=np.asarray(clip.pose_body, np.float64), betas=np.asarray(clip.betas, np.float64),
                  fps=float(clip.fps), extras={"source_clip": np.array(clip.name), "license": np.array(clip.license)})


def _export_clip(args) -> int:
    from core.body.motion_io import save_motion
    try:
        corpus = Corpus.load(args.corpus) if args.corpus else load_or_build_corpus()
        matches = [c for c in corpus.clips if c.name == args.clip and c.mirrored == args.mirrored]
        if not matches:
            close = sorted({c.name for c in corpus.clips if args.clip.split("_")[0] in c.name})[:5]
            raise InputError(f"the corpus has no clip named '{args.clip}'"
                             f"{' (mirrored)' if args.mirrored else ''}; similar names: {', '.join(close) or 'none'}")
        motion = clip_motion(matches[0])
        if args.seconds is not None:
            if args.seconds <= 0:
                raise InputError(f"--seconds must be positive, got {args.seconds}")
            motion = motion.slice(0, int(round(args.seconds * motion.fps)) + 1)
        if args.start is not None:
            from core.body.model import BodyModel
            from core.body.placement import place_motion
            motion = place_motion(BodyModel.load(), motion, args.start, np.radians(args.heading))
        out = save_motion(motion, args.out)
    except DimosError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"{out}: {motion.num_frames} frames at {motion.fps:g} fps ({matches[0].license})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
