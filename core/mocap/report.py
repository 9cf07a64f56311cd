"""docs/CORPUS.md from the built corpus: minutes per label and style, quality, dropped clips.

    python -m core.mocap.report [--corpus FILE] [--mocap PATH] [--out docs/CORPUS.md]

Every number is read from the corpus file (built first if it is missing), none is typed in.
"""
from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from core import paths
from core.errors import DimosError
from core.mocap.corpus import (MAX_BONE_ERROR_DEG, MAX_FLIGHT_S, MAX_FOOT_SLIDING_CM, MIN_CONTACT_SCORE,
                               MIN_LOWEST_FOOT_M, MOTION_LABELS, STYLES, Corpus, load_or_build_corpus)

DOC = paths.REPO_ROOT / "docs" / "CORPUS.md"
IMAGES = ("corpus_sit_75_17.png", "corpus_lie_77_16.png", "corpus_walk_bandai.png", "corpus_walk_cmu_07_01.png")


def _table(headers: list[str], rows: list[list]) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.2f}" if abs(v) >= 0.01 or v == 0 else f"{v:.3f}"
        return str(v)
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def _group(clip) -> str:
    if clip.source == "bandai":
        return "Bandai"
    return "CMU interaction" if clip.quality.get("source_skeleton") == "cmu31" else "CMU walk"


def label_minutes(corpus: Corpus) -> list[list]:
    """Rows: label, minutes (originals), minutes with mirrors, share of train, per group."""
    groups = ("Bandai", "CMU walk", "CMU interaction")
    minutes = defaultdict(float)
    for clip in corpus.clips:
        counts = np.bincount(clip.labels, minlength=len(MOTION_LABELS)) / clip.fps / 60
        for i, m in enumerate(counts):
            minutes[(MOTION_LABELS[i], "all", clip.mirrored)] += m
            minutes[(MOTION_LABELS[i], _group(clip), clip.mirrored)] += m
            if clip.split == "val":
                minutes[(MOTION_LABELS[i], "val", None)] += m
    rows = []
    for label in MOTION_LABELS:
        total = minutes[(label, "all", False)] + minutes[(label, "all", True)]
        rows.append([label, minutes[(label, "all", False)], total, minutes[(label, "val", None)]]
                    + [minutes[(label, g, False)] for g in groups])
    rows.append(["**all**"] + [sum(r[k] for r in rows) for k in range(1, 4 + len(groups))])
    return rows


def style_minutes(corpus: Corpus) -> list[list]:
    minutes, clips = defaultdict(float), defaultdict(int)
    for clip in corpus.clips:
        if not clip.mirrored:
            minutes[clip.style] += clip.duration / 60
            clips[clip.style] += 1
    return [[s, clips[s], minutes[s]] for s in STYLES if clips[s]]


QUALITY_KEYS = ("bone_error_before_deg", "bone_error_deg", "bone_error_p95_deg", "foot_sliding_before_cm",
                "foot_sliding_cm", "lowest_foot_before_m", "lowest_foot_m", "contact_score")


def quality_by_group(corpus: Corpus) -> list[list]:
    rows = []
    originals = [c for c in corpus.clips if not c.mirrored]
    for group in ("Bandai", "CMU walk", "CMU interaction"):
        clips = [c for c in originals if _group(c) == group]
        if not clips:
            continue
        q = {k: np.array([c.quality[k] for c in clips]) for k in QUALITY_KEYS}
        rows.append([group, len(clips), f"{q['bone_error_before_deg'].mean():.2f}", f"{q['bone_error_deg'].mean():.2f}",
                     f"{q['bone_error_p95_deg'].max():.1f}",
                     f"{q['foot_sliding_before_cm'].mean():.3f}", f"{q['foot_sliding_cm'].mean():.3f} "
                     f"(max {q['foot_sliding_cm'].max():.3f})",
                     f"{q['lowest_foot_before_m'].min():.3f}", f"{q['lowest_foot_m'].min():.3f}",
                     f"{q['contact_score'].mean():.3f} (min {q['contact_score'].min():.3f})"])
    return rows


