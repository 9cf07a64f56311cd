"""Progress reports of a running job, and the points where it may be cancelled.

Each report is one JSON line {"stage", "fraction", "message"} on stdout (the add-on sends
the worker's stdout to JOB_DIR/progress.jsonl and reads it while the job runs). Every report
is also a cancellation point: the add-on asks for a stop with a cancel file or SIGTERM.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TextIO

from ..errors import JobCancelled
from .job_files import CANCEL_FILE


class Progress:
    def __init__(self, job_dir: Path, stream: TextIO = None):
        self.job_dir = Path(job_dir)
        self.stream = stream or sys.stdout
        self.cancel_requested = False  # set by the SIGTERM handler

    def report(self, stage: str, fraction: float, message: str = "") -> None:
        self.check_cancelled()
        line = {"stage": stage, "fraction": round(min(max(float(fraction), 0.0), 1.0), 4), "message": message}
        self.stream.write(json.dumps(line) + "\n")
        self.stream.flush()

    def check_cancelled(self) -> None:
        if self.cancel_requested or (self.job_dir / CANCEL_FILE).exists():
            raise JobCancelled("the job was cancelled")
