"""The headless command for batch work:

    blender -b room.blend -c dimos_director run DIRECTIONS.json --out baked.blend \
        [--motion take.npz] [--plan-only] [--render PNG|MOVIE --render-out PATH --engine WORKBENCH|CYCLES]

registered with bpy.utils.register_cli_command (Blender 4.2+). The same `main(argv)` runs from
scripts/dimos_headless.py with the bpy module. Every failure is one clear line on stderr
and a non-zero exit code."""
import argparse
import sys
from pathlib import Path

import bpy

from ..core.errors import DimosError, InputError
from ..core.jobs import directions as directions_mod
from . import jobs
from .plan_preview import plan_finished, show_plan
from .preferences import runtime_python
from .scene_export import export_job_inputs

COMMAND_ID = "dimos_director"
EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2
_cli_handle = None


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=f"blender -b FILE.blend -c {COMMAND_ID}",
                     description="Run a directions file on the open .blend: plan, bake, save, render.")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="plan (and bake) the directions on the open .blend")
    run.add_argument("directions", help="directions JSON (format in docs/ADDON.md)")
    run.add_argument("--out", help="save the result as this .blend (default: do not save)")
    run.add_argument("--motion", help="bake this AMASS-style SMPL-X .npz instead of generating motion")
    run.add_argument("--plan-only", action="store_true", help="stop after the plan (no motion)")
    run.add_argument("--render", choices=("PNG", "MOVIE"), help="render with the scene camera")
    run.add_argument("--render-out", help="image file (PNG) or movie file / frame prefix (MOVIE)")
    run.add_argument("--engine", choices=("WORKBENCH", "CYCLES"), default="WORKBENCH")
    run.add_argument("--frame", type=int, help="PNG: the frame to render (default: the current frame)")
    run.add_argument("--samples", type=int, default=16, help="Cycles samples (CPU)")
    run.add_argument("--runtime", help="the core runtime's Python (default: as in the preferences)")
    run.add_argument("--timeout", type=float, default=1800.0, help="seconds before a job is cancelled")
    return parser


def main(argv) -> int:
    """Entry of the CLI command and the script; returns the process exit code."""
    try:
        args = build_parser().parse_args(list(argv))
    except _UsageError as exc:
        print(exc, file=sys.stderr)
        return EXIT_USAGE
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    try:
        run_directions(bpy.context, args)
    except DimosError as exc:
        print(f"dimos_director: {exc}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _log(text: str) -> None:
    print(f"dimos_director: {text}", flush=True)


def run_directions(context, args) -> None:
    directions = directions_mod.load(args.directions)
    scene = context.scene
    for i, step in enumerate(directions.steps):
        if step.kind in ("sit", "lie") and step.object not in scene.objects:
            raise InputError(f"{args.directions}: steps[{i}].object '{step.object}' is not an object of scene "
                             f"'{scene.name}' in {bpy.data.filepath or 'the open file'}")
    python = args.runtime or runtime_python(context)
    job_dir = jobs.new_job_dir("plan")
    export_job_inputs(context, job_dir, directions)
    _log(f"planning in {job_dir}")
    job = jobs.start_worker_job("plan", job_dir, {"directions": "directions.json"}, python, label="Plan",
                                on_finish=plan_finished)
    job.scene_name = scene.name
    jobs.wait(job, args.timeout)
    if job.state != "ok":
        raise DimosError(job.message)
    _log(job.message)
    if args.motion:
        _bake_motion(context, Path(args.motion), python, args.timeout)
    elif not args.plan_only:
        _generate(context, job_dir, python, directions, args.timeout)
    if args.out:
        out = Path(args.out).resolve()
        out.parent.mkdir(parents=True, exist_ok=True)
        bpy.ops.wm.save_as_mainfile(filepath=str(out), copy=True)
        _log(f"saved {out}")
    if args.render:
        render(scene, args.render, args.render_out, args.engine, args.samples, args.frame)


def _generate(context, job_dir, python, directions, timeout) -> None:
    job = jobs.start_worker_job("generate", job_dir, {"directions": "directions.json", "takes": directions.takes},
                                python, label="Generate")
    jobs.wait(job, timeout)
    if job.state != "ok":
        raise DimosError(f"{job.message} (use --motion FILE.npz to bake a motion file, or --plan-only)")


def _bake_motion(context, path: Path, python: str, timeout: float) -> None:
    """Bake an AMASS-style .npz on a new character built for the file's body shape."""
    if not path.is_file():
        raise InputError(f"motion file '{path}' does not exist")
    try:
        from . import bake
        from ..core.body import motion_io
    except ImportError as exc:
        raise DimosError(f"the bake module of the add-on cannot be loaded ({exc})") from None
    motion = motion_io.load_motion(path)  # checked before anything is added to the scene
    betas = [float(b) for b in list(motion.betas)[:10]] + [0.0] * max(0, 10 - len(motion.betas))
    job_dir = jobs.new_job_dir("body")
    job = jobs.start_worker_job("body", job_dir, {"betas": betas, "gender": motion.gender}, python, label="Body")
    jobs.wait(job, timeout)
    if job.state != "ok":
        raise DimosError(job.message)
    asset = job_dir / job.result["outputs"]["body"]
    action = bake.import_motion_file(context, str(path), body_asset_path=str(asset))
    _log(f"baked {path.name} as action '{action.name}'")


def render(scene, kind: str, output: str, engine: str, samples: int = 16, frame: int | None = None) -> None:
    if scene.camera is None:
        raise InputError(f"scene '{scene.name}' has no camera: add one and make it the scene camera to render")
    if not output:
        raise InputError("--render needs --render-out (an image file for PNG, a movie file for MOVIE)")
    render_settings = scene.render
    render_settings.engine = "BLENDER_WORKBENCH" if engine == "WORKBENCH" else "CYCLES"
    if engine == "CYCLES":
        scene.cycles.device = "CPU"
        scene.cycles.samples = samples
    image = render_settings.image_settings
    output = str(Path(output).resolve())
    if kind == "PNG":
        if hasattr(image, "media_type"):  # Blender 5.0 groups formats by media type
            image.media_type = "IMAGE"
        image.file_format = "PNG"
        render_settings.filepath = output
        if frame is not None:
            scene.frame_set(frame)
        bpy.ops.render.render(write_still=True)
    else:
        if hasattr(image, "media_type"):
            image.media_type = "VIDEO"
        image.file_format = "FFMPEG"
        render_settings.ffmpeg.format = "MPEG4"
        render_settings.ffmpeg.codec = "H264"
        render_settings.filepath = output
        bpy.ops.render.render(animation=True)
    _log(f"rendered {output} ({engine.lower()})")


def _cli_execute(argv) -> int:
    return main(argv)


def register():
    global _cli_handle
    if hasattr(bpy.utils, "register_cli_command"):
        _cli_handle = bpy.utils.register_cli_command(COMMAND_ID, _cli_execute)


def unregister():
    global _cli_handle
    if _cli_handle is not None:
        bpy.utils.unregister_cli_command(_cli_handle)
        _cli_handle = None
