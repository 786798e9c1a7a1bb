"""Train the body autoencoder or the hand network from a config.

    python -m tracksuit_train.train --config configs/body_paper.toml [--max-steps N] [--out DIR]

Writes to the run's output dir (``output.dir``): ``log.csv`` and ``log.json`` (train and
validation loss per epoch), ``model.pt`` (the weights of the best validation epoch, with the
config, the statistics and the training info) and ``last.pt``, and ``summary.json``.
Losses are MSE on normalised targets (eq. 2 / eq. 3), plus ``fk_weight`` x the FK-position MSE
(metres^2) when that is set, plus ``root_weight`` x the normalised MSE of the root output when the
model has one (``model.root_output``).

Validation also reports, on datasets with root targets, the joint positions seen from the pelvis
tracker's root frame (so a wrong root counts, as in ``tracksuit eval``): ``mpjpe_root_cm`` with
the root the engine would use (the model's, or the pelvis tracker's for models without a root
output), ``mpjpe_tracker_root_cm`` and ``mpjpe_true_root_cm`` with the tracker's and the true
root, ``root_rot_deg`` / ``root_pos_cm`` (the root used vs the true one) and ``mpjre_deg``
(geodesic, the 20 local rotations and the root's world rotation, as ``tracksuit eval``); each
over all 10 frames of the window, and ``*_d1`` at the newest frame (delay 1).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import random
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from .config import load_config
from .data import Split, load_split, read_skeleton
from .kinematics import BodyFK, as_tensor, rot6d_to_matrix
from .models import build_model, count_parameters


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def _batch(split: Split, idx: np.ndarray) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor]:
    """Inputs, pose targets, root targets (None when the dataset has none) and FK skeleton
    indices (``Split.skeleton_of``; the clip index for hand data)."""
    idx = np.sort(idx)
    x = as_tensor(split.inputs[idx])
    if split.measurements is not None:
        x = torch.cat([x.reshape(len(idx), -1), as_tensor(split.measurements[idx])], dim=1)
    y = as_tensor(split.targets[idx])
    r = as_tensor(split.roots[idx]) if split.roots is not None else None
    which = split.skeleton_of if split.skeleton_of is not None else split.clip
    c = torch.from_numpy(which[idx].astype(np.int64))
    return x, y, r, c


def epoch_order(split: Split, rng: np.random.Generator, count: int, exact_share: float) -> np.ndarray:
    """``count`` training windows for one epoch, in random order: a random subset, or with
    ``exact_share`` > 0 that share drawn from the exact-tracker windows and the rest from the
    augmented ones (each without repeats while it lasts)."""
    if exact_share <= 0:
        return rng.permutation(split.train_idx)[:count]
    if split.exact is None or not (0 < exact_share < 1):
        raise ValueError("train.exact_share needs a share in (0, 1) and a dataset built with exact_copy (body_window_copy.npy)")
    is_exact = split.exact[split.train_idx]
    pools = (split.train_idx[is_exact], split.train_idx[~is_exact])
    if min(len(p) for p in pools) == 0:
        raise ValueError("train.exact_share needs both exact and augmented training windows")
    n_exact = int(round(exact_share * count))
    picks = [_draw(rng, pool, n) for pool, n in zip(pools, (n_exact, count - n_exact))]
    return rng.permutation(np.concatenate(picks))


def _draw(rng: np.random.Generator, pool: np.ndarray, n: int) -> np.ndarray:
    """``n`` windows of ``pool``: whole permutations, then part of one."""
    reps = [rng.permutation(pool) for _ in range(n // len(pool) + 1)]
    return np.concatenate(reps)[:n]


# The pelvis tracker's 6D rotation in its root frame: tracker 1 of 6, numbers 3..9 of its 15.
PELVIS_ROT6D = slice(15 + 3, 15 + 9)
FRAME_FEATURES = 90  # per window frame; a body-aware input has the body measurements after them


def _geodesic_deg(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Angle between rotation matrices ``[..., 3, 3]``, degrees."""
    cos = ((a.transpose(-1, -2) @ b).diagonal(dim1=-2, dim2=-1).sum(-1) - 1) / 2
    return torch.rad2deg(torch.arccos(cos.clamp(-1.0, 1.0)))


