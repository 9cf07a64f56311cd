"""Pictures of a retargeted clip for a person to check: the source skeleton and the SMPL-X
skeleton side by side, seen from the body's side and from its front, with the floor.

    python -m core.mocap.contact_sheet CLIP --out sheet.png   (a grid of frames)
    python -m core.mocap.contact_sheet CLIP --out clip.gif    (an animation)

CLIP is a BVH path or a clip name found under the mocap folder (e.g. 75_17). Views are drawn
in each frame's own body frame (forward, left, up), so knees should bend forward in the side
view, elbows never bend backward, soles touch the line, and a sit lowers the pelvis to seat
height. Planted feet are drawn as filled dots.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from core import paths  # noqa: E402
from core.body.model import BodyModel  # noqa: E402
from core.body.skeleton import BODY_JOINT_NAMES, BODY_PARENTS  # noqa: E402
from core.errors import DimosError, InputError  # noqa: E402
from core.mocap.bvh import read_bvh  # noqa: E402
from core.mocap.feet import FOOT_INDICES, clean_feet  # noqa: E402
from core.mocap.retarget import J, retarget  # noqa: E402
from core.mocap.skeletons import SKELETONS  # noqa: E402
from core.mocap.source import SourceMotion, load_source_motion  # noqa: E402

LEFT = {i for i, n in enumerate(BODY_JOINT_NAMES) if n.startswith("left_")}


def find_clip(clip: str, mocap: Path | None = None) -> Path:
    path = Path(clip)
    if path.suffix.lower() == ".bvh" and path.is_file():
        return path
    mocap = Path(mocap) if mocap else paths.mocap_dir()
    found = sorted(mocap.rglob(f"{path.stem}.bvh"))
    if not found:
        raise InputError(f"clip {clip!r}: no such BVH file, nor {path.stem}.bvh under {mocap}")
    return found[0]


def body_frames(joints: np.ndarray) -> np.ndarray:
    """Per frame (T, 3, 3) rows: forward, left, up, from the hip line (heading only)."""
    left = joints[:, J["left_hip"]] - joints[:, J["right_hip"]]
    left[:, 2] = 0
    left /= np.maximum(np.linalg.norm(left, axis=-1, keepdims=True), 1e-9)
    up = np.broadcast_to([0.0, 0.0, 1.0], left.shape)
    forward = np.cross(left, up)
    return np.stack([forward, left, up], axis=1)


def _draw(ax, points, parents, colour_left, colour_right, left_set, offset, view, planted=(), keep=None):
    """One skeleton in a 2-D view: view 0 = side (forward, up), 1 = front (left, up)."""
    horizontal = points[:, view] + offset
    for j, p in enumerate(parents):
        if p < 0 or (keep is not None and (j not in keep or p not in keep)):
            continue
        colour = colour_left if j in left_set else colour_right
        ax.plot([horizontal[p], horizontal[j]], [points[p, 2], points[j, 2]], color=colour, lw=2)
    for j in planted:
        ax.plot(horizontal[j], points[j, 2], "o", color="black", ms=4)


def source_left_side(source: SourceMotion) -> set[int]:
    """Source joints on the body's left: below the joints mapped to SMPL-X's left hip and collar."""
    skeleton = next(s for s in SKELETONS if s.name == source.skeleton)
    left = {source.joint_names.index(skeleton.joints[n]) for n in ("left_hip", "left_collar")}
    for j, p in enumerate(source.parents):  # parents come first
        if p in left:
            left.add(j)
    return left


def render(source: SourceMotion, joints: np.ndarray, frames: list[int], title: str):
    """A figure: for each frame, side view (top) and front view (bottom); source left, SMPL-X right."""
    frames_rot = body_frames(joints)
    src_left = source_left_side(source)
    # Bones above the pelvis joint (Bandai's joint_Root, fixed at the origin) are not body.
    keep = {source.joint_names.index(next(s for s in SKELETONS if s.name == source.skeleton).joints["pelvis"])}
    for j, p in enumerate(source.parents):
        if p in keep:
            keep.add(j)
    fig, axes = plt.subplots(2, len(frames), figsize=(2.6 * len(frames), 5.6), squeeze=False)
    for col, t in enumerate(frames):
        centre = joints[t, J["pelvis"]] * np.array([1, 1, 0])
        src_centre = source.targets[t, J["pelvis"]] * np.array([1, 1, 0])
        smplx_local = (joints[t] - centre) @ frames_rot[t].T
        src_local = (source.positions[t] - src_centre) @ frames_rot[t].T
        smplx_local[:, 2] = joints[t, :, 2]
        src_local[:, 2] = source.positions[t, :, 2]
        planted = [FOOT_INDICES[k] for k in range(4) if source.contacts[t, k]]
        for row in range(2):
            ax = axes[row, col]
            _draw(ax, src_local, source.parents, "tab:orange", "tab:gray", src_left, -0.5, row, keep=keep)
            _draw(ax, smplx_local, BODY_PARENTS, "tab:blue", "tab:green", LEFT, 0.5, row, planted)
            ax.axhline(0.0, color="saddlebrown", lw=1)
            ax.set_xlim(-1.2, 1.2)
            ax.set_ylim(-0.1, 2.0)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([] if col else [0, 0.5, 1.0, 1.5])
            if row == 0:
                ax.set_title(f"{t / source.fps:.1f} s  pelvis {joints[t, 0, 2]:.2f} m", fontsize=8)
        axes[0, 0].set_ylabel("side view (m)", fontsize=8)
        axes[1, 0].set_ylabel("front view (m)", fontsize=8)
    fig.suptitle(f"{title}: source (left, orange = its left side) and SMPL-X (right, blue = left)", fontsize=9)
    fig.tight_layout()
    return fig


def retargeted_clip(path: Path, body: BodyModel):
    source = load_source_motion(read_bvh(path), body.rest_joints()[:22], name=path.stem)
    motion = clean_feet(retarget(source, body), source, body)
    return source, motion


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m core.mocap.contact_sheet", description=__doc__.split("\n\n")[0])
    parser.add_argument("clip", help="BVH path or clip name under the mocap folder")
    parser.add_argument("--out", required=True, help="output .png (contact sheet) or .gif (animation)")
    parser.add_argument("--mocap", default=None, help="mocap folder (default: core.paths.mocap_dir())")
    parser.add_argument("--frames", type=int, default=6, help="frames on the sheet (PNG)")
    parser.add_argument("--start", type=float, default=None, help="first time shown, seconds")
    parser.add_argument("--end", type=float, default=None, help="last time shown, seconds")
    parser.add_argument("--dpi", type=int, default=64, help="resolution of the PNG")
    args = parser.parse_args(argv)
    try:
        path = find_clip(args.clip, args.mocap)
        body = BodyModel.load()
        source, motion = retargeted_clip(path, body)
        last = motion.n_frames - 1
        first = 0 if args.start is None else int(np.clip(args.start * source.fps, 0, last))
        final = last if args.end is None else int(np.clip(args.end * source.fps, first, last))
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        if out.suffix.lower() == ".gif":
            _write_gif(source, motion.joints, range(first, final + 1, 2), out, path.stem)
        elif out.suffix.lower() == ".png":
            frames = np.linspace(first, final, args.frames).round().astype(int).tolist()
            fig = render(source, motion.joints, frames, path.stem)
            fig.savefig(out, dpi=args.dpi)
            plt.close(fig)
        else:
            raise InputError(f"--out {out}: expected a .png or .gif file name")
    except DimosError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(out)
    return 0


def _write_gif(source: SourceMotion, joints: np.ndarray, frames, out: Path, title: str) -> None:
    from PIL import Image

    images = []
    for t in frames:
        fig = render(source, joints, [t], title)
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3]))
        plt.close(fig)
    images[0].save(out, save_all=True, append_images=images[1:], duration=int(2000 / source.fps), loop=0)


if __name__ == "__main__":
    sys.exit(main())
