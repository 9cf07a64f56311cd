"""The "body" job: the skinned body asset of the character's shape, for the bake."""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from .directions import GENDERS, NUM_BETAS

BODY_FILE = "body_asset.npz"


def run_body(job_dir: Path, inputs: dict, progress) -> dict:
    betas = inputs.get("betas")
    if (not isinstance(betas, list) or len(betas) != NUM_BETAS
            or not all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in betas)):
        raise InputError(f"{job_dir / 'job.json'}: inputs.betas must be a list of {NUM_BETAS} numbers, got {betas!r}")
    gender = inputs.get("gender", "neutral")
    if gender not in GENDERS:
        raise InputError(f"{job_dir / 'job.json'}: inputs.gender must be one of {', '.join(GENDERS)}, got {gender!r}")
    from ..body.blender_asset import export_body_asset

    progress.report("body", 0.2, "building the skinned body for the shape")
    model_path = inputs.get("model_path")
    if model_path is not None and not isinstance(model_path, str):
        raise InputError(f"{job_dir / 'job.json'}: inputs.model_path must be a file path or null, got {model_path!r}")
    path = export_body_asset([float(b) for b in betas], job_dir / BODY_FILE, model_path=model_path, gender=gender)
    return {"body": Path(path).name}
