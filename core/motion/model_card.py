"""Write the model card of a weights file from what the file and its evaluation say.

    python -m core.motion.model_card models/motion_primitive.pt

Every number on the card is read from the weights' training record and the evaluation JSON
(`python -m core.motion.evaluate` writes it next to the weights), so the card cannot drift
from the file it describes.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from core.motion.generator import MotionPrimitiveModel

CMU_ACK = ("The data used in this project was obtained from mocap.cs.cmu.edu. "
           "The database was created with funding from NSF EIA-0196217.")
# the targets for walking rollouts
CONTACT_TARGET = 0.97
SLIDING_TARGET = 1.5
BANDAI = ("Bandai Namco Research Motion Dataset (© 2022 Bandai Namco Research Inc., "
          "CC BY-NC 4.0, arXiv:2306.08861)")


def _licence_section(sources: list[str]) -> list[str]:
    # no record of the sources: assume the most restrictive licence
    uses_bandai = any("bandai" in s.lower() for s in sources) or not sources
    lines = ["## Data and licence", ""]
    if uses_bandai:
        lines += [f"- {BANDAI}: locomotion in many styles. **These weights are trained on it and inherit its "
                  "non-commercial condition: CC BY-NC 4.0, attribution, no commercial use.**"]
    lines += [f"- CMU Graphics Lab Motion Capture Database: walking and sitting/lying clips. Free for research "
              f"and commercial use; the data itself may not be resold. Acknowledgement: \"{CMU_ACK}\""]
    if not uses_bandai:
        lines += ["- Trained on CMU clips only: the weights may be used commercially (with the acknowledgement)."]
    lines += ["- Clips were retargeted to the SMPL-X body skeleton (core.mocap), mirrored left/right, and "
              "time-warped within natural speeds during training (core.motion.windows)."]
    return lines


def _metrics_section(ev: dict) -> list[str]:
    if not ev:
        return ["## Metrics", "", "Not evaluated yet: run `python -m core.motion.evaluate --weights <file>`."]
    rec = ev["reconstruction"]
    lines = ["## Metrics (validation clips)", "",
             f"- Reconstruction: {rec['mean_cm']:.2f} cm mean joint error over {rec['windows']} primitives.",
             f"- Label classifier trained on real clips: {ev['label_control']['real_val_accuracy']:.3f} on real "
             f"validation windows, {ev['label_control']['generated_accuracy']:.3f} on generated ones.", "",
             "| label | exploded | pelvis z in range | contact (gen / real) | sliding cm (gen / real) | diversity cm (gen / real) |",
             "|---|---|---|---|---|---|"]
    for name, e in ev["rollouts"].items():
        if "contact_score" not in e:
            lines.append(f"| {name} | no seed | | | | |")
            continue
        lines.append(f"| {name} | {e['exploded']}/{e['rollouts']} | {e.get('pelvis_z_in_range', float('nan')):.3f} | "
                     f"{e['contact_score']:.3f} / {e.get('real_contact_score', float('nan')):.3f} | "
                     f"{e['foot_sliding_cm']:.2f} / {e.get('real_foot_sliding_cm', float('nan')):.2f} | "
                     f"{e['diversity_cm']:.1f} / {e['real_spread_cm']:.1f} |")
    walk = ev["rollouts"].get("walk", {})
    if "contact_score" in walk:
        ok_contact = walk["contact_score"] >= CONTACT_TARGET
        ratio = walk.get("sliding_ratio", float("nan"))
        ok_slide = ratio <= SLIDING_TARGET
        lines += ["", f"- Targets on walking: contact score {walk['contact_score']:.3f} (target >= {CONTACT_TARGET}: "
                      f"{'met' if ok_contact else '**not met**'}); foot sliding {ratio:.2f}x the real clips "
                      f"(target <= {SLIDING_TARGET}x: {'met' if ok_slide else '**not met**'}). "
                      "Measured on what the rollout API returns: the decoder's frames with planted feet locked "
                      "(core.motion.foot_lock, the contact cleanup the real clips went through too)."]
        raw = walk.get("decoder_only")
        if raw:
            lines += [f"- The decoder's own frames before foot locking: contact score {raw['contact_score']:.3f}, "
                      f"foot sliding {raw.get('sliding_ratio', float('nan')):.2f}x the real clips."]
    sc = ev.get("style_control", {})
    if "real_val_accuracy" in sc:
        lines += ["", f"- Walking style classifier ({sc['styles']} styles): {sc['real_val_accuracy']:.3f} on real "
                      f"validation walks, {sc['generated_accuracy']:.3f} on generated walks."]
    lines += ["", "Full table and definitions: docs/MOTION.md and docs/BENCHMARKS.md."]
    return lines


def _stages_section(meta: dict) -> list[str]:
    """Weights fine-tuned from earlier weights (--init) list each training run in order."""
    stages = meta.get("stages") or []
    lines = []
    for i, st in enumerate(stages, 1):
        extra = ""
        if st.get("loss_weights"):
            w = st["loss_weights"]
            extra = (f"; loss weights: foot skate {w.get('foot_skate')}, own-foot skate {w.get('self_skate')}, "
                     f"contact {w.get('contact')}, planted floor {w.get('planted_floor')}, "
                     f"lowest foot {w.get('lowest_foot')}; "
                     f"prior-z share {st.get('prior_share')}")
        g = st.get("guidance") or {}
        if g.get("label_weight") or g.get("style_weight"):
            extra += (f"; classifier guidance (core.motion.guidance): type {g['label_weight']}, style "
                      f"{g['style_weight']} on {g['share']} of each rollout batch")
        if st.get("accel_weight"):
            extra += (f"; excess joint acceleration of prior-z rows weighted {st['accel_weight']} "
                      "(core.motion.losses.excess_acceleration_loss)")
        if st.get("seat_heights"):
            extra += "; sitting clips also on seats 6 cm lower and higher (core.motion.seat_height)"
        lines.append(f"  - Stage {i}: `{st.get('command')}` (seed {st.get('seed')}, {st.get('iterations')} "
                     f"iterations, {st.get('training_minutes')} min{extra})")
    return lines


def write_card(weights: Path) -> Path:
    model = MotionPrimitiveModel.load(weights)
    meta = model.meta
    eval_path = weights.with_suffix(".eval.json")
    ev = json.loads(eval_path.read_text()) if eval_path.is_file() else {}
    c = model.config
    n_params = sum(p.numel() for p in model.net.parameters())
    lines = [f"# Model card: `{weights.name}`", "",
             "A conditional VAE that generates the next 10 frames (1/3 s at 30 fps) of SMPL-X body motion from "
             "the last 2 frames of a body, a latent code z and a motion type and style label "
             "(`core.motion.MotionPrimitiveModel`). Policies choose z; long motion is a rollout of primitives.", "",
             "## Model", "",
             f"- {n_params / 1e6:.2f} M parameters, stored in half precision ({weights.stat().st_size / 1e6:.1f} MB).",
             f"- z: {c.z_dim} dimensions; seed frames: {c.n_seed}; frames per primitive: {c.n_future}.",
             f"- Motion types: {', '.join(model.labels)} (or `any`).",
             f"- Styles: {', '.join(model.styles)} (or `any`).",
             "- Representation: canonical frame of the last seed frame; pelvis position, root and body joint "
             "rotations in 6D, joint positions; joints returned are forward kinematics of the returned parameters.",
             ""] + _licence_section(list(meta.get("sources", []))) + ["", "## Training", "",
             f"- {'Commands, run in order' if meta.get('stages') else 'Command'}: `{meta.get('training_command', '?')}`"
             ] + _stages_section(meta) + [
             f"- Seed {meta.get('seed')}, {meta.get('iterations')} iterations, {meta.get('threads')} CPU threads, "
             f"**{meta.get('training_minutes')} minutes** of training in all (measured; data preparation not included).",
             f"- Data: {meta.get('n_clips')} training clips from {', '.join(meta.get('sources', []))}, "
             f"{meta.get('n_frames')} frames with time-warped copies."]
    if not meta.get("complete", True):
        lines.append(f"- **Stopped (time limit or interruption) at iteration {meta.get('iterations')} of "
                     f"{meta.get('planned_iterations')}**; `--resume` with the same command continues from the checkpoint.")
    lines += [""] + _metrics_section(ev) + ["",
              "## Limits", "",
              "- Sitting and lying come from a few CMU clips (mirrored, time-warped, sitting also replayed on "
              "seats 6 cm lower and higher): fewer poses than locomotion; expect less variety there. The corpus "
              "has no `lie_down` frames and lying is on the floor only: lying rollouts get up, so lying is not "
              "usable from this model.",
              "- Rollouts lock planted feet by default (core.motion.foot_lock); `foot_lock=False` gives the "
              "decoder's frames, whose feet creep (numbers above).",
              "- Hands, face and scene awareness are not modelled: the model knows only the body.", ""]
    out = weights.with_suffix(".md")
    out.write_text("\n".join(lines))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("weights", type=Path)
    args = p.parse_args(argv)
    print(write_card(args.weights))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
