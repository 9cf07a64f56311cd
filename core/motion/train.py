"""Train the motion-primitive CVAE on the corpus, on CPU, in one command.

    python -m core.motion.train --out models/motion_primitive.pt            # everything
    python -m core.motion.train --out models/motion_primitive.pt --resume   # after an interruption
    python -m core.motion.train --out models/motion_primitive_cmu.pt --sources cmu
    python -m core.motion.train --out new.pt --init models/motion_primitive.pt --single-iters 0 \
        --rollout-iters 3000 --prior-share 0.5 --contact-weight 1 ...   # fine-tune shipped weights

Two stages: single primitives from real seeds, then rollout fine-tuning where the model is fed
its own output for several primitives in a row (real seed only for the first), so that errors
it makes in long rollouts are ones it has learned to recover from. A checkpoint is written every
few minutes (and on Ctrl-C); --resume continues from it with the same random state.

Besides reconstruction, the losses include physical terms on the model's own motion (seed frames
plus generated frames, core.motion.losses.physical_losses): feet near the floor should not slide,
some foot should be still, feet should not sink below their planted height. With --prior-share,
that share of each batch decodes z drawn from the prior instead of the posterior, as rollouts do
at run time; those rows get only the physical terms (they have no target to reconstruct).
"""
from __future__ import annotations

import argparse
import json
import math
import random
import signal
import sys
import time
from pathlib import Path

import numpy as np
import torch

from core.errors import InputError
from core.motion.canonical import heading_frame
from core.motion.features import BodyFrames, Normaliser, frames_to_features
from core.motion.generator import MotionPrimitiveModel
from core.motion.losses import (LossWeights, excess_acceleration_loss, held_height_loss, joint_acceleration,
                                physical_losses, primitive_losses)
from core.motion.model import ModelConfig
from core.motion.primitive import MotionPrimitiveNet
from core.motion.windows import WindowSet, balanced_weights, build_window_set

LABEL_DROPOUT = 0.1   # share of primitives trained with label "any"
STYLE_DROPOUT = 0.3   # share trained with style "any"


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, required=True, help="weights file to write (.pt)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--sources", default="all", choices=["all", "cmu"], help="cmu: CMU clips only (commercial use)")
    p.add_argument("--single-iters", type=int, default=3000, help="iterations on single primitives")
    p.add_argument("--rollout-iters", type=int, default=2000, help="iterations of rollout fine-tuning")
    p.add_argument("--rollout-primitives", type=int, default=4)
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--z-dim", type=int, default=32)
    p.add_argument("--kl-weight", type=float, default=LossWeights.kl,
                   help="weight of KL per latent dimension; too small and samples from the prior glide")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads; on a busy CPU more threads spin against each other (measured here: "
                        "1 thread ran over 10 times faster than 2 on a loaded 2-core machine)")
    p.add_argument("--checkpoint-minutes", type=float, default=3.0)
    p.add_argument("--resume", action="store_true")
    p.add_argument("--init", type=Path, default=None,
                   help="start from these weights (a .pt written by this script) with a fresh optimiser and schedule")
    p.add_argument("--prior-share", type=float, default=0.0,
                   help="share of each batch decoded from z ~ N(0, I) (physical losses only)")
    p.add_argument("--foot-skate-weight", type=float, default=LossWeights.foot_skate,
                   help="foot motion where the real foot is planted (m/frame)")
    p.add_argument("--self-skate-weight", type=float, default=LossWeights.self_skate,
                   help="own foot speed weighted by closeness to the floor (m/frame)")
    p.add_argument("--contact-weight", type=float, default=LossWeights.contact,
                   help="slowest own foot joint above 7.5 cm/s (m/s)")
    p.add_argument("--planted-floor-weight", type=float, default=LossWeights.planted_floor,
                   help="own foot joints below their planted height (m)")
    p.add_argument("--lowest-foot-weight", type=float, default=LossWeights.lowest_foot,
                   help="own lowest foot joint away from its planted height, up or down (m)")
    p.add_argument("--contact-skate-weight", type=float, default=LossWeights.contact_skate,
                   help="own foot step on the pairs the sliding metric counts as contact (m/frame)")
    p.add_argument("--recon-scale", type=float, default=1.0,
                   help="multiplies the reconstruction and KL terms of posterior rows (holds labels while fine-tuning)")
    p.add_argument("--label-guidance-weight", type=float, default=0.0,
                   help="cross-entropy of a classifier of the requested motion type on 1 s of rollout (core.motion.guidance)")
    p.add_argument("--style-guidance-weight", type=float, default=0.0,
                   help="the same for the requested walking style")
    p.add_argument("--accel-weight", type=float, default=0.0,
                   help="rows decoded from the prior: mean joint acceleration above 1.25x the data's (m/s²)")
    p.add_argument("--hold-weight", type=float, default=0.0,
                   help="guided seated/lying rows: pelvis height more than 3 cm from the seed's (m)")
    p.add_argument("--guidance-share", type=float, default=0.25,
                   help="share of each rollout batch asked for a random type and style from a real seed (prior z)")
    p.add_argument("--max-minutes", type=float, default=85.0,
                   help="stop (checkpoint + weights marked incomplete) after this much training time")
    p.add_argument("--no-time-warp", action="store_true")
    p.add_argument("--seat-heights", action="store_true",
                   help="add sitting clips replayed on seats 6 cm higher and lower (core.motion.seat_height)")
    p.add_argument("--max-clips", type=int, default=None, help="use only the first N clips (smoke runs)")
    return p.parse_args(argv)


