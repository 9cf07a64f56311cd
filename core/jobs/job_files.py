"""The layout of a job folder, shared by the add-on (which writes the job and reads results)
and the worker (which does the opposite). Standard library only.

    JOB_DIR/job.json        {"kind": "plan", "inputs": {...}}      written by the add-on
    JOB_DIR/progress.jsonl  one JSON object a line: stage, fraction, message
    JOB_DIR/result.json     {"status": "ok" | "error" | "cancelled" | "unsupported",
                             "kind", "message", "outputs": {...}}  written by the worker last
    JOB_DIR/worker.log      the worker's log, with the traceback of an unexpected failure
    JOB_DIR/cancel          created by the add-on to ask the worker to stop
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Union

from ..errors import InputError

JOB_FILE = "job.json"
PROGRESS_FILE = "progress.jsonl"
RESULT_FILE = "result.json"
LOG_FILE = "worker.log"
CANCEL_FILE = "cancel"

# Worker exit codes: the add-on trusts result.json first and falls back to these.
EXIT_OK = 0
EXIT_ERROR = 1          # a DimosError: the message is for the user
EXIT_USAGE = 2
EXIT_CANCELLED = 3
EXIT_CRASH = 4          # an unexpected exception: the traceback is in worker.log
EXIT_UNSUPPORTED = 5    # the job kind is unknown to this core runtime


def write_json_atomic(path: Union[str, Path], data: Any) -> Path:
    """Write JSON so that a reader polling the file never sees half of it."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, path)
    return path


def write_job(job_dir: Union[str, Path], kind: str, inputs: dict) -> Path:
    job_dir = Path(job_dir)
    job_dir.mkdir(parents=True, exist_ok=True)
    return write_json_atomic(job_dir / JOB_FILE, {"kind": kind, "inputs": inputs})


def read_job(job_dir: Union[str, Path]) -> tuple[str, dict]:
    path = Path(job_dir) / JOB_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"job folder '{job_dir}' has no {JOB_FILE}") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(data, dict) or not isinstance(data.get("kind"), str):
        raise InputError(f"{path}: field 'kind' must name the job kind (e.g. \"plan\")")
    inputs = data.get("inputs", {})
    if not isinstance(inputs, dict):
        raise InputError(f"{path}: field 'inputs' must be an object, got {type(inputs).__name__}")
    return data["kind"], inputs


def read_result(job_dir: Union[str, Path]) -> dict | None:
    """The worker's result, or None if it wrote none (it crashed or was killed)."""
    path = Path(job_dir) / RESULT_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (FileNotFoundError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) and "status" in data else None
