"""BVH motion-capture files: reading any hierarchy and forward kinematics.

A BVH file has a HIERARCHY (joints with an OFFSET from their parent, a CHANNELS list and
optional End Sites) and a MOTION block (one line of channel values per frame). Conventions
this reader follows, as the common exporters (CMU, Bandai Namco, MotionBuilder) write them:

- Rotation channels compose in the order they are listed, as intrinsic rotations:
  ``CHANNELS 3 Zrotation Xrotation Yrotation`` gives ``R = Rz @ Rx @ Ry``, angles in degrees,
  and a point in the child frame maps to the parent frame as ``p_parent = R @ p + t``.
- A joint with position channels uses those values as its translation *instead of* its
  OFFSET (the OFFSET is then only the rest pose); a joint without them uses its OFFSET.
- Positions stay in the file's own unit and axes; converting them is the retargeter's job,
  because the unit can only be judged from the skeleton's size.

Parsing the motion block is vectorised (one split per line, one float conversion of all
values), so a two-minute 120 fps file reads in a fraction of a second.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core.body import rotations
from core.body.rotations import euler_to_matrix
from core.errors import InputError

_ROTATION_CHANNELS = {"Xrotation": 0, "Yrotation": 1, "Zrotation": 2}
_POSITION_CHANNELS = {"Xposition": 0, "Yposition": 1, "Zposition": 2}


@dataclass
class Bvh:
    """One BVH file: skeleton, channel layout and raw channel values (file units, degrees).

    End Sites are joints too (``is_end_site``), named ``<parent>_end``, so that a leaf bone
    (head, toes) has a direction; they carry no channels.
    """

    path: str
    joint_names: list[str]
    parents: np.ndarray            # (J,) index of the parent joint, -1 for the root
    offsets: np.ndarray            # (J, 3) rest offset from the parent, file units
    channels: list[tuple[str, ...]]  # per joint, channel names as listed in the file
    is_end_site: np.ndarray        # (J,) bool
    frame_time: float              # seconds per frame
    values: np.ndarray             # (F, C) every channel of every frame
    channel_start: np.ndarray = field(default=None)  # (J,) first column of each joint

    def __post_init__(self):
        if self.channel_start is None:
            counts = np.array([len(c) for c in self.channels], dtype=np.int64)
            self.channel_start = np.concatenate([[0], np.cumsum(counts)[:-1]])

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time

    @property
    def n_frames(self) -> int:
        return int(self.values.shape[0])

    def index(self, name: str) -> int:
        """Index of a joint by name (InputError naming the file if absent)."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise InputError(f"{self.path}: no joint named {name!r} in the hierarchy") from None

    def children(self, joint: int) -> list[int]:
        return [int(j) for j in np.flatnonzero(self.parents == joint)]

    def local_transforms(self, frames: slice | np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per-frame local rotations (F, J, 3, 3) and translations (F, J, 3) of every joint."""
        values = self.values if frames is None else self.values[frames]
        n = values.shape[0]
        n_joints = len(self.joint_names)
        rot = np.broadcast_to(np.eye(3), (n, n_joints, 3, 3)).copy()
        trans = np.broadcast_to(self.offsets, (n, n_joints, 3)).copy()
        for j, names in enumerate(self.channels):
            start = int(self.channel_start[j])
            order, columns = "", []
            for k, name in enumerate(names):
                if name in _POSITION_CHANNELS:
                    trans[:, j, _POSITION_CHANNELS[name]] = values[:, start + k]
                else:
                    order += name[0]
                    columns.append(values[:, start + k])
            if order:
                # Fewer than three rotation channels: the missing axes turn by 0, which is
                # the identity wherever it is put in the order.
                missing = [axis for axis in "XYZ" if axis not in order]
                angles = np.stack(columns + [np.zeros(n)] * len(missing), axis=-1)
                rot[:, j] = euler_to_matrix(angles, order + "".join(missing), degrees=True)
        return rot, trans

    def forward_kinematics(self, frames: slice | np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Global joint positions (F, J, 3) in file units and global rotations (F, J, 3, 3)."""
        return chain_transforms(self.parents, *self.local_transforms(frames))

    def resampled_kinematics(self, fps: float) -> tuple[np.ndarray, np.ndarray]:
        """Global positions and rotations at `fps`, from local rotations interpolated by slerp
        and translations linearly (frames at 0, 1/fps, ... up to the clip's last frame)."""
        local_rot, local_trans = self.local_transforms()
        source_times = np.arange(self.n_frames) * self.frame_time
        # A frame time written with few digits (0.0333333) must not lose the last frame.
        target_times = np.arange(int(np.floor(source_times[-1] * fps + 1e-3)) + 1) / fps
        if len(target_times) == len(source_times) and np.allclose(target_times, source_times, atol=1e-6):
            return chain_transforms(self.parents, local_rot, local_trans)
        quats = rotations.resample_quaternions(rotations.matrix_to_quaternion(local_rot), source_times, target_times)
        trans = np.stack([np.interp(target_times, source_times, local_trans[:, j, k])
                          for j in range(local_trans.shape[1]) for k in range(3)], axis=-1)
        trans = trans.reshape(len(target_times), local_trans.shape[1], 3)
        return chain_transforms(self.parents, rotations.quaternion_to_matrix(quats), trans)

    def rest_positions(self) -> np.ndarray:
        """Global joint positions (J, 3) of the rest pose (offsets only, no channels)."""
        pos = np.zeros((len(self.joint_names), 3))
        for j, p in enumerate(self.parents):
            pos[j] = self.offsets[j] if p < 0 else pos[p] + self.offsets[j]
        return pos


def chain_transforms(parents: np.ndarray, local_rot: np.ndarray, local_trans: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Global positions (F, J, 3) and rotations (F, J, 3, 3) from local transforms; parents
    must precede their children (as in every BVH hierarchy, written depth first)."""
    glob_rot = np.empty_like(local_rot)
    glob_pos = np.empty_like(local_trans)
    for j, p in enumerate(parents):
        if p < 0:
            glob_rot[:, j] = local_rot[:, j]
            glob_pos[:, j] = local_trans[:, j]
        else:
            glob_rot[:, j] = glob_rot[:, p] @ local_rot[:, j]
            glob_pos[:, j] = glob_pos[:, p] + np.einsum("fab,fb->fa", glob_rot[:, p], local_trans[:, j])
    return glob_pos, glob_rot


class _Tokens:
    """Whitespace tokens of the HIERARCHY block with their 1-based line numbers."""

    def __init__(self, path: str, lines: list[str]):
        self.path = path
        self.items = [(tok, n + 1) for n, line in enumerate(lines) for tok in line.split()]
        self.pos = 0

    def next(self, what: str) -> tuple[str, int]:
        if self.pos >= len(self.items):
            last = self.items[-1][1] if self.items else 1
            raise InputError(f"{self.path}, line {last}: file ends where {what} was expected")
        item = self.items[self.pos]
        self.pos += 1
        return item

    def expect(self, word: str) -> int:
        tok, line = self.next(repr(word))
        if tok != word:
            raise InputError(f"{self.path}, line {line}: expected {word!r}, found {tok!r}")
        return line

    def number(self, what: str) -> float:
        tok, line = self.next(what)
        try:
            return float(tok)
        except ValueError:
            raise InputError(f"{self.path}, line {line}: {what} must be a number, found {tok!r}") from None


def read_bvh(path: str | Path) -> Bvh:
    """Read a BVH file (LF or CRLF line ends). Malformed files raise InputError naming the
    file and the line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        raise InputError(f"{path}: cannot read the BVH file ({error.strerror or error})") from None
    return parse_bvh(text, str(path))


def parse_bvh(text: str, name: str = "<bvh>") -> Bvh:
    """Parse BVH text; `name` is used in error messages."""
    lines = text.splitlines()  # handles \n, \r\n and \r alike
    motion_line = next((i for i, line in enumerate(lines) if line.strip().upper().startswith("MOTION")), None)
    if motion_line is None:
        raise InputError(f"{name}: no MOTION section (is this a BVH file?)")
    tokens = _Tokens(name, lines[:motion_line])
    tok, line = tokens.next("'HIERARCHY'")
    if tok.upper() != "HIERARCHY":
        raise InputError(f"{name}, line {line}: expected 'HIERARCHY' at the start, found {tok!r}")

    joint_names: list[str] = []
    parents: list[int] = []
    offsets: list[list[float]] = []
    channels: list[tuple[str, ...]] = []
    end_site: list[bool] = []

    def parse_joint(parent: int, is_end: bool, joint_name: str) -> None:
        index = len(joint_names)
        joint_names.append(joint_name)
        parents.append(parent)
        end_site.append(is_end)
        tokens.expect("{")
        tokens.expect("OFFSET")
        offsets.append([tokens.number("OFFSET x"), tokens.number("OFFSET y"), tokens.number("OFFSET z")])
        channels.append(())
        while True:
            tok, line = tokens.next("a JOINT, End Site, CHANNELS or '}'")
            if tok == "}":
                return
            if tok == "CHANNELS":
                if is_end:
                    raise InputError(f"{name}, line {line}: an End Site cannot have CHANNELS")
                count_tok, line = tokens.next("the channel count")
                if not count_tok.isdigit():
                    raise InputError(f"{name}, line {line}: CHANNELS count must be an integer, found {count_tok!r}")
                names = tuple(tokens.next("a channel name")[0] for _ in range(int(count_tok)))
                for channel in names:
                    if channel not in _ROTATION_CHANNELS and channel not in _POSITION_CHANNELS:
                        raise InputError(
                            f"{name}, line {line}: unknown channel {channel!r} for joint {joint_name!r} "
                            f"(expected X/Y/Z position or rotation)")
                if len(set(names)) != len(names):
                    raise InputError(f"{name}, line {line}: repeated channel in {' '.join(names)}")
                channels[index] = names
            elif tok in ("JOINT", "ROOT"):
                if is_end:
                    raise InputError(f"{name}, line {line}: an End Site cannot have child joints")
                child_name, _ = tokens.next("a joint name")
                parse_joint(index, False, child_name)
            elif tok == "End":
                tokens.expect("Site")
                parse_joint(index, True, f"{joint_name}_end")
            else:
                raise InputError(f"{name}, line {line}: unexpected {tok!r} in joint {joint_name!r}")

    tokens.expect("ROOT")
    root_name, _ = tokens.next("the root joint name")
    parse_joint(-1, False, root_name)
    if tokens.pos != len(tokens.items):
        tok, line = tokens.items[tokens.pos]
        raise InputError(f"{name}, line {line}: only one ROOT is supported, found {tok!r} after it")

    n_frames, frame_time, first_data = _parse_motion_header(lines, motion_line, name)
    n_channels = sum(len(c) for c in channels)
    values = _parse_motion_values(lines, first_data, n_frames, n_channels, name)
    return Bvh(path=name, joint_names=joint_names, parents=np.array(parents, dtype=np.int64),
               offsets=np.array(offsets, dtype=np.float64), channels=channels,
               is_end_site=np.array(end_site, dtype=bool), frame_time=frame_time, values=values)


def _parse_motion_header(lines: list[str], motion_line: int, name: str) -> tuple[int, float, int]:
    """Frames and Frame Time lines after MOTION; returns (frames, frame time, first data line index)."""
    found: dict[str, str] = {}
    i = motion_line + 1
    while i < len(lines) and len(found) < 2:
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        key, _, value = line.partition(":")
        key = key.strip().lower()
        if key not in ("frames", "frame time"):
            raise InputError(f"{name}, line {i}: expected 'Frames:' and 'Frame Time:' after MOTION, found {line[:40]!r}")
        found[key] = value.strip()
        try:
            number = float(value)
        except ValueError:
            raise InputError(f"{name}, line {i}: {key} must be a number, found {value.strip()!r}") from None
        if key == "frames" and (number < 0 or number != int(number)):
            raise InputError(f"{name}, line {i}: Frames must be a whole number >= 0, found {value.strip()!r}")
        if key == "frame time" and not number > 0:
            raise InputError(f"{name}, line {i}: Frame Time must be positive, found {value.strip()!r}")
    if len(found) < 2:
        raise InputError(f"{name}, line {i}: file ends before 'Frames:' and 'Frame Time:'")
    return int(float(found["frames"])), float(found["frame time"]), i


def _parse_motion_values(lines: list[str], first: int, n_frames: int, n_channels: int, name: str) -> np.ndarray:
    rows = [line.split() for line in lines[first:]]
    # Trailing blank lines are common; blank lines inside the block are not frames either.
    line_numbers = [first + k + 1 for k, row in enumerate(rows) if row]
    rows = [row for row in rows if row]
    if len(rows) < n_frames:
        last = line_numbers[-1] if line_numbers else first
        raise InputError(f"{name}, line {last}: motion is truncated: {len(rows)} frame lines, "
                         f"the header says Frames: {n_frames}")
    if len(rows) > n_frames:
        raise InputError(f"{name}, line {line_numbers[n_frames]}: more frame lines than the header's "
                         f"Frames: {n_frames}")
    counts = np.fromiter((len(r) for r in rows), dtype=np.int64, count=len(rows))
    bad = np.flatnonzero(counts != n_channels)
    if bad.size:
        k = int(bad[0])
        raise InputError(f"{name}, line {line_numbers[k]}: {counts[k]} values on the frame line, "
                         f"the hierarchy has {n_channels} channels")
    try:
        values = np.array(list(itertools.chain.from_iterable(rows)), dtype=np.float64)
    except ValueError:
        for k, row in enumerate(rows):
            for tok in row:
                try:
                    float(tok)
                except ValueError:
                    raise InputError(f"{name}, line {line_numbers[k]}: {tok!r} is not a number") from None
        raise
    if not np.isfinite(values).all():
        k = int(np.flatnonzero(~np.isfinite(values.reshape(n_frames, n_channels)).all(axis=1))[0])
        raise InputError(f"{name}, line {line_numbers[k]}: non-finite value in the motion")
    return values.reshape(n_frames, n_channels)
