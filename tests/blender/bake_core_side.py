"""The core runtime's half of the bake tests: body assets, real retargeted clips and the
expected joint positions (core.body FK), computed in the core runtime's own Python (numpy 2,
torch) so that Blender's side is checked against an independent implementation.

Usage: python bake_core_side.py TASKS.json  (a list of tasks, run in order)
  {"kind": "asset", "betas": [10 numbers], "out": "asset.npz"}
  {"kind": "clip", "bvh": "path.bvh", "seconds": 4.0, "out": "clip.npz"}  (a Bandai walk)
  {"kind": "reshape", "motion": "m.npz", "betas": [10 numbers], "out": "m2.npz"}
  {"kind": "fk", "motion": "m.npz", "times": [seconds...] or null, "out": "joints.npz"}
"reshape" keeps a motion's poses and translation and gives it another body shape.
"fk" resamples the motion at `times` (scipy's Slerp per joint, linear translation) before
FK; it writes positions (T, J, 3) of every body-model joint and their names."""
import json
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.spatial.transform import Rotation, Slerp

from core.body.blender_asset import export_body_asset
from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.body.motion_io import Motion, load_motion, save_motion
from core.mocap.corpus import ClipFile, process_clip

torch.set_num_threads(1)


def make_clip(task: dict) -> None:
    """One clip exactly as the corpus makes it: retargeted, feet cleaned, at 30 fps."""
    body = BodyModel.load()
    item = ClipFile(Path(task["bvh"]), source="bandai", group="bandai", kind="walk", style="normal",
                    interaction=False)
    record, dropped = process_clip(item, body, np.zeros(10))
    if record is None:
        raise SystemExit(f"{task['bvh']}: the corpus would drop this clip ({dropped})")
    frames = min(len(record["trans"]), int(round(task["seconds"] * record["fps"])) + 1)
    save_motion(Motion(trans=record["trans"][:frames], root_orient=record["root_orient"][:frames],
                       pose_body=record["pose_body"][:frames], betas=record["betas"], fps=record["fps"]),
                task["out"])


def _resample_rotations(axis_angle: np.ndarray, source_times: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(T, K*3) axis-angle -> (len(times), K*3), every joint slerped on its own."""
    count = axis_angle.shape[1] // 3
    out = np.empty((len(times), count, 3))
    per_joint = axis_angle.reshape(len(axis_angle), count, 3)
    for k in range(count):
        out[:, k] = Slerp(source_times, Rotation.from_rotvec(per_joint[:, k]))(times).as_rotvec()
    return out.reshape(len(times), count * 3)


def joint_positions(task: dict) -> None:
    motion = load_motion(task["motion"])
    body = BodyModel.load()
    params = {"root_orient": motion.root_orient, "pose_body": motion.pose_body, "trans": motion.trans,
              "pose_hand": motion.pose_hand}
    if task.get("times") is not None:
        times = np.asarray(task["times"], dtype=np.float64)
        source_times = np.arange(motion.num_frames) / motion.fps
        for key in ("root_orient", "pose_body", "pose_hand"):
            if params[key] is not None:
                params[key] = _resample_rotations(params[key], source_times, times)
        params["trans"] = np.stack([np.interp(times, source_times, motion.trans[:, a]) for a in range(3)], -1)
    if params["pose_hand"] is None:  # the bake shows the body's relaxed hand where none is given
        params["pose_hand"] = np.broadcast_to(body.relaxed_hand_pose.reshape(1, 90), (len(params["trans"]), 90)).copy()
    kin = forward_kinematics(body, params["root_orient"], params["pose_body"], params["trans"],
                             motion.betas[:10], params["pose_hand"], joints="all")
    np.savez(task["out"], positions=kin.positions, joint_names=np.array(kin.joint_names))


def main() -> None:
    for task in json.loads(Path(sys.argv[1]).read_text()):
        if task["kind"] == "asset":
            export_body_asset(task["betas"], task["out"])
        elif task["kind"] == "clip":
            make_clip(task)
        elif task["kind"] == "reshape":
            motion = load_motion(task["motion"])
            motion.betas = np.asarray(task["betas"], dtype=np.float64)
            save_motion(motion, task["out"])
        elif task["kind"] == "fk":
            joint_positions(task)
        else:
            raise SystemExit(f"unknown task kind {task['kind']!r}")


if __name__ == "__main__":
    main()