def checkpoint_path(out: Path) -> Path:
    """Checkpoints (weights, optimiser, random state: tens of MB) live in the cache, not in models/."""
    from core.paths import cache_dir
    return cache_dir() / "motion-training" / f"{out.stem}.ckpt"


def loss_curve_path(out: Path) -> Path:
    from core.paths import REPO_ROOT
    return REPO_ROOT / "docs" / "images" / f"motion_loss_{out.stem}.png"


def load_training_clips(sources: str, max_clips: int | None):
    from core.mocap.corpus import MOTION_LABELS, STYLES, load_or_build_corpus
    corpus = load_or_build_corpus()
    clips = corpus.split("train")
    if sources == "cmu":
        clips = [c for c in clips if c.source.lower().startswith("cmu")]
    if max_clips:
        clips = clips[:max_clips]
    if not clips:
        raise InputError(f"corpus: no training clips for sources={sources!r}")
    return clips, tuple(MOTION_LABELS), tuple(STYLES), corpus.info.get("fingerprint", "unknown")


def cached_window_set(clips, styles, labels, key: str, time_warp: bool, seat_heights: bool = False) -> WindowSet:
    """Windows are slow to build (time warps need forward kinematics): keep them in the cache,
    keyed by the corpus fingerprint and the options, so --resume starts training at once."""
    from dataclasses import asdict
    from core.paths import cache_dir
    seat = "-seat" if seat_heights else ""
    path = cache_dir() / "motion-training" / f"windows-{key}-{len(clips)}-warp{int(time_warp)}{seat}.pt"
    if path.is_file():
        try:
            return WindowSet(**torch.load(path, weights_only=False))
        except (OSError, RuntimeError, TypeError, EOFError):
            pass  # a broken cache file is rebuilt
    data = build_window_set(clips, styles, labels, time_warp=time_warp, seat_heights=seat_heights)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(asdict(data), path)
    return data


def canonical_windows(frames: BodyFrames, n_seed: int) -> BodyFrames:
    rotation, origin = heading_frame(frames.joints[:, n_seed - 1])
    return frames.to_canonical(rotation, origin)


def fit_normaliser(data: WindowSet, length: int, n_seed: int, generator: torch.Generator, n: int = 20000) -> Normaliser:
    starts = data.valid_starts(length)
    pick = starts[torch.randint(len(starts), (min(n, len(starts)),), generator=generator)]
    frames, _, _ = data.gather(pick, length)
    return Normaliser.fit(frames_to_features(canonical_windows(frames, n_seed)))


