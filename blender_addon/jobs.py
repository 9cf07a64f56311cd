"""Background jobs: the core runs as a separate process; Blender polls it from a timer.

A worker job runs `PYTHON -m core.jobs.worker JOB_DIR` with the extension folder on
PYTHONPATH; its stdout (JSON progress lines) goes to JOB_DIR/progress.jsonl, which the timer
reads incrementally, so no pipe can fill up and block the worker, and nothing ever waits in
Blender's main thread. A command job (the runtime setup) runs a list of commands in turn.
Results are checked here; the user sees a message, never a traceback."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import bpy

from ..core.errors import DimosError
from ..core.jobs import job_files as jf
from .addon_paths import ADDON_ID, EXTENSION_ROOT

POLL_SECONDS = 0.25
CANCEL_GRACE_SECONDS = 3.0


@dataclass
class CommandStep:
    stage: str
    argv: list
    weight: float = 1.0
    # Optional: turn an output line into a fraction of this step (0..1), e.g. pip's progress.
    line_fraction: Optional[Callable[[str, int], Optional[float]]] = None


@dataclass
class Job:
    kind: str
    label: str
    job_dir: Path
    steps: list
    on_finish: Optional[Callable[["Job"], None]] = None
    is_worker: bool = True
    state: str = "running"          # running, cancelling, ok, error, cancelled
    stage: str = "starting"
    fraction: float = 0.0
    message: str = ""
    result: dict = field(default_factory=dict)
    started: float = field(default_factory=time.monotonic)
    _step_index: int = -1
    _process: Optional[subprocess.Popen] = None
    _out_path: Optional[Path] = None
    _offset: int = 0
    _lines_seen: int = 0
    _cancel_at: Optional[float] = None

    @property
    def running(self) -> bool:
        return self.state in ("running", "cancelling")

    @property
    def output_path(self) -> Optional[Path]:
        return self._out_path


JOBS: list = []
_timer_registered = False


def jobs_folder() -> Path:
    """Job folders live in the extension's user folder (kept across sessions), else in temp."""
    try:
        return Path(bpy.utils.extension_path_user(ADDON_ID, path="jobs", create=True))
    except (ValueError, KeyError, RuntimeError):
        path = Path(tempfile.gettempdir()) / "dimos-director-jobs"
        path.mkdir(parents=True, exist_ok=True)
        return path


