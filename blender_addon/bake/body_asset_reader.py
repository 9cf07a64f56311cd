"""Reads the body asset file the core writes for Blender (core.body.blender_asset): joint
names, parents, rest joints, rest mesh, faces and top-4 skin weights in the Z-up asset
frame. Every array is checked here, so a damaged file fails with its name and the bad key
instead of as a broken armature."""
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .core_link import core_module

errors = core_module("errors")


@dataclass(frozen=True)
class BodyAsset:
    joint_names: tuple
    parents: np.ndarray        # (J,) int, -1 for the root; a parent precedes its children
    rest_joints: np.ndarray    # (J, 3) metres, asset frame
    vertices: np.ndarray       # (V, 3)
    faces: np.ndarray          # (F, 3) int
    skin_joints: np.ndarray    # (V, K) int joint index per influence
    skin_weights: np.ndarray   # (V, K) float, rows sum to 1
    betas: np.ndarray          # (B,)
    gender: str


def _require(data, path: Path, key: str, shape: tuple, kind: str) -> np.ndarray:
    """data[key] with the given shape (None: any size) and dtype kind ('f' float, 'i' int)."""
    if key not in data:
        raise errors.ModelFileError(f"body asset '{path}': missing key '{key}'")
    value = np.asarray(data[key])
    ok = value.ndim == len(shape) and all(s is None or s == v for s, v in zip(shape, value.shape))
    if not ok:
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise errors.ModelFileError(f"body asset '{path}': key '{key}' has shape {value.shape}, expected {want}")
    if kind == "f" and value.dtype.kind not in "fiu":
        raise errors.ModelFileError(f"body asset '{path}': key '{key}' must be numeric, not {value.dtype}")
    if kind == "i" and value.dtype.kind not in "iu":
        raise errors.ModelFileError(f"body asset '{path}': key '{key}' must hold integers, not {value.dtype}")
    return value.astype(np.float64) if kind == "f" else value.astype(np.int64)


def load_body_asset(path) -> BodyAsset:
    """Read and check a body asset .npz."""
    path = Path(path)
    if not path.is_file():
        raise errors.ModelFileError(f"body asset '{path}' does not exist")
    try:
        data = np.load(path, allow_pickle=False)
    except Exception as exc:  # numpy raises several kinds for a damaged zip
        raise errors.ModelFileError(f"body asset '{path}' is not a readable .npz file ({exc})") from exc
    with data:
        names = [str(n) for n in _require_names(data, path)]
        count = len(names)
        parents = _require(data, path, "parents", (count,), "i")
        rest_joints = _require(data, path, "rest_joints", (count, 3), "f")
        vertices = _require(data, path, "vertices", (None, 3), "f")
        faces = _require(data, path, "faces", (None, 3), "i")
        skin_joints = _require(data, path, "skin_joints", (len(vertices), None), "i")
        skin_weights = _require(data, path, "skin_weights", skin_joints.shape, "f")
        betas = _require(data, path, "betas", (None,), "f")
        gender = str(data["gender"]) if "gender" in data else "neutral"
    if parents[0] != -1 or np.any(parents[1:] < 0) or np.any(parents[1:] >= np.arange(1, count)):
        raise errors.ModelFileError(f"body asset '{path}': key 'parents' must start with -1 and list "
                                    "each joint after its parent")
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise errors.ModelFileError(f"body asset '{path}': key 'faces' indexes vertices outside 0..{len(vertices) - 1}")
    if skin_joints.size and (skin_joints.min() < 0 or skin_joints.max() >= count):
        raise errors.ModelFileError(f"body asset '{path}': key 'skin_joints' indexes joints outside 0..{count - 1}")
    return BodyAsset(tuple(names), parents, rest_joints, vertices, faces, skin_joints, skin_weights,
                     betas, gender)


def _require_names(data, path: Path) -> np.ndarray:
    if "joint_names" not in data:
        raise errors.ModelFileError(f"body asset '{path}': missing key 'joint_names'")
    names = np.asarray(data["joint_names"])
    if names.ndim != 1 or names.dtype.kind not in "US" or len(names) == 0:
        raise errors.ModelFileError(f"body asset '{path}': key 'joint_names' must be a list of names")
    return names