def build_seed_bank(clips, labels: tuple[str, ...], n_seed: int, per_label: int, seed: int) -> dict:
    """Real seed frames per label from the middle of labelled runs of the training clips."""
    rng = np.random.default_rng(seed)
    bank = {}
    for li, name in enumerate(labels):
        candidates = [(c, t) for c in clips for t in np.flatnonzero(np.asarray(c.labels) == li) if t >= n_seed - 1]
        if not candidates:
            continue
        picks = [candidates[i] for i in rng.choice(len(candidates), min(per_label, len(candidates)), replace=False)]
        s = [slice(t - n_seed + 1, t + 1) for _, t in picks]
        bank[name] = {
            "trans": torch.tensor(np.stack([np.asarray(c.trans)[x] for (c, _), x in zip(picks, s)]), dtype=torch.float32),
            "root_orient": torch.tensor(np.stack([np.asarray(c.root_orient)[x] for (c, _), x in zip(picks, s)]), dtype=torch.float32),
            "pose_body": torch.tensor(np.stack([np.asarray(c.pose_body)[x] for (c, _), x in zip(picks, s)]), dtype=torch.float32),
            "betas": torch.tensor(np.stack([np.asarray(c.betas) for c, _ in picks]), dtype=torch.float32),
            "clips": [c.name for c, _ in picks],
        }
    return bank


