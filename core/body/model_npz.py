"""Reading the .npz files the body is built from (an SMPL-X model file, a body asset): every
array loaded without pickles, with ModelFileError messages that name the file and the key.
numpy only (Blender's Python reads body assets)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from core.errors import ModelFileError


def key_error(what: str, path: Path, key: str, why: str) -> ModelFileError:
    """The error for a bad key of a model file: "<what> <path>: key '<key>' <why>"."""
    return ModelFileError(f"{what} {path}: key '{key}' {why}")


def read_model_npz(path: Path, what: str, required) -> dict:
    """Every array of the .npz at path, by key; `what` names the file in the errors ("body
    asset", "SMPL-X model file"). ModelFileError if the file is missing, is not a readable .npz
    (pickled arrays included), or lacks one of the required keys."""
    if not path.is_file():
        raise ModelFileError(f"{what} not found: {path}")
    try:
        with np.load(path, allow_pickle=False) as archive:
            data = {k: archive[k] for k in archive.files}
    except Exception as err:  # zip or pickle errors: the file is not an npz we can read
        raise ModelFileError(f"{what} {path} cannot be read as .npz: {err}") from None
    for key in required:
        if key not in data:
            raise key_error(what, path, key, "is missing")
    return data