def root_metrics(fk: BodyFK, x, y_raw, pose_raw, root_true, root_pred, off) -> dict[str, torch.Tensor]:
    """Per-frame sums over a batch (``[F]`` each) of the root-aware errors (see the module doc);
    ``off``: the bone offsets of the true and of the posed skeleton."""
    n, frames = y_raw.shape[:2]
    pad = torch.zeros(n, frames, 1, 3)
    local_true = torch.cat([pad, fk.positions(y_raw, off[0])], dim=2)
    local_pred = torch.cat([pad, fk.positions(pose_raw, off[1])], dim=2)

    def place(local, root6d, offset):
        return offset.unsqueeze(2) + (rot6d_to_matrix(root6d).unsqueeze(2) @ local.unsqueeze(-1)).squeeze(-1)

    truth = place(local_true, root_true[..., :6], root_true[..., 6:])
    # the pelvis tracker as a root: its rotation, no offset
    window = x.reshape(n, -1)[:, : frames * FRAME_FEATURES].reshape(n, frames, FRAME_FEATURES)
    tracker_root = torch.cat([window[..., PELVIS_ROT6D], torch.zeros(n, frames, 3)], dim=-1)
    used = root_pred if root_pred is not None else tracker_root

    def mpjpe(root):
        return (place(local_pred, root[..., :6], root[..., 6:]) - truth).norm(dim=-1).mean(dim=2).sum(0) * 100

    true_rot = rot6d_to_matrix(root_true[..., :6])
    root_rot = _geodesic_deg(rot6d_to_matrix(used[..., :6]), true_rot)
    joints = _geodesic_deg(rot6d_to_matrix(pose_raw.reshape(n, frames, -1, 6)), rot6d_to_matrix(y_raw.reshape(n, frames, -1, 6)))
    return {
        "mpjpe_root_cm": mpjpe(used),
        "mpjpe_tracker_root_cm": mpjpe(tracker_root),
        "mpjpe_true_root_cm": mpjpe(root_true),
        "root_rot_deg": root_rot.sum(0),
        "root_pos_cm": (used[..., 6:] - root_true[..., 6:]).norm(dim=-1).sum(0) * 100,
        "mpjre_deg": ((joints.sum(-1) + root_rot) / (joints.shape[-1] + 1)).sum(0),
    }


class LossFn:
    """MSE on normalised targets, optionally plus a weighted FK-position MSE (body only)."""

    def __init__(self, cfg: dict, model, split: Split, dataset: str):
        self.model = model
        self.root_weight = float(cfg["train"]["root_weight"]) if getattr(model, "root_output", False) else 0.0
        if getattr(model, "root_output", False) and split.roots is None:
            raise ValueError(f"{dataset} has no body_root_targets.npy: rebuild it with the current `tracksuit dataset`")
        self.fk_weight = float(cfg["train"]["fk_weight"]) if cfg["kind"] == "body" else 0.0
        self.fk = None
        if self.fk_weight > 0:
            self.fk = BodyFK(read_skeleton(dataset))
            self.offsets = as_tensor(split.skeletons)
            self.posed_offsets = as_tensor(split.posed_skeletons)

    def __call__(self, x, y, r, c) -> tuple[torch.Tensor, dict]:
        pred, root = self.model.forward_both(x)
        target = self.model.normalise_targets(y)
        mse = torch.mean((pred - target) ** 2)
        parts = {"mse": float(mse.detach())}
        loss = mse
        if root is not None:
            root_mse = torch.mean((root - self.model.normalise_roots(r)) ** 2)
            parts["root_mse"] = float(root_mse.detach())
            loss = loss + self.root_weight * root_mse
        if self.fk is not None:
            frames = self.model.out_frames
            pred_raw = (pred * self.model.target_std + self.model.target_mean).reshape(len(x), frames, -1)
            fk_pred = self.fk.positions(pred_raw, self.posed_offsets[c])
            with torch.no_grad():
                fk_true = self.fk.positions(y.reshape(len(x), frames, -1), self.offsets[c])
            fk = torch.mean(torch.sum((fk_pred - fk_true) ** 2, dim=-1))
            parts["fk_m2"] = float(fk.detach())
            loss = loss + self.fk_weight * fk
        parts["loss"] = float(loss.detach())
        return loss, parts