def new_job_dir(kind: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path(tempfile.mkdtemp(prefix=f"{kind}-{stamp}-", dir=jobs_folder()))


def worker_env() -> dict:
    env = dict(os.environ)
    # The extension's own core first, so a stale core installed in the runtime is not used.
    env["PYTHONPATH"] = os.pathsep.join([str(EXTENSION_ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["PYTHONUNBUFFERED"] = "1"
    env.pop("PYTHONHOME", None)  # Blender's bundled Python sets it; the runtime has its own
    return env


def start_worker_job(kind: str, job_dir: Path, inputs: dict, python: str, label: str = "",
                     on_finish: Optional[Callable] = None) -> Job:
    """Write job.json and start the worker; raises DimosError if it cannot start."""
    if not python or not Path(python).is_file():
        raise DimosError(f"the core runtime's Python was not found ({python or 'not set'}): "
                         "set it in the add-on preferences or press Set up runtime")
    jf.write_job(job_dir, kind, inputs)
    step = CommandStep(kind, [python, "-m", "core.jobs.worker", str(job_dir)])
    job = Job(kind=kind, label=label or kind.capitalize(), job_dir=Path(job_dir), steps=[step], on_finish=on_finish)
    _start_next_step(job)
    return job


def start_command_job(kind: str, label: str, steps: list, job_dir: Path, on_finish=None) -> Job:
    job = Job(kind=kind, label=label, job_dir=Path(job_dir), steps=steps, on_finish=on_finish, is_worker=False)
    _start_next_step(job)
    return job


def _start_next_step(job: Job) -> None:
    job._step_index += 1
    step = job.steps[job._step_index]
    job.stage = step.stage
    job._out_path = job.job_dir / (jf.PROGRESS_FILE if job.is_worker else f"step{job._step_index}.log")
    job._offset = 0
    job._lines_seen = 0
    with open(job._out_path, "wb") as out, open(job.job_dir / f"stderr{job._step_index}.log", "wb") as err:
        try:
            job._process = subprocess.Popen(step.argv, stdout=out, stderr=err if job.is_worker else subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, cwd=str(job.job_dir), env=worker_env(),
                                            start_new_session=True)
        except OSError as exc:
            raise DimosError(f"could not start '{Path(step.argv[0]).name}' for the {job.label} job: {exc.strerror}") from None
    if job not in JOBS:
        JOBS.append(job)
    _ensure_timer()


def cancel(job: Job) -> None:
    """Ask the job to stop (cancel file + SIGTERM); it is killed if it has not stopped soon after."""
    if not job.running:
        return
    (job.job_dir / jf.CANCEL_FILE).touch()
    job.state = "cancelling"
    job.message = "cancelling…"
    job._cancel_at = time.monotonic()
    if job._process is not None and job._process.poll() is None:
        _signal(job._process, signal.SIGTERM)


def _signal(process, sig) -> None:
    try:
        os.killpg(process.pid, sig)  # the whole group: pip or a worker may have children
    except (ProcessLookupError, PermissionError, AttributeError):
        try:
            process.send_signal(sig)
        except ProcessLookupError:
            pass


def poll() -> bool:
    """Update every running job; returns True while any is still running."""
    for job in list(JOBS):
        if job.running:
            _poll_job(job)
    _redraw()
    return any(job.running for job in JOBS)


def _poll_job(job: Job) -> None:
    _read_output(job)
    process = job._process
    code = process.poll()
    if code is None:
        if job.state == "cancelling" and time.monotonic() - job._cancel_at > CANCEL_GRACE_SECONDS:
            _signal(process, signal.SIGKILL)
        return
    _read_output(job)
    if job.state == "cancelling":
        _finish(job, "cancelled", f"{job.label} cancelled")
        return
    if not job.is_worker:
        if code != 0:
            tail = _tail(job._out_path)
            _finish(job, "error", f"{job.label} failed at '{job.stage}' (exit code {code}){': ' + tail if tail else ''}")
        elif job._step_index + 1 < len(job.steps):
            try:
                _start_next_step(job)
            except DimosError as exc:
                _finish(job, "error", str(exc))
        else:
            _finish(job, "ok", f"{job.label} finished")
        return
    result = jf.read_result(job.job_dir)
    if result is None:
        how = f"was killed by signal {-code}" if code < 0 else f"stopped with exit code {code}"
        _finish(job, "error", (f"the {job.label} worker {how} before writing a result "
                               f"(log: {job.job_dir / 'stderr0.log'})"))
        return
    job.result = result
    status = result.get("status")
    message = result.get("message") or ""
    if status == "ok":
        _finish(job, "ok", f"{job.label} finished")
    elif status == "cancelled":
        _finish(job, "cancelled", f"{job.label} cancelled")
    elif status in ("error", "unsupported"):
        _finish(job, "error", message or f"the {job.label} job failed (exit code {code})")
    else:
        _finish(job, "error", f"the {job.label} worker wrote an unreadable result (status {status!r})")


def _finish(job: Job, state: str, message: str) -> None:
    job.state = state
    job.message = message
    if state == "ok":
        job.fraction = 1.0
    if job.on_finish is not None:
        try:
            job.on_finish(job)
        except DimosError as exc:
            job.state, job.message = "error", str(exc)
        except Exception as exc:  # noqa: BLE001 - a bad result must not become a traceback
            job.state = "error"
            job.message = f"the {job.label} result could not be used ({type(exc).__name__}: {exc})"


def _read_output(job: Job) -> None:
    try:
        with open(job._out_path, "rb") as handle:
            handle.seek(job._offset)
            data = handle.read()
    except OSError:
        return
    end = data.rfind(b"\n")
    if end < 0:
        return
    job._offset += end + 1
    step = job.steps[job._step_index]
    done_weight = sum(s.weight for s in job.steps[:job._step_index])
    total_weight = sum(s.weight for s in job.steps)
    for raw in data[:end].decode("utf-8", "replace").splitlines():
        job._lines_seen += 1
        if job.is_worker:
            try:
                line = json.loads(raw)
            except json.JSONDecodeError:
                continue  # a stray print of a library: not progress
            if isinstance(line, dict) and "fraction" in line:
                job.stage = str(line.get("stage", job.stage))
                job.fraction = float(line.get("fraction", job.fraction))
                if job.state == "running":
                    job.message = str(line.get("message", ""))
        else:
            within = step.line_fraction(raw, job._lines_seen) if step.line_fraction else None
            if within is not None:
                job.fraction = (done_weight + step.weight * min(within, 1.0)) / total_weight
            if raw.strip() and job.state == "running":
                job.message = raw.strip()[:120]
    if not job.is_worker and step.line_fraction is None:
        job.fraction = done_weight / total_weight


def _tail(path: Path, lines: int = 1) -> str:
    try:
        text = path.read_text(encoding="utf-8", errors="replace").strip().splitlines()
    except OSError:
        return ""
    return " ".join(text[-lines:])[-300:]


def wait(job: Job, timeout: float = 600.0) -> Job:
    """Block until the job ends (headless runs and tests; the UI uses the timer instead)."""
    deadline = time.monotonic() + timeout
    while job.running:
        _poll_job(job)
        if not job.running:
            break
        if time.monotonic() > deadline:
            cancel(job)
            deadline = time.monotonic() + CANCEL_GRACE_SECONDS + 2
            timeout = 0
        time.sleep(0.05)
    return job


def latest(kind: str = None) -> Optional[Job]:
    for job in reversed(JOBS):
        if kind is None or job.kind == kind:
            return job
    return None


def is_running(kind: str) -> bool:
    """Whether the latest job of this kind is still running (operators refuse to start another)."""
    job = latest(kind)
    return job is not None and job.running


def _timer():
    global _timer_registered
    if poll():
        return POLL_SECONDS
    _timer_registered = False
    return None


def _ensure_timer() -> None:
    global _timer_registered
    if not bpy.app.timers.is_registered(_timer):
        bpy.app.timers.register(_timer, first_interval=POLL_SECONDS)
    _timer_registered = True


def _redraw() -> None:
    wm = bpy.context.window_manager
    if wm is None:
        return
    for window in wm.windows:
        for area in window.screen.areas:
            if area.type in ("VIEW_3D", "STATUSBAR"):
                area.tag_redraw()


def draw_job(layout, job: Job) -> None:
    """A progress bar with the stage (running) or the outcome (finished)."""
    if job.running:
        row = layout.row(align=True)
        text = f"{job.label}: {job.stage} {int(job.fraction * 100)}%"
        row.progress(factor=job.fraction, type="BAR", text=text)
        op = row.operator("dimos.job_cancel", text="", icon="CANCEL")
        op.job_dir = str(job.job_dir)
        if job.message:
            layout.label(text=job.message)
    elif job.state == "ok":
        layout.label(text=job.message, icon="CHECKMARK")
    else:
        _wrapped(layout, job.message, "ERROR" if job.state == "error" else "INFO")


def _wrapped(layout, text: str, icon: str, width: int = 48) -> None:
    import textwrap
    col = layout.column(align=True)
    for i, line in enumerate(textwrap.wrap(text, width) or [""]):
        col.label(text=line, icon=icon if i == 0 else "BLANK1")


def _draw_status(self, context):
    for job in JOBS:
        if job.running:
            self.layout.progress(factor=job.fraction, type="BAR", text=f"{job.label}: {job.stage}")


class DIMOS_OT_job_cancel(bpy.types.Operator):
    """Stop the running job"""
    bl_idname = "dimos.job_cancel"
    bl_label = "Cancel Job"

    job_dir: bpy.props.StringProperty()

    def execute(self, context):
        for job in JOBS:
            if str(job.job_dir) == self.job_dir and job.running:
                cancel(job)
                self.report({"INFO"}, f"cancelling {job.label}")
                return {"FINISHED"}
        return {"CANCELLED"}


def register():
    bpy.utils.register_class(DIMOS_OT_job_cancel)
    bpy.types.STATUSBAR_HT_header.append(_draw_status)


def unregister():
    global _timer_registered
    for job in JOBS:
        if job.running and job._process is not None and job._process.poll() is None:
            (job.job_dir / jf.CANCEL_FILE).touch()
            _signal(job._process, signal.SIGTERM)
    JOBS.clear()
    if bpy.app.timers.is_registered(_timer):
        bpy.app.timers.unregister(_timer)
    _timer_registered = False
    bpy.types.STATUSBAR_HT_header.remove(_draw_status)
    bpy.utils.unregister_class(DIMOS_OT_job_cancel)
