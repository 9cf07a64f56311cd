"""Evaluate a motion-primitive model on the validation clips of the corpus.

    python -m core.motion.evaluate --weights models/motion_primitive.pt

Measures reconstruction error, 60 s random rollouts per label (NaN/explosion, pelvis height
range, contact score, foot sliding, joint speed/acceleration distributions against real clips),
diversity, and label/style control with a classifier trained on real clips only. Writes a JSON
next to the weights, a section of docs/BENCHMARKS.md, a section of docs/MOTION.md and contact
sheets in docs/images/.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

import numpy as np
import torch

from core.metrics.motion_quality import contact_score, foot_sliding
from core.motion import kinematics
from core.motion.generator import FPS, MotionPrimitiveModel, SeedFrames
from core.motion.label_classifier import WINDOW, SoftmaxClassifier, clip_windows, window_features
from core.paths import REPO_ROOT

JOINT_NAMES = kinematics.JOINT_NAMES
JOINT_GROUPS = {"legs": (1, 2, 4, 5, 7, 8, 10, 11), "spine_head": (0, 3, 6, 9, 12, 15),
                "arms": (13, 14, 16, 17, 18, 19, 20, 21)}
DOCS = REPO_ROOT / "docs"
# Pelvis speeds above this (m/s, frame to frame) or joints this far from the pelvis mean the
# rollout has exploded: no person moves or stretches like that.
EXPLOSION_SPEED = 6.0
EXPLOSION_REACH = 1.6


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--weights", type=Path, default=REPO_ROOT / "models" / "motion_primitive.pt")
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--seeds-per-label", type=int, default=6)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--name", default=None, help="section name (default: weights file stem)")
    p.add_argument("--no-docs", action="store_true", help="only print and write the JSON")
    p.add_argument("--labels", default=None,
                   help="comma-separated motion types to roll out (quick checks; implies --no-docs, "
                        "label accuracy then covers only these)")
    p.add_argument("--out-json", type=Path, default=None, help="where to write the JSON (default: next to the weights)")
    return p.parse_args(argv)


# ----------------------------------------------------------------------------- helpers

def speeds_and_accelerations(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    v = np.diff(joints, axis=0) * FPS
    a = np.diff(v, axis=0) * FPS
    return np.linalg.norm(v, axis=-1), np.linalg.norm(a, axis=-1)


def label_segments(clips, label: int, min_len: int):
    """(clip, start, end) of runs of `label` at least min_len frames long."""
    out = []
    for clip in clips:
        lab = np.asarray(clip.labels)
        mask = np.concatenate([[False], lab == label, [False]])
        edges = np.flatnonzero(np.diff(mask.astype(int)))
        for s, e in zip(edges[::2], edges[1::2]):
            if e - s >= min_len:
                out.append((clip, s, e))
    return out


def wasserstein(a: np.ndarray, b: np.ndarray, rng: np.random.Generator, n: int = 20000) -> float:
    from scipy.stats import wasserstein_distance
    a = a[rng.choice(len(a), min(n, len(a)), replace=False)] if len(a) else a
    b = b[rng.choice(len(b), min(n, len(b)), replace=False)] if len(b) else b
    return float(wasserstein_distance(a, b)) if len(a) and len(b) else float("nan")


# ----------------------------------------------------------------------------- measures

def reconstruction_error(model: MotionPrimitiveModel, clips, stride: int = 10, batch: int = 512) -> dict:
    n_seed, n_future = model.n_seed, model.n_future
    errors, per_label = [], {}
    items = []
    for clip in clips:
        for s in range(0, len(clip.trans) - n_seed - n_future + 1, stride):
            items.append((clip, s))
    for i in range(0, len(items), batch):
        chunk = items[i:i + batch]

        def stack(field, a, b):
            return np.stack([np.asarray(getattr(c, field))[s + a:s + b] for c, s in chunk])
        betas = np.stack([c.betas for c, _ in chunk])
        seed = SeedFrames.from_arrays(stack("trans", 0, n_seed), stack("root_orient", 0, n_seed),
                                      stack("pose_body", 0, n_seed), betas)
        fut = SeedFrames.from_arrays(stack("trans", n_seed, n_seed + n_future),
                                     stack("root_orient", n_seed, n_seed + n_future),
                                     stack("pose_body", n_seed, n_seed + n_future), betas)
        labels = [int(np.asarray(c.labels)[s + n_seed + n_future // 2]) for c, s in chunk]
        styles = [c.style if c.style in model.styles else "any" for c, _ in chunk]
        out = model.reconstruct(seed, fut, labels, styles)
        real = stack("joints", n_seed, n_seed + n_future)
        err = np.linalg.norm(out.joints.numpy() - real, axis=-1).mean(axis=(1, 2)) * 100
        errors.append(err)
        for e, lab in zip(err, labels):
            per_label.setdefault(model.labels[lab], []).append(e)
    errors = np.concatenate(errors)
    return {"mean_cm": float(errors.mean()), "median_cm": float(np.median(errors)), "windows": int(len(errors)),
            "per_label_cm": {k: float(np.mean(v)) for k, v in per_label.items()}}


def pick_seeds(model, val, train, label: int, count: int, rng):
    """Seed frames from real clips in the middle of a run of `label` (val first, then train)."""
    for clips, where in ((val, "val"), (train, "train")):
        segments = label_segments(clips, label, model.n_seed + 5)
        if segments:
            picks = [segments[i % len(segments)] for i in rng.permutation(max(count, len(segments)))[:count]]
            frames = [(c, int(rng.integers(s + model.n_seed - 1, e - 1)) if e - 1 > s + model.n_seed - 1
                       else s + model.n_seed - 1) for c, s, e in picks]
            return frames, where
    return [], "none"


def seed_batch(model, frames) -> SeedFrames:
    seeds = [SeedFrames.from_clip(c, f, model.n_seed) for c, f in frames]
    return SeedFrames(torch.cat([s.trans for s in seeds]), torch.cat([s.root_orient for s in seeds]),
                      torch.cat([s.pose_body for s in seeds]), torch.cat([s.betas for s in seeds]))


def explosion(joints: np.ndarray) -> bool:
    if not np.isfinite(joints).all():
        return True
    pelvis_speed = np.linalg.norm(np.diff(joints[:, 0], axis=0), axis=-1) * FPS
    reach = np.linalg.norm(joints - joints[:, :1], axis=-1)
    return bool(pelvis_speed.max() > EXPLOSION_SPEED or reach.max() > EXPLOSION_REACH)


def real_reference(clips, label: int) -> dict:
    # transitions (sit_down, stand_up) last well under a second: take every run of 10+ frames
    segs = label_segments(clips, label, 10)
    if not segs:
        return {}
    pelvis_z = np.concatenate([np.asarray(c.joints)[s:e, 0, 2] for c, s, e in segs])
    sp, ac = [], []
    slides, contacts = [], []
    for c, s, e in segs:
        j = np.asarray(c.joints)[s:e]
        v, a = speeds_and_accelerations(j)
        sp.append(v); ac.append(a)
        slides.append(foot_sliding(j, FPS, JOINT_NAMES))
        contacts.append(contact_score(j, FPS, JOINT_NAMES))
    return {"pelvis_z": pelvis_z, "speed": np.concatenate(sp), "accel": np.concatenate(ac),
            "foot_sliding_cm": float(np.mean(slides)), "contact": float(np.mean(contacts)), "segments": len(segs)}


def rollout_measures(joints: np.ndarray, ref: dict | None, rng) -> dict:
    """Plausibility of rollouts (B, T, 22, 3) against the real clips of their label (`ref`)."""
    entry = {"exploded": int(sum(explosion(j) for j in joints)),
             "nan": int(sum(not np.isfinite(j).all() for j in joints)),
             "contact_score": float(np.mean([contact_score(j, FPS, JOINT_NAMES) for j in joints])),
             "foot_sliding_cm": float(np.mean([foot_sliding(j, FPS, JOINT_NAMES) for j in joints]))}
    if ref:
        lo, hi = np.percentile(ref["pelvis_z"], [0.5, 99.5])
        z = joints[:, :, 0, 2]
        entry["pelvis_z_real_range"] = [float(lo), float(hi)]
        entry["pelvis_z_generated_range"] = [float(np.percentile(z, 0.5)), float(np.percentile(z, 99.5))]
        entry["pelvis_z_in_range"] = float(((z >= lo - 0.03) & (z <= hi + 0.03)).mean())
        entry["real_contact_score"] = ref["contact"]
        entry["real_foot_sliding_cm"] = ref["foot_sliding_cm"]
        entry["sliding_ratio"] = entry["foot_sliding_cm"] / max(ref["foot_sliding_cm"], 1e-6)
        sp, ac = zip(*(speeds_and_accelerations(j) for j in joints))
        sp, ac = np.concatenate(sp), np.concatenate(ac)
        entry["wasserstein_speed"] = {g: wasserstein(sp[:, idx].ravel(), ref["speed"][:, idx].ravel(), rng)
                                      for g, idx in JOINT_GROUPS.items()}
        entry["wasserstein_accel"] = {g: wasserstein(ac[:, idx].ravel(), ref["accel"][:, idx].ravel(), rng)
                                      for g, idx in JOINT_GROUPS.items()}
    return entry


def diversity(model, seed: SeedFrames, label, generator, n: int = 10) -> float:
    """Mean pairwise joint distance (cm) after 1 s between n samples from one seed."""
    rep = SeedFrames(seed.trans[:1].repeat(n, 1, 1), seed.root_orient[:1].repeat(n, 1, 1),
                     seed.pose_body[:1].repeat(n, 1, 1), seed.betas[:1].repeat(n, 1))
    out = model.rollout(rep, label, n_primitives=int(np.ceil(FPS / model.n_future)), generator=generator)
    j = out.joints[:, FPS - 1].numpy()
    d = np.linalg.norm(j[:, None] - j[None], axis=-1).mean(-1)
    return float(d[np.triu_indices(n, 1)].mean() * 100)


def real_spread(clips, label: int, rng, n: int = 100) -> float:
    """The same distance between real clips of the label, each aligned at its own start frame:
    how different one second of real motion of this kind can be."""
    from core.motion.canonical import heading_frame, points_to_canonical
    segs = label_segments(clips, label, FPS + 1)
    if len(segs) < 2:
        return float("nan")
    picks = [segs[i % len(segs)] for i in rng.permutation(max(n, len(segs)))[:n]]
    ends = []
    for c, s, e in picks:
        t = int(rng.integers(s, e - FPS))
        j = torch.as_tensor(np.asarray(c.joints)[t:t + FPS + 1], dtype=torch.float32)[None]
        r, o = heading_frame(j[:, 0])
        ends.append(points_to_canonical(j, r, o)[0, FPS].numpy())
    j = np.stack(ends)
    d = np.linalg.norm(j[:, None] - j[None], axis=-1).mean(-1)
    return float(d[np.triu_indices(len(j), 1)].mean() * 100)


def to_native(value):
    if isinstance(value, dict):
        return {k: to_native(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_native(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


# ----------------------------------------------------------------------------- main

def evaluate(model: MotionPrimitiveModel, corpus, seconds: float, seeds_per_label: int, seed: int,
             images_dir: Path | None = None, sheet_name: str = "motion_primitive",
             only_labels: tuple[str, ...] | None = None) -> dict:
    from tqdm import tqdm
    rng = np.random.default_rng(seed)
    generator = torch.Generator().manual_seed(seed)
    val, train = corpus.split("val"), corpus.split("train")
    results: dict = {"model": model.meta, "val_clips": len(val)}
    t0 = time.monotonic()
    results["reconstruction"] = reconstruction_error(model, val)
    n_primitives = int(np.ceil(seconds * FPS / model.n_future))
    per_label, rollouts = {}, {}
    for li, name in enumerate(tqdm(model.labels, desc="rollouts")):
        if only_labels is not None and name not in only_labels:
            continue
        frames, where = pick_seeds(model, val, train, li, seeds_per_label, rng)
        if not frames:
            per_label[name] = {"seeds": "none in the corpus"}
            continue
        seed_frames = seed_batch(model, frames)
        decoded = model.rollout(seed_frames, name, n_primitives, generator=generator, foot_lock=False)
        joints = model.lock_feet(decoded, seed_frames).joints.numpy()   # what the rollout API returns
        rollouts[name] = (joints, frames)
        ref = real_reference(val, li) or real_reference(train, li)
        entry = {"seed_from": where, "rollouts": len(frames), "seconds": n_primitives * model.n_future / FPS}
        entry.update(rollout_measures(joints, ref, rng))
        entry["decoder_only"] = rollout_measures(decoded.joints.numpy(), ref, rng)
        entry["diversity_cm"] = diversity(model, seed_frames, name, generator)
        entry["real_spread_cm"] = real_spread(val, li, rng) if label_segments(val, li, FPS + 1) else real_spread(train, li, rng)
        per_label[name] = entry
    results["rollouts"] = per_label
    results["label_control"] = label_control(model, train, val, rollouts)
    results["style_control"] = style_control(model, train, val, generator, rng)
    results["seat_heights"] = seat_heights_held(model, train, val, rng)
    results["eval_seconds"] = time.monotonic() - t0
    if images_dir is not None:
        from core.motion.contact_sheet import write_contact_sheets
        from core.motion.contact_sheet import write_style_sheet
        results["images"] = write_contact_sheets(model, rollouts, val + train, images_dir, sheet_name)
        style_sheet = write_style_sheet(model, val + train, images_dir, sheet_name)
        if style_sheet:
            results["images"].append(style_sheet)
    return to_native(results)


def label_control(model, train, val, rollouts) -> dict:
    def real_windows(clips):
        xs, ys = [], []
        for c in clips:
            w, y = clip_windows(np.asarray(c.joints), np.asarray(c.labels))
            if len(w):
                xs.append(window_features(w)); ys.append(y)
        return np.concatenate(xs), np.concatenate(ys)
    x_train, y_train = real_windows(train)
    clf = SoftmaxClassifier(len(model.labels)).fit(x_train, y_train)
    x_val, y_val = real_windows(val)
    gen_x, gen_y, first_x, first_y = [], [], [], []
    for name, (joints, _) in rollouts.items():
        for j in joints:
            if not np.isfinite(j).all():
                continue
            w, _ = clip_windows(j, np.zeros(len(j), dtype=int), stride=WINDOW)
            gen_x.append(window_features(w)); gen_y.append(np.full(len(w), model.labels.index(name)))
            # Transitions (sit_down, stand_up, get_up) last about a second: after that the body
            # is seated or standing, whatever was asked, so their first second is what counts.
            first_x.append(gen_x[-1][:1]); first_y.append(gen_y[-1][:1])
    gen_x, gen_y = np.concatenate(gen_x), np.concatenate(gen_y)
    first_x, first_y = np.concatenate(first_x), np.concatenate(first_y)
    pred_val, pred_gen, pred_first = clf.predict(x_val), clf.predict(gen_x), clf.predict(first_x)
    per = {}
    for li, name in enumerate(model.labels):
        m_val, m_gen, m_first = y_val == li, gen_y == li, first_y == li
        per[name] = {"real_val": float((pred_val[m_val] == li).mean()) if m_val.any() else None,
                     "generated": float((pred_gen[m_gen] == li).mean()) if m_gen.any() else None,
                     "generated_first_second": float((pred_first[m_first] == li).mean()) if m_first.any() else None}
    return {"real_val_accuracy": float((pred_val == y_val).mean()),
            "generated_accuracy": float((pred_gen == gen_y).mean()),
            "generated_first_second_accuracy": float((pred_first == first_y).mean()), "per_label": per,
            "chance": 1.0 / len(model.labels)}


def style_control(model, train, val, generator, rng, seconds: float = 10.0) -> dict:
    """Walking style: classifier on real walking windows of each style, applied to generated walks."""
    walk = model.labels.index("walk")
    styles = [s for s in model.styles if s != "none"]

    def windows(clips):
        xs, ys = [], []
        for c in clips:
            if c.style not in styles:
                continue
            w, y = clip_windows(np.asarray(c.joints), np.asarray(c.labels))
            keep = y == walk
            if keep.any():
                xs.append(window_features(w[keep])); ys.append(np.full(int(keep.sum()), styles.index(c.style)))
        return (np.concatenate(xs), np.concatenate(ys)) if xs else (None, None)
    x_train, y_train = windows(train)
    x_val, y_val = windows(val)
    if x_train is None or x_val is None:
        return {"note": "no styled walking clips"}
    clf = SoftmaxClassifier(len(styles)).fit(x_train, y_train)
    frames, _ = pick_seeds(model, val, train, walk, 4, rng)
    seed = seed_batch(model, frames)
    n_prim = int(np.ceil(seconds * FPS / model.n_future))
    gx, gy = [], []
    for si, s in enumerate(styles):
        out = model.rollout(seed, "walk", n_prim, style=s, generator=generator)
        for j in out.joints.numpy():
            w, _ = clip_windows(j[FPS:], np.zeros(len(j) - FPS, dtype=int), stride=WINDOW)
            gx.append(window_features(w)); gy.append(np.full(len(w), si))
    gx, gy = np.concatenate(gx), np.concatenate(gy)
    return {"styles": len(styles), "real_val_accuracy": float((clf.predict(x_val) == y_val).mean()),
            "generated_accuracy": float((clf.predict(gx) == gy).mean()), "chance": 1.0 / len(styles)}


def seat_heights_held(model, train, val, rng, seconds: float = 3.0, count: int = 8) -> dict:
    """Seated seeds moved onto seats 6 cm lower and higher (core.motion.seat_height): does a
    seated rollout stay at the seat height of its seed, or slide back to the corpus' heights?
    Mean and mean absolute pelvis height change from the seed over `seconds`, cm."""
    from core.motion.seat_height import SEAT_SHIFTS_M, seat_height_variant
    if "seated" not in model.labels:
        return {"note": "no seated label"}
    frames, where = pick_seeds(model, val, train, model.labels.index("seated"), count, rng)
    if not frames:
        return {"note": "no seated seeds"}
    base = seed_batch(model, frames)
    n_prim = int(np.ceil(seconds * FPS / model.n_future))
    out = {"seed_from": where, "seeds": len(frames), "seconds": n_prim * model.n_future / FPS}
    body = kinematics.body_model()
    for shift in (SEAT_SHIFTS_M[0], 0.0, SEAT_SHIFTS_M[1]):
        parts = []
        for b in range(base.trans.shape[0]):
            if shift == 0.0:
                parts.append((base.trans[b], base.root_orient[b], base.pose_body[b]))
                continue
            v = seat_height_variant(base.trans[b].double().numpy(), base.root_orient[b].double().numpy(),
                                    base.pose_body[b].double().numpy(), base.betas[b].double().numpy(),
                                    np.ones(base.trans.shape[1]), shift, body)
            if v is not None:
                parts.append(tuple(torch.as_tensor(x, dtype=torch.float32) for x in v[:3]))
        if not parts:
            continue
        seed = SeedFrames(*(torch.stack([p[i] for p in parts]) for i in range(3)), base.betas[:len(parts)])
        start_z = model.seed_frames(seed)[0].joints[:, -1, 0, 2]
        motion = model.rollout(seed, "seated", n_prim, generator=torch.Generator().manual_seed(0))
        dz = (motion.joints[:, :, 0, 2] - start_z[:, None]).numpy() * 100
        out[f"{100 * shift:+.0f}cm"] = {"seeds": len(parts), "mean_change_cm": float(dz.mean()),
                                         "mean_abs_change_cm": float(np.abs(dz).mean()),
                                         "final_change_cm": float(dz[:, -FPS:].mean())}
    return out


def _report_module():
    """benchmarks/ lives beside core/ in the repository, not in the installed package."""
    if str(REPO_ROOT) not in sys.path:
        sys.path.insert(0, str(REPO_ROOT))
    from benchmarks import report
    return report


def markdown_report(results: dict) -> str:
    markdown_table = _report_module().markdown_table
    rec = results["reconstruction"]
    lines = [f"Reconstruction on {rec['windows']} validation primitives (posterior mean): "
             f"**{rec['mean_cm']:.2f} cm** mean joint error (median {rec['median_cm']:.2f} cm).", ""]
    rows = []
    for name, e in results["rollouts"].items():
        if "contact_score" not in e:
            rows.append([name] + ["—"] * 11)
            continue
        ws = e.get("wasserstein_speed", {})
        rows.append([name, f"{e['rollouts']}×{e['seconds']:.0f}s ({e['seed_from']})", f"{e['exploded']}/{e['nan']}",
                     f"{e.get('pelvis_z_in_range', float('nan')):.3f}",
                     f"{e['contact_score']:.3f} / {e.get('real_contact_score', float('nan')):.3f}",
                     f"{e['foot_sliding_cm']:.2f} / {e.get('real_foot_sliding_cm', float('nan')):.2f}",
                     f"{e.get('sliding_ratio', float('nan')):.2f}",
                     f"{e['decoder_only']['contact_score']:.3f} / {e['decoder_only'].get('sliding_ratio', float('nan')):.2f}",
                     " / ".join(f"{ws.get(g, float('nan')):.2f}" for g in JOINT_GROUPS),
                     " / ".join(f"{e.get('wasserstein_accel', {}).get(g, float('nan')):.1f}" for g in JOINT_GROUPS),
                     f"{e['diversity_cm']:.1f} / {e['real_spread_cm']:.1f}",
                     f"{(results['label_control']['per_label'][name]['generated'] or 0):.2f} / "
                     f"{(results['label_control']['per_label'][name].get('generated_first_second') or 0):.2f}"])
    lines.append("Rollouts as the API returns them (feet locked, core.motion.foot_lock); the decoder's own "
                 "frames before locking in their own column.")
    lines.append("")
    lines.append(markdown_table(
        ["label", "rollouts", "exploded/NaN", "pelvis z in real range", "contact gen / real",
         "sliding cm gen / real", "sliding ratio", "decoder only: contact / sliding ratio", "W1 speed m/s legs/spine/arms", "W1 accel m/s² legs/spine/arms",
         "diversity 1 s cm gen / real spread", "classified as label: all 60 s / first 1 s"], rows))
    lc, sc = results["label_control"], results["style_control"]
    lines += ["", f"Label classifier (trained on real train clips, {len(results['rollouts'])} labels, chance "
              f"{lc['chance']:.2f}): accuracy {lc['real_val_accuracy']:.3f} on real validation windows, "
              f"{lc['generated_accuracy']:.3f} on generated windows, {lc.get('generated_first_second_accuracy', float('nan')):.3f} "
              f"on the first second of each rollout."]
    if "real_val_accuracy" in sc:
        lines.append(f"Walking-style classifier ({sc['styles']} styles, chance {sc['chance']:.2f}): "
                     f"{sc['real_val_accuracy']:.3f} on real validation walks, {sc['generated_accuracy']:.3f} on "
                     f"generated walks with the style requested.")
    seats = results.get("seat_heights", {})
    held = [(k, v) for k, v in seats.items() if isinstance(v, dict)]
    if held:
        lines.append(f"Seated rollouts ({seats['seconds']:.0f} s, {seats['seeds']} seeds from {seats['seed_from']}) from seeds moved "
                     "to other seat heights, pelvis height change from the seed (mean / mean absolute / last second, cm): "
                     + "; ".join(f"seat {k}: {v['mean_change_cm']:+.1f} / {v['mean_abs_change_cm']:.1f} / "
                                 f"{v['final_change_cm']:+.1f}" for k, v in held) + ".")
    lines.append(f"Evaluation took {results['eval_seconds'] / 60:.1f} min.")
    return "\n".join(lines)


def write_motion_doc_section(name: str, markdown: str) -> None:
    doc = DOCS / "MOTION.md"
    text = doc.read_text() if doc.exists() else "# Motion primitives\n"
    block = f"<!-- BEGIN eval:{name} -->\n{markdown.strip()}\n<!-- END eval:{name} -->"
    pattern = re.compile(rf"<!-- BEGIN eval:{re.escape(name)} -->.*?<!-- END eval:{re.escape(name)} -->", re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    doc.write_text(text)


def main(argv=None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    from core.mocap.corpus import load_or_build_corpus
    model = MotionPrimitiveModel.load(args.weights)
    corpus = load_or_build_corpus()
    name = args.name or args.weights.stem
    only = None
    if args.labels:
        only = tuple(x.strip() for x in args.labels.split(",") if x.strip())
        unknown = [x for x in only if x not in model.labels]
        if unknown:
            from core.errors import InputError
            raise InputError(f"--labels: {', '.join(unknown)} not among {', '.join(model.labels)}")
        args.no_docs = True
    images = None if args.no_docs else DOCS / "images"
    results = evaluate(model, corpus, args.seconds, args.seeds_per_label, args.seed, images, name, only)
    (args.out_json or args.weights.with_suffix(".eval.json")).write_text(json.dumps(results, indent=1))
    report = markdown_report(results)
    print(report)
    if not args.no_docs:
        write_section = _report_module().write_section
        command = "python -m core.motion.evaluate " + " ".join(argv if argv is not None else sys.argv[1:])
        write_section(f"motion-eval-{name}", f"Motion primitives: {name}", report, command=command)
        write_motion_doc_section(name, f"### {name}\n\nCommand: `{command}`\n\n" + report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