@torch.no_grad()
def evaluate(model, split: Split, idx: np.ndarray, batch_size: int, loss_fn: LossFn | None = None) -> dict:
    """Mean normalised MSE (and raw 6D MSE, FK error when a loss_fn with FK is given, the
    root-aware errors when the dataset has root targets) over ``idx``. ``loss`` is the selection
    criterion: the pose MSE, plus ``root_weight`` x the root MSE for root models."""
    model.eval()
    total = {"mse": 0.0, "raw_mse": 0.0}
    count = 0
    root_weight = float(loss_fn.root_weight) if loss_fn is not None else 1.0
    per_frame: dict[str, torch.Tensor] = {}
    for start in range(0, len(idx), batch_size):
        x, y, r, c = _batch(split, idx[start : start + batch_size])
        pred, root = model.forward_both(x)
        n = len(x)
        sq = (pred - model.normalise_targets(y)) ** 2
        total["mse"] += float(torch.mean(sq)) * n
        root_raw = None
        if root is not None and r is not None:
            total["root_mse"] = total.get("root_mse", 0.0) + float(torch.mean((root - model.normalise_roots(r)) ** 2)) * n
            root_raw = (root * model.root_std + model.root_mean).reshape(n, model.out_frames, -1)
        if getattr(model, "out_frames", 1) > 1:
            per = sq.reshape(n, model.out_frames, -1).mean(dim=(0, 2)) * n
            total["mse_per_frame"] = per if "mse_per_frame" not in total else total["mse_per_frame"] + per
        raw = pred * model.target_std + model.target_mean
        total["raw_mse"] += float(torch.mean((raw - y.reshape(n, -1)) ** 2)) * n
        if loss_fn is not None and loss_fn.fk is not None:
            frames = model.out_frames
            off = (loss_fn.offsets[c], loss_fn.posed_offsets[c])
            d = loss_fn.fk.positions(raw.reshape(n, frames, -1), off[1]) - loss_fn.fk.positions(y.reshape(n, frames, -1), off[0])
            total["mpjpe_cm"] = total.get("mpjpe_cm", 0.0) + float(d.norm(dim=-1).mean()) * 100 * n
            if r is not None:
                sums = root_metrics(loss_fn.fk, x, y.reshape(n, frames, -1), raw.reshape(n, frames, -1), r, root_raw, off)
                for k, v in sums.items():
                    per_frame[k] = v if k not in per_frame else per_frame[k] + v
        count += n
    model.train()
    out = {k: v / max(count, 1) for k, v in total.items()}
    out["loss"] = out["mse"] + root_weight * out.get("root_mse", 0.0)
    if "mse_per_frame" in out:  # oldest frame first; the newest (delay d = 1) is the last
        out["mse_per_frame"] = [round(float(v), 6) for v in out["mse_per_frame"]]
    for k, v in per_frame.items():
        v = v / max(count, 1)
        out[k] = float(v.mean())
        out[f"{k}_d1"] = float(v[-1])
    return out


def warm_start(model, checkpoint: str | Path) -> dict:
    """Copy the weights of ``checkpoint`` into ``model`` where the shapes allow; a tensor that
    grew along its first axis (an output layer with more outputs) gets the old rows. Returns
    counts of what was copied, for the run's info."""
    state = torch.load(checkpoint, map_location="cpu", weights_only=False)["state_dict"]
    own = model.state_dict()
    copied, grown, skipped = 0, 0, []
    with torch.no_grad():
        for key, value in state.items():
            if key not in own:
                skipped.append(key)
            elif own[key].shape == value.shape:
                own[key].copy_(value)
                copied += 1
            elif own[key].dim() == value.dim() and own[key].shape[1:] == value.shape[1:] and own[key].shape[0] > value.shape[0]:
                own[key][: value.shape[0]].copy_(value)
                grown += 1
            else:
                skipped.append(key)
    return {"init_from": str(checkpoint), "copied": copied, "grown": grown, "skipped": skipped}


