"""The core's worker process: ``python -m core.jobs.worker JOB_DIR``.

Reads JOB_DIR/job.json, runs the job kind it names, reports progress as JSON lines on
stdout, writes the outputs and JOB_DIR/result.json. A failure meant for the user (a
DimosError) ends with its message on stderr and in result.json, never a traceback; an
unexpected exception puts its traceback in JOB_DIR/worker.log only. SIGTERM or a cancel
file stop the job at its next progress report.
"""
from __future__ import annotations

import importlib
import logging
import signal
import sys
import time
import traceback
from pathlib import Path

from ..errors import DimosError, JobCancelled
from . import job_files as jf
from .progress import Progress

# Job kind -> "module:function" (imported only when needed, so a kind whose dependencies
# are broken cannot stop the others). Each function takes (job_dir, inputs, progress) and
# returns a dict of outputs (file names relative to the job folder, numbers, messages).
KINDS = {
    "plan": "core.jobs.plan_job:run_plan",
    "body": "core.jobs.body_job:run_body",
}

log = logging.getLogger("dimos.worker")


def run(job_dir: Path, stream=None) -> int:
    """Run one job; returns the process exit code (see job_files.EXIT_*)."""
    job_dir = Path(job_dir)
    if not job_dir.is_dir():
        print(f"job folder '{job_dir}' does not exist", file=sys.stderr)
        return jf.EXIT_USAGE
    handler = logging.FileHandler(job_dir / jf.LOG_FILE, encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    progress = Progress(job_dir, stream)
    stop = _StopOnSignal(progress)
    previous = signal.signal(signal.SIGTERM, stop)
    kind = "?"
    started = time.perf_counter()
    try:
        kind, inputs = jf.read_job(job_dir)
        log.info("job %s started in %s", kind, job_dir)
        if kind not in KINDS:
            return _finish(job_dir, kind, "unsupported", jf.EXIT_UNSUPPORTED, _unsupported_message(kind))
        module_name, func_name = KINDS[kind].split(":")
        # Relative to this package, so the worker also runs from an extension folder.
        module = importlib.import_module("." + module_name.rsplit(".", 1)[1], __package__)
        progress.report("start", 0.0, f"{kind} job started")
        outputs = getattr(module, func_name)(job_dir, inputs, progress)
        progress.report("done", 1.0, f"{kind} job finished in {time.perf_counter() - started:.1f} s")
        stop.armed = False  # from here on a SIGTERM must not interrupt writing the result
        return _finish(job_dir, kind, "ok", jf.EXIT_OK, "", outputs or {})
    except JobCancelled as exc:
        stop.armed = False
        return _finish(job_dir, kind, "cancelled", jf.EXIT_CANCELLED, str(exc))
    except DimosError as exc:
        stop.armed = False
        return _finish(job_dir, kind, "error", jf.EXIT_ERROR, str(exc))
    except Exception as exc:  # noqa: BLE001 - the last line of defence: log it, say it plainly
        stop.armed = False
        log.error("unexpected failure:\n%s", traceback.format_exc())
        message = (f"the {kind} job failed unexpectedly ({type(exc).__name__}: {exc}); "
                   f"details are in {job_dir / jf.LOG_FILE}")
        return _finish(job_dir, kind, "error", jf.EXIT_CRASH, message)
    finally:
        signal.signal(signal.SIGTERM, previous)
        log.removeHandler(handler)
        handler.close()


class _StopOnSignal:
    """SIGTERM handler: stop the job now (a navmesh bake can run for seconds between progress
    reports). Every file the jobs write is written atomically (temporary name, then rename),
    so stopping mid-way leaves no half-written output; once the result is being written the
    handler only sets the flag."""

    def __init__(self, progress: Progress):
        self.progress = progress
        self.armed = True

    def __call__(self, *_):
        self.progress.cancel_requested = True
        if self.armed:
            self.armed = False
            raise JobCancelled("the job was cancelled")


def _unsupported_message(kind: str) -> str:
    if kind == "generate":
        return ("motion generation is not available: the motion models are not installed in "
                "this core runtime yet (available job kinds: " + ", ".join(sorted(KINDS)) + ")")
    return f"unknown job kind '{kind}' (available: {', '.join(sorted(KINDS))})"


def _finish(job_dir: Path, kind: str, status: str, code: int, message: str, outputs: dict = None) -> int:
    log.info("job %s finished: %s %s", kind, status, message)
    jf.write_json_atomic(job_dir / jf.RESULT_FILE, {
        "status": status, "kind": kind, "message": message, "outputs": outputs or {}})
    if message and status != "ok":
        print(message, file=sys.stderr)
    return code


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m core.jobs.worker JOB_DIR", file=sys.stderr)
        return jf.EXIT_USAGE
    return run(Path(argv[0]))


if __name__ == "__main__":
    sys.exit(main())