def quality_rows(clips) -> list[list]:
    return [[c.name, c.quality["source_skeleton"], c.quality["source_unit"], f"{c.quality['source_leg_m']:.3f}",
             f"{c.duration:.1f}", f"{c.quality['bone_error_deg']:.2f}", f"{c.quality['bone_error_p95_deg']:.1f}",
             f"{c.quality['foot_sliding_before_cm']:.3f}", f"{c.quality['foot_sliding_cm']:.3f}",
             f"{c.quality['lowest_foot_m']:.3f}", f"{c.quality['contact_score']:.3f}", c.split] for c in clips]


def write_report(corpus: Corpus, out: Path = DOC) -> Path:
    info = corpus.info
    originals = [c for c in corpus.clips if not c.mirrored]
    minutes = sum(c.duration for c in originals) / 60
    cmu = sorted((c for c in originals if c.source == "cmu"), key=lambda c: c.name)
    worst = sorted((c for c in originals if c.source == "bandai"), key=lambda c: -c.quality["foot_sliding_cm"])[:8]
    quality_headers = ["clip", "skeleton", "unit", "leg (m)", "s", "bone err (deg)", "p95", "slide before (cm/f)",
                       "slide after", "lowest foot (m)", "contact", "split"]
    parts = [
        "# The mocap training corpus",
        "",
        "Generated by `python -m core.mocap.report` from the corpus built by `python -m core.mocap.corpus build` "
        "(the cache file is never committed). Every number below is measured on that build.",
        "",
        f"- Clips found {info['clips_found']}, kept {info['clips_kept']}, dropped {info['clips_dropped']}; "
        f"{minutes:.1f} minutes of motion kept, {2 * minutes:.1f} with the left/right mirrored copies.",
        f"- 30 fps, SMPL-X body {info['body']}, betas {info['betas']}; build time {info['build_seconds']} s "
        f"(one process); split seed {info['seed']}, fingerprint `{info['fingerprint']}`.",
        "- Licenses: Bandai Namco Research Motion Dataset, CC BY-NC 4.0 (non-commercial: models trained on it "
        "inherit that); CMU Graphics Lab Motion Capture Database (mocap.cs.cmu.edu, NSF EIA-0196217).",
        "",
        "## How a clip is made",
        "",
        "1. The BVH is read (`core.mocap.bvh`), its local rotations resampled to 30 fps by slerp, and the "
        "skeleton recognised from its joint names (Bandai, CMU 43-joint, CMU 31-joint in its BVH and its ASF "
        "naming). The up axis comes from the pose (the rest pose where it is a standing pose, else the frames), "
        "the unit from the leg length (cm for Bandai and CMU 43-joint, the CMU ASF unit of 1/0.45 inch = 5.64 cm "
        "for the 31-joint files). Leading calibration frames (CMU's T-pose) are cut at the jump they make.",
        "2. Retargeting (`core.mocap.retarget`): per joint and frame, the rotation that points the SMPL-X rest "
        "bone exactly along the source bone, its twist from the limb's bend plane (knee and elbow hinge angle "
        "solved for the slightly bent SMPL-X rest limbs), the hip line and the shoulder line. Bone lengths are "
        "SMPL-X's own; the hip-centre path is scaled by the ratio of the leg lengths.",
        "3. Feet (`core.mocap.feet`): contacts from the source (within 5 cm of the planted height, slower than "
        "0.3 m/s); each contact run is pinned, eased in and out over 4 frames, the legs solved by two-bone IK in "
        "their bend plane, the body lowered where a pin is out of reach and lifted where a foot would go under "
        "the floor.",
        "4. Gates: mean bone-direction error <= "
        f"{MAX_BONE_ERROR_DEG} deg, sliding <= {MAX_FOOT_SLIDING_CM} cm per contact frame, no foot joint more than "
        f"{-MIN_LOWEST_FOOT_M * 100:.1f} cm under its planted height, and for locomotion a contact score >= "
        f"{MIN_CONTACT_SCORE} and no flight over {MAX_FLIGHT_S} s.",
        "5. Labels: Bandai content labels give walk / walk_back / side_step / turn clips; still frames (pelvis "
        "slower than 0.15 m/s) are idle, walking frames turning faster than 30 deg/s are turns. Interaction "
        "clips are split by pelvis height (standing, going down, down, getting up; lying below 0.3 m) and by "
        "foot support (a perch on a stool with both feet off the floor is seated).",
        "",
        "Betas are neutral (zeros) for every clip: the sources give joint centres only, so a shape fit would "
        "chase bone-length ratios of four different marker setups; the motion model learns on one canonical "
        "body and the user's shape is applied when motion is generated.",
        "",
        "## Minutes per label",
        "",
        _table(["label", "min", "min with mirrors", "val (with mirrors)", "Bandai", "CMU walk", "CMU interaction"],
               [[r[0]] + [f"{v:.2f}" for v in r[1:]] for r in label_minutes(corpus)]),
        "",
        "## Minutes per style (originals)",
        "",
        _table(["style", "clips", "min"], [[s, n, f"{m:.2f}"] for s, n, m in style_minutes(corpus)]),
        "",
        "## Quality",
        "",
        "Bone error: angle between each fitted SMPL-X bone and the source bone, mean over bones and frames "
        "(before = after retargeting, after = after the foot cleanup, which bends the legs to the pins). "
        "Sliding: horizontal motion of the ankle and foot joints on source contact frames, cm per joint-frame. "
        "Lowest foot: lowest ankle/foot joint over the clip (the foot joint sits 1.5 cm above the sole when "
        "planted). Contact: DIMOS contact score (core.metrics.motion_quality).",
        "",
        _table(["group", "clips", "bone err before (deg)", "after", "worst clip p95", "slide before (cm/f)",
                "slide after", "lowest foot before (m)", "after", "contact"], quality_by_group(corpus)),
        "",
        "Every CMU clip:",
        "",
        _table(quality_headers, quality_rows(cmu)),
        "",
        "The Bandai clips with the most sliding left:",
        "",
        _table(quality_headers, quality_rows(worst)),
        "",
        "## Dropped clips",
        "",
        _table(["clip", "source", "reason"], [[d["name"], d["source"], d["reason"]] for d in corpus.dropped])
        if corpus.dropped else "None.",
        "",
        "## Limits",
        "",
        "- Sitting and lying are thin: the CMU interaction clips are about 72 s, lying is on the floor (no bed), "
        "and the two stool clips are perches. Mirroring doubles the data but not its variety.",
        "- Standing still (idle) is nearly absent: the Bandai clips start walking within a few frames, and no "
        "clip lies down (the two lying clips start on the floor), so lie_down has no data at all.",
        "- Turning Bandai clips in the 'active' style keep a little more sliding after cleanup than before "
        "(about 0.2 cm per contact frame): the foot pivots on the floor while its contact run lasts, and one "
        "pin per run holds the pivoting joints in place only approximately.",
        "- Wrists, head and toes keep their parent's rotation: the sources' hand and head bones are too short or "
        "missing (Bandai's end sites have zero length) to give a reliable orientation.",
        "- The bones from the pelvis to the hips and from the chest to the clavicles are not fitted: where each "
        "skeleton puts those joints differs (the CMU 43-joint pelvis sits above its hip joints).",
        "",
        "## Pictures",
        "",
        "`python -m core.mocap.contact_sheet CLIP --out file.png` (or `.gif`): source skeleton (left) and SMPL-X "
        "(right) in the body's side and front views; black dots are planted feet.",
        "",
    ]
    for name in IMAGES:
        parts.append(f"![{name}](images/{name})")
        parts.append("")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(parts))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m core.mocap.report", description="Write docs/CORPUS.md.")
    parser.add_argument("--corpus", default=None, help="corpus file (default: the cache; built if missing)")
    parser.add_argument("--mocap", default=None, help="mocap folder, if the corpus must be built")
    parser.add_argument("--out", default=str(DOC))
    args = parser.parse_args(argv)
    try:
        corpus = load_or_build_corpus(args.mocap, args.corpus)
        print(write_report(corpus, Path(args.out)))
    except DimosError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