def restrict_to_root(model) -> int:
    """Freeze every weight but the root rows of the output layer (``train.trainable = "root"``);
    returns the number of weights left to learn."""
    if not getattr(model, "root_output", False):
        raise ValueError('train.trainable = "root" needs model.root_output = true')
    for p in model.parameters():
        p.requires_grad_(False)
    last = model.decoder[-1]
    pose_rows = model.out_size
    for p in (last.weight, last.bias):
        p.requires_grad_(True)
        mask = torch.zeros_like(p)
        mask[pose_rows:] = 1.0
        p.register_hook(lambda g, m=mask: g * m)
    return int(last.weight[pose_rows:].numel() + last.bias[pose_rows:].numel())


def _lr_at(cfg: dict, step: int, total_steps: int) -> float:
    t = cfg["train"]
    if t["schedule"] == "constant" or total_steps <= 1:
        return t["lr"]
    frac = min(1.0, step / (total_steps - 1))
    return t["lr_min"] + 0.5 * (t["lr"] - t["lr_min"]) * (1 + math.cos(math.pi * frac))


def _val_subset(idx: np.ndarray, limit: int, seed: int) -> np.ndarray:
    if limit and len(idx) > limit:
        return np.sort(np.random.default_rng(seed).choice(idx, size=limit, replace=False))
    return idx