def plot_losses(history: list[dict], path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    it = np.array([h["iter"] for h in history])
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, key, label in ((axes[0], "total", "total loss"), (axes[1], "joint_m", "joint error (m)"),
                           (axes[2], "kl", "KL per latent dim")):
        values = np.array([h[key] for h in history])
        ax.plot(it, values, lw=0.6, alpha=0.4)
        if len(values) > 20:
            k = max(5, len(values) // 50)
            ax.plot(it[k - 1:], np.convolve(values, np.ones(k) / k, mode="valid"), lw=1.5)
        ax.set_yscale("log")
        ax.set_xlabel("iteration")
        ax.set_title(label)
        stage2 = [h["iter"] for h in history if h["stage"] == 2]
        if stage2:
            ax.axvline(stage2[0], color="k", ls="--", lw=0.8)
    fig.suptitle(title + " (dashed: start of rollout fine-tuning)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def data_acceleration(data: WindowSet) -> torch.Tensor:
    """Mean acceleration per joint (22,) in m/s² over every frame of the training clips
    (second differences that would cross from one clip into the next left out)."""
    same = (data.clip_of_frame[2:] == data.clip_of_frame[:-2])
    return joint_acceleration(data.joints)[same].mean(0)


def rows(frames: BodyFrames, keep: torch.Tensor) -> BodyFrames:
    """The batch rows of `frames` where `keep` (B,) is true."""
    if bool(keep.all()):
        return frames
    return BodyFrames(frames.pelvis[keep], frames.root[keep], frames.pose[keep], frames.joints[keep])


class Trainer:
    def __init__(self, args, data: WindowSet, labels: tuple[str, ...], styles: tuple[str, ...]):
        self.args = args
        self.data = data
        self.labels = labels
        self.styles = styles
        self.config = ModelConfig(frame_dim=201, param_dim=135, n_labels=len(labels), n_styles=len(styles),
                                  z_dim=args.z_dim)
        c = self.config
        self.generator = torch.Generator().manual_seed(args.seed)
        torch.manual_seed(args.seed)
        self.net = MotionPrimitiveNet(self.config)
        self.net.normaliser = fit_normaliser(data, c.n_frames, c.n_seed, self.generator)
        self.optimizer = torch.optim.AdamW(self.net.parameters(), lr=args.lr, weight_decay=1e-4)
        self.total_iters = args.single_iters + args.rollout_iters
        self.iteration = 0
        self.history: list[dict] = []
        # every command that trained these weights (a resumed run may change the schedule)
        self.commands: list[str] = []
        self.elapsed = 0.0
        self.init_meta: dict = {}
        self.weights = LossWeights(kl=args.kl_weight, foot_skate=args.foot_skate_weight,
                                   self_skate=args.self_skate_weight, contact=args.contact_weight,
                                   planted_floor=args.planted_floor_weight, lowest_foot=args.lowest_foot_weight,
                                   contact_skate=args.contact_skate_weight)
        self.physical = any((self.weights.self_skate, self.weights.contact, self.weights.planted_floor,
                             self.weights.lowest_foot, self.weights.contact_skate))
        lengths = {1: c.n_frames, 2: c.n_seed + args.rollout_primitives * c.n_future}
        self.starts = {s: data.valid_starts(n) for s, n in lengths.items()}
        self.sample_weights = {s: balanced_weights(data, st, c.n_seed + c.n_future // 2, c.n_labels)
                               for s, st in self.starts.items()}
        self.lengths = lengths
        self.guidance = None   # core.motion.guidance.Guidance, set by main() when asked for
        self.reference_accel = data_acceleration(data) if args.accel_weight > 0 else None

    # -------------------------------------------------------------- state
    def init_from(self, path: Path) -> None:
        """Weights (and normaliser) of a trained model; optimiser, schedule and history start fresh,
        and the earlier training is kept in the commands and the time of the new weights."""
        source = MotionPrimitiveModel.load(path)
        if source.net.config != self.config:
            raise InputError(f"--init {path}: model configuration differs from this run's")
        self.net.load_state_dict(source.net.state_dict())
        self.init_meta = dict(source.meta)
        earlier = source.meta.get("training_command")
        self.commands = [earlier] if earlier else []

    def state(self) -> dict:
        return {"net": self.net.state_dict(), "optimizer": self.optimizer.state_dict(), "iteration": self.iteration,
                "history": self.history, "elapsed": self.elapsed, "generator": self.generator.get_state(),
                "torch_rng": torch.get_rng_state(), "config": self.config.to_dict(), "args": vars(self.args),
                "commands": self.commands, "init_meta": self.init_meta}

    def load_state(self, state: dict) -> None:
        self.net.load_state_dict(state["net"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.iteration, self.history, self.elapsed = state["iteration"], state["history"], state["elapsed"]
        self.generator.set_state(state["generator"])
        torch.set_rng_state(state["torch_rng"])
        self.commands = list(state.get("commands", []))
        self.init_meta = dict(state.get("init_meta", {}))

    def save_checkpoint(self) -> None:
        path = checkpoint_path(self.args.out)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        torch.save(self.state(), tmp)
        tmp.replace(path)

    # -------------------------------------------------------------- one iteration
    def learning_rate(self) -> float:
        # cosine decay to 5 % over the whole run; rollout fine-tuning continues the same curve
        progress = self.iteration / max(1, self.total_iters)
        return self.args.lr * (0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * progress)))

    def draw_batch(self, stage: int):
        pick = torch.multinomial(self.sample_weights[stage], self.args.batch, replacement=True, generator=self.generator)
        starts = self.starts[stage][pick]
        frames, frame_labels, clips = self.data.gather(starts, self.lengths[stage])
        styles = self.data.clip_style[clips].clone()
        drop_style = torch.rand(len(styles), generator=self.generator) < STYLE_DROPOUT
        styles[drop_style] = self.config.n_styles
        return frames, frame_labels, styles, self.data.clip_betas[clips]

    def primitive_labels(self, frame_labels: torch.Tensor, k: int) -> torch.Tensor:
        c = self.config
        labels = frame_labels[:, k * c.n_future + c.n_seed + c.n_future // 2].clone()
        drop = torch.rand(len(labels), generator=self.generator) < LABEL_DROPOUT
        labels[drop] = c.n_labels
        return labels

    def train_step(self) -> dict:
        c = self.config
        stage = 1 if self.iteration < self.args.single_iters else 2
        frames, frame_labels, styles, betas = self.draw_batch(stage)
        n_primitives = 1 if stage == 1 else self.args.rollout_primitives
        kl_scale = min(1.0, self.iteration / max(1.0, 0.2 * self.args.single_iters))
        current = frames.slice(slice(0, c.n_seed))
        totals: dict[str, torch.Tensor] = {}
        # rows decoded from the prior for the whole rollout, as at run time (none by default)
        prior = torch.rand(len(betas), generator=self.generator) < self.args.prior_share
        # rows asked for a random motion type and style, judged by the guidance classifiers
        guided = torch.zeros_like(prior)
        if stage == 2 and self.guidance is not None:
            wanted_labels, wanted_styles, askable = self.guidance.requests(frame_labels[:, c.n_seed - 1],
                                                                           c.n_styles, self.generator)
            guided = (torch.rand(len(betas), generator=self.generator) < self.args.guidance_share) & askable
            styles = torch.where(guided, wanted_styles, styles)
            prior = prior | guided
        if bool(prior.all()):   # keep one row with a target, so the reconstruction terms exist
            prior[0] = guided[0] = False
        post = ~prior
        generated = []
        for k in range(n_primitives):
            window = frames.slice(slice(k * c.n_future, k * c.n_future + c.n_frames))
            target = canonical_windows(window, c.n_seed)
            labels = self.primitive_labels(frame_labels, k)
            if guided.any():
                labels = torch.where(guided, wanted_labels, labels)
            mu, logvar = self.net.encode_canonical(target, labels, styles)
            z = mu + torch.randn(mu.shape, generator=self.generator) * (0.5 * logvar).exp()
            if prior.any():
                z = torch.where(prior[:, None], torch.randn(mu.shape, generator=self.generator), z)
            result = self.net.step(current, betas, z, labels, styles)
            terms = primitive_losses(rows(result.decoded_canonical, post), rows(target, post), self.net.normaliser,
                                     mu, logvar, self.weights, kl_scale)
            if self.args.recon_scale != 1.0:
                terms["total"] = terms["total"] * self.args.recon_scale
            if self.physical:
                # the motion as a rollout sees it: the seed frames it was given, then the new frames
                seed_c = current.to_canonical(result.rotation, result.origin)
                motion = torch.cat([seed_c.joints, result.decoded_canonical.joints[:, c.n_seed:]], dim=1)
                physics = physical_losses(motion, self.weights)
                terms["total"] = terms["total"] + physics.pop("total")
                terms.update(physics)
            for name, value in terms.items():
                totals[name] = totals.get(name, 0.0) + value / n_primitives
            # the next primitive starts from the model's own last frames: this is what teaches it
            # to recover from its own errors in long rollouts
            current = BodyFrames.cat([current, result.future_world]).slice(slice(-c.n_seed, None))
            generated.append(result.future_world.joints)
        generated = torch.cat(generated, 1)   # (B, frames of the whole rollout, 22, 3) world joints
        if self.reference_accel is not None and prior.any():
            excess = excess_acceleration_loss(generated[prior], self.reference_accel)
            totals["excess_accel"] = excess
            totals["total"] = totals["total"] + self.args.accel_weight * excess
        if self.args.hold_weight > 0 and guided.any():
            held = guided & torch.isin(frame_labels[:, c.n_seed - 1], self.guidance.held_labels)
            if held.any():
                seed_height = frames.pelvis[held, c.n_seed - 1, 2]
                hold = held_height_loss(generated[held][..., 0, 2], seed_height)
                totals["hold"] = hold
                totals["total"] = totals["total"] + self.args.hold_weight * hold
        if guided.any():
            label_ce, style_ce = self.guidance.losses(generated[guided], wanted_labels[guided],
                                                      styles[guided])
            totals["label_ce"], totals["style_ce"] = label_ce, style_ce
            totals["total"] = (totals["total"] + self.args.label_guidance_weight * label_ce
                               + self.args.style_guidance_weight * style_ce)
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate()
        self.optimizer.zero_grad(set_to_none=True)
        totals["total"].backward()
        torch.nn.utils.clip_grad_norm_(self.net.parameters(), 1.0)
        self.optimizer.step()
        return {"iter": self.iteration, "stage": stage, **{k: float(v.detach()) for k, v in totals.items()}}

    # -------------------------------------------------------------- loop
    def run(self) -> None:
        from tqdm import tqdm
        stop = {"now": False}

        def request_stop(signum, frame):
            stop["now"] = True

        previous = signal.signal(signal.SIGINT, request_stop)
        signal.signal(signal.SIGTERM, request_stop)
        last_save = time.monotonic()
        start = time.monotonic() - self.elapsed
        bar = tqdm(total=self.total_iters, initial=self.iteration, desc="train", mininterval=5.0, file=sys.stdout)
        try:
            while self.iteration < self.total_iters and not stop["now"]:
                if self.elapsed > 60 * self.args.max_minutes:
                    print(f"time limit of {self.args.max_minutes} min reached at iteration {self.iteration}")
                    break
                record = self.train_step()
                self.iteration += 1
                self.history.append(record)
                bar.update(1)
                if self.iteration % 20 == 0:
                    bar.set_postfix(stage=record["stage"], loss=f"{record['total']:.3f}",
                                    joint_cm=f"{100 * record['joint_m']:.2f}", kl=f"{record['kl']:.2f}")
                self.elapsed = time.monotonic() - start
                if time.monotonic() - last_save > 60 * self.args.checkpoint_minutes:
                    self.save_checkpoint()
                    plot_losses(self.history, loss_curve_path(self.args.out), self.args.out.name)
                    last_save = time.monotonic()
        finally:
            bar.close()
            signal.signal(signal.SIGINT, previous)
            self.elapsed = time.monotonic() - start
            self.save_checkpoint()
        if self.iteration < self.total_iters:
            print(f"stopped at iteration {self.iteration} of {self.total_iters}; checkpoint "
                  f"{checkpoint_path(self.args.out)}; continue with --resume")


def main(argv=None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    random.seed(args.seed)
    np.random.seed(args.seed)
    t0 = time.monotonic()
    clips, labels, styles, fingerprint = load_training_clips(args.sources, args.max_clips)
    data = cached_window_set(clips, styles, labels, f"{fingerprint}-{args.sources}", not args.no_time_warp,
                             args.seat_heights)
    print(f"{len(clips)} clips, {len(data.pelvis)} frames with time warps, data ready in {time.monotonic() - t0:.0f} s")
    trainer = Trainer(args, data, labels, styles)
    if args.label_guidance_weight > 0 or args.style_guidance_weight > 0:
        from core.motion.guidance import Guidance
        from core.motion.label_classifier import WINDOW
        if args.rollout_primitives * trainer.config.n_future < WINDOW:
            raise InputError(f"--rollout-primitives {args.rollout_primitives}: guidance reads {WINDOW} generated "
                             f"frames, a rollout of {args.rollout_primitives} primitives has fewer")
        trainer.guidance = Guidance.build(clips, labels, styles, args.seed)
        print(f"guidance classifiers: label {trainer.guidance.label_accuracy:.3f}, "
              f"style {trainer.guidance.style_accuracy:.3f} on their training windows")
    ckpt = checkpoint_path(args.out)
    if args.resume:
        if not ckpt.is_file():
            raise InputError(f"--resume: no checkpoint at {ckpt}")
        trainer.load_state(torch.load(ckpt, map_location="cpu", weights_only=False))
        print(f"resumed at iteration {trainer.iteration} ({trainer.elapsed / 60:.1f} min trained)")
    elif args.init is not None:
        trainer.init_from(args.init)
        print(f"starting from {args.init} ({trainer.init_meta.get('training_minutes', '?')} min trained)")
    trainer.commands.append("python -m core.motion.train " + " ".join(argv if argv is not None else sys.argv[1:]))
    trainer.run()
    complete = trainer.iteration >= trainer.total_iters
    plot_losses(trainer.history, loss_curve_path(args.out), args.out.name)
    sources = sorted({c.source for c in clips})
    earlier_minutes = float(trainer.init_meta.get("training_minutes", 0.0))
    meta = {"training_command": " && ".join(trainer.commands),
            "seed": args.seed, "sources": sources, "n_clips": len(clips), "n_frames": int(len(data.pelvis)),
            "iterations": trainer.iteration + int(trainer.init_meta.get("iterations", 0)),
            "training_minutes": round(earlier_minutes + trainer.elapsed / 60, 1),
            "threads": args.threads, "complete": complete, "planned_iterations": trainer.total_iters,
            "final_losses": {k: v for k, v in trainer.history[-1].items()}}
    if trainer.init_meta:
        # weights that were themselves fine-tuned keep their own list of stages
        earlier_stages = trainer.init_meta.get("stages") or [
            {"command": trainer.init_meta.get("training_command"), "iterations": trainer.init_meta.get("iterations"),
             "training_minutes": earlier_minutes, "seed": trainer.init_meta.get("seed")}]
        meta["stages"] = list(earlier_stages) + [
                          {"command": trainer.commands[-1], "iterations": trainer.iteration,
                           "training_minutes": round(trainer.elapsed / 60, 1), "seed": args.seed,
                           "loss_weights": vars(trainer.weights) if hasattr(trainer.weights, "__dict__") else None,
                           "prior_share": args.prior_share, "seat_heights": args.seat_heights,
                           "accel_weight": args.accel_weight, "hold_weight": args.hold_weight,
                           "guidance": {"label_weight": args.label_guidance_weight,
                                        "style_weight": args.style_guidance_weight,
                                        "share": args.guidance_share}}]
    bank = build_seed_bank(clips, labels, trainer.config.n_seed, 16, args.seed)
    model = MotionPrimitiveModel(trainer.net, labels, styles, meta, bank)
    model.save(args.out)
    args.out.with_suffix(".json").write_text(json.dumps(meta, indent=2))
    print(f"saved {args.out} ({args.out.stat().st_size / 1e6:.1f} MB) after {trainer.elapsed / 60:.1f} min of training"
          + ("" if complete else " (incomplete: --resume continues)"))
    return 0 if complete else 130


if __name__ == "__main__":
    raise SystemExit(main())