def train(cfg: dict, quiet: bool = False) -> dict:
    """Run the training described by ``cfg``; returns the summary (also written to disk)."""
    torch.set_num_threads(int(cfg["threads"]))
    seed_everything(int(cfg["seed"]))
    out = Path(cfg["output"]["dir"])
    out.mkdir(parents=True, exist_ok=True)
    data = cfg["data"]
    t = cfg["train"]
    started = time.time()
    split = load_split(
        data["dataset"], cfg["kind"], data["val_fraction"], data["val_seed"], mmap=bool(data["mmap"]),
        measurements=bool(cfg["model"].get("body_measurements", False)),
    )
    load_secs = time.time() - started
    model = build_model(cfg, split.stats)
    init = warm_start(model, t["init_from"]) if t.get("init_from") else None
    trainable = restrict_to_root(model) if t.get("trainable", "all") == "root" else None
    n_params = count_parameters(model)
    loss_fn = LossFn(cfg, model, split, data["dataset"])
    learned = [p for p in model.parameters() if p.requires_grad]
    optimizer = torch.optim.Adam if t["optimizer"] == "adam" else torch.optim.AdamW
    opt = optimizer(learned, lr=t["lr"], weight_decay=t["weight_decay"])
    bs = int(t["batch_size"])
    per_epoch = int(t["samples_per_epoch"]) or len(split.train_idx)
    per_epoch = min(per_epoch, len(split.train_idx))
    steps_per_epoch = max(1, per_epoch // bs) if per_epoch >= bs else 1
    total_steps = steps_per_epoch * int(t["epochs"])
    if t["max_steps"]:
        total_steps = min(total_steps, int(t["max_steps"]))
    val_idx = _val_subset(split.val_idx, int(t["max_val_samples"]), int(cfg["seed"]))
    rng = np.random.default_rng(int(cfg["seed"]))
    log: list[dict] = []
    csv_path = out / "log.csv"
    fields = ["epoch", "step", "samples_seen", "lr", "train_loss", "train_mse", "train_fk_m2", "train_root_mse", "val_loss", "val_mse", "val_root_mse", "val_raw_mse", "val_mpjpe_cm", "val_mpjpe_root_cm", "epoch_secs", "samples_per_sec"]
    with open(csv_path, "w", newline="") as f:
        csv.DictWriter(f, fieldnames=fields).writeheader()
    info = {
        "config": cfg["name"],
        "kind": cfg["kind"],
        "dataset": data["dataset"],
        "dataset_counts": split.manifest.get("counts", {}),
        "dataset_options": split.manifest.get("options", {}),
        "train_samples": int(len(split.train_idx)),
        "val_samples": int(len(split.val_idx)),
        "val_clips": len(split.val_clip_files),
        "parameters": n_params,
        "samples_per_epoch": steps_per_epoch * bs,
        "steps_per_epoch": steps_per_epoch,
        "total_steps": total_steps,
        "batch_size": bs,
        "seed": int(cfg["seed"]),
        "threads": int(cfg["threads"]),
        "torch": torch.__version__,
        "load_secs": round(load_secs, 1),
    }
    if init is not None:
        info["warm_start"] = init
    if trainable is not None:
        info["trainable"] = f"root rows of the output layer only ({trainable} weights)"
    (out / "val_clips.json").write_text(json.dumps(split.val_clip_files, indent=0))
    if not quiet:
        print(json.dumps(info, indent=1), file=sys.stderr)
    model.train()
    step = 0
    best = math.inf
    seen = 0
    epoch = 0
    bar = tqdm(total=total_steps, desc=cfg["name"], unit="step", disable=quiet, dynamic_ncols=True, mininterval=2.0)
    train_started = time.time()
    while step < total_steps:
        epoch += 1
        ep_start = time.time()
        order = epoch_order(split, rng, steps_per_epoch * bs if per_epoch >= bs else len(split.train_idx), float(t["exact_share"]))
        sums: dict[str, float] = {}
        n_batches = 0
        for b in range(steps_per_epoch):
            if step >= total_steps:
                break
            idx = order[b * bs : (b + 1) * bs]
            x, y, r, c = _batch(split, idx)
            lr = _lr_at(cfg, step, total_steps)
            for g in opt.param_groups:
                g["lr"] = lr
            loss, parts = loss_fn(x, y, r, c)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            if t["grad_clip"] > 0:
                torch.nn.utils.clip_grad_norm_(learned, float(t["grad_clip"]))
            opt.step()
            step += 1
            seen += len(idx)
            n_batches += 1
            for k, v in parts.items():
                sums[k] = sums.get(k, 0.0) + v
            bar.update(1)
            if step % 20 == 0:
                bar.set_postfix(loss=f"{parts['loss']:.4f}", lr=f"{lr:.1e}")
        ep_secs = time.time() - ep_start
        val = evaluate(model, split, val_idx, int(t["val_batch_size"]), loss_fn) if len(val_idx) else {}
        val_loss = val.get("loss", float("nan"))
        # the selection criterion is the normalised MSE (comparable across configs, FK or not;
        # with the root output: plus root_weight x its normalised MSE)
        row = {
            "epoch": epoch,
            "step": step,
            "samples_seen": seen,
            "lr": lr,
            "train_loss": sums.get("loss", 0.0) / max(n_batches, 1),
            "train_mse": sums.get("mse", 0.0) / max(n_batches, 1),
            "train_fk_m2": sums.get("fk_m2", float("nan")) / max(n_batches, 1),
            "train_root_mse": sums.get("root_mse", float("nan")) / max(n_batches, 1),
            "val_loss": val_loss,
            "val_mse": val.get("mse", float("nan")),
            "val_root_mse": val.get("root_mse", float("nan")),
            "val_raw_mse": val.get("raw_mse", float("nan")),
            "val_mpjpe_cm": val.get("mpjpe_cm", float("nan")),
            "val_mpjpe_root_cm": val.get("mpjpe_root_cm", float("nan")),
            "epoch_secs": round(ep_secs, 1),
            "samples_per_sec": round(n_batches * bs / max(ep_secs, 1e-9), 1),
        }
        log.append(row)
        with open(csv_path, "a", newline="") as f:
            csv.DictWriter(f, fieldnames=fields).writerow(row)
        (out / "log.json").write_text(json.dumps({"info": info, "epochs": log}, indent=1))
        if not quiet:
            tqdm.write(f"[{cfg['name']}] epoch {epoch}: train {row['train_loss']:.5f}  val {val_loss:.5f}  ({ep_secs:.0f} s, {row['samples_per_sec']:.0f}/s)", file=sys.stderr)
        ckpt = {"config": cfg, "state_dict": model.state_dict(), "info": info, "epoch": epoch, "val_loss": val_loss}
        torch.save(ckpt, out / "last.pt")
        improved = not (val_loss >= best)  # also true for NaN when there is no validation split
        if improved:
            best = val_loss if not math.isnan(val_loss) else best
        if improved or t["keep"] == "last":
            torch.save(ckpt, out / "model.pt")
    bar.close()
    train_secs = time.time() - train_started
    summary = {
        "info": info,
        "epochs": len(log),
        "train_secs": round(train_secs, 1),
        "final_train_loss": log[-1]["train_loss"] if log else None,
        "final_val_loss": log[-1]["val_loss"] if log else None,
        "best_val_loss": None if math.isinf(best) else best,
        "keep": t["keep"],
        "best_epoch": (min(log, key=lambda r: r["val_loss"] if not math.isnan(r["val_loss"]) else math.inf)["epoch"] if log else None),
        "finished": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
    # the best checkpoint on its own held-out clips (with MPJPE and per-frame MSE) and on other builds
    summary["val_best"] = score_extra(cfg, out / "model.pt", [data["dataset"]])[data["dataset"]] if len(val_idx) else {}
    summary["extra_val"] = score_extra(cfg, out / "model.pt") if data["extra_val"] else {}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    if not quiet:
        print(json.dumps(summary, indent=1), file=sys.stderr)
    return summary


def load_checkpoint(path: str | Path):
    ckpt = torch.load(path, map_location="cpu", weights_only=False)
    model = build_model(ckpt["config"])
    model.load_state_dict(ckpt["state_dict"])
    model.eval()
    return model, ckpt


def score_extra(cfg: dict, checkpoint: str | Path, datasets: list[str] | None = None) -> dict:
    """Score a checkpoint on the held-out clips of other datasets (same clip choice by file name)."""
    model, ckpt = load_checkpoint(checkpoint)
    data = cfg["data"]
    results = {}
    for ds in datasets if datasets is not None else data["extra_val"]:
        if datasets is None and not (Path(ds) / "manifest.json").exists():
            print(f"extra_val: {ds} is not built, not scored", file=sys.stderr)
            results[ds] = {"skipped": "not built"}
            continue
        split = load_split(
            ds, cfg["kind"], data["val_fraction"], data["val_seed"], mmap=True,
            measurements=bool(cfg["model"].get("body_measurements", False)),
        )
        fk_cfg = dict(cfg, train=dict(cfg["train"], fk_weight=1.0)) if cfg["kind"] == "body" else cfg
        loss_fn = LossFn(fk_cfg, model, split, ds)
        idx = _val_subset(split.val_idx, int(cfg["train"]["max_val_samples"]), int(cfg["seed"]))
        results[ds] = evaluate(model, split, idx, int(cfg["train"]["val_batch_size"]), loss_fn)
        results[ds]["samples"] = int(len(idx))
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", help="override output.dir")
    ap.add_argument("--dataset", help="override data.dataset")
    ap.add_argument("--max-steps", type=int, help="stop after this many steps (smoke runs)")
    ap.add_argument("--threads", type=int, help="override threads (torch.set_num_threads)")
    ap.add_argument("--score", nargs="*", metavar="DATASET", help="only score the run's model.pt on the held-out clips of these datasets")
    args = ap.parse_args(argv)
    over: dict = {}
    if args.out:
        over.setdefault("output", {})["dir"] = args.out
    if args.dataset:
        over.setdefault("data", {})["dataset"] = args.dataset
    if args.max_steps is not None:
        over.setdefault("train", {})["max_steps"] = args.max_steps
    if args.threads is not None:
        over["threads"] = args.threads
    cfg = load_config(args.config, over)
    if args.score is not None:
        res = score_extra(cfg, Path(cfg["output"]["dir"]) / "model.pt", args.score or None)
        print(json.dumps(res, indent=1))
        return 0
    train(cfg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
