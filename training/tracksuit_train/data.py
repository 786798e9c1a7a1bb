"""Reading a dataset folder built by ``tracksuit dataset`` (docs/dataset.md) and splitting it.

The validation split holds out ~``val_fraction`` of the TRAIN clips, chosen by *file name*
(seeded), so every copy of an augmented clip lands on the same side and two datasets built from
the same folders (exact trackers vs. noise/offset copies) hold out the same clips. The choice is
made per source folder, so adding a folder (e.g. Mixamo bodies beside Bandai Namco) leaves the
clips held out of the other folders as they were. The test split is never read here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class Split:
    inputs: np.ndarray  # [N, ...] float32 raw
    targets: np.ndarray  # [N, ...] float32 raw
    clip: np.ndarray  # [N] int32 clip index (manifest order)
    train_idx: np.ndarray  # indices into the arrays
    val_idx: np.ndarray
    val_clip_files: list[str]
    stats: dict  # input_mean, input_std, target_mean, target_std
    manifest: dict
    # body only: the skeletons of the FK loss, [S, J, 3] bone offsets each, and which one a window
    # has: ``skeletons`` the body the trackers were worn on (the truth), ``posed_skeletons`` the
    # one the engine poses (a calibrated body, see docs/dataset.md; else the same)
    skeletons: np.ndarray | None = None
    posed_skeletons: np.ndarray | None = None
    skeleton_of: np.ndarray | None = None  # [N] int index into them
    roots: np.ndarray | None = None  # [N, 10, 9] root targets (body, dataset format 2 and later)
    exact: np.ndarray | None = None  # [N] bool: the window has exact trackers (body; None if unknown)
    measurements: np.ndarray | None = None  # [N, 10] body measurements (body, when asked for)


def read_manifest(dataset: str | Path) -> dict:
    with open(Path(dataset) / "manifest.json") as f:
        return json.load(f)


def read_skeleton(dataset: str | Path) -> dict:
    with open(Path(dataset) / "skeleton.json") as f:
        return json.load(f)


def choose_val_files(files: list[str], fraction: float, seed: int) -> set[str]:
    """Seeded choice of ~``fraction`` of the distinct clip file names (at least one if any)."""
    names = sorted(set(files))
    if fraction <= 0 or len(names) < 2:
        return set()
    count = min(len(names) - 1, max(1, int(round(fraction * len(names)))))
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(names), size=count, replace=False)
    return {names[i] for i in picked}


def choose_val_clips(clips: list[dict], fraction: float, seed: int) -> np.ndarray:
    """Per-clip flags: ``choose_val_files`` applied to each source folder of the manifest's clips."""
    keys = [(str(Path(c.get("path", c["file"])).parent), c["file"]) for c in clips]
    by_folder: dict[str, list[str]] = {}
    for folder, file in keys:
        by_folder.setdefault(folder, []).append(file)
    picked = {(folder, f) for folder, files in by_folder.items() for f in choose_val_files(files, fraction, seed)}
    return np.array([key in picked for key in keys], dtype=bool)


def load_split(dataset: str | Path, kind: str, val_fraction: float, val_seed: int, mmap: bool = False, measurements: bool = False) -> Split:
    """Load the ``kind`` ('body' or 'hand') arrays of a dataset and split them by clip file;
    with ``measurements`` also the body measurements (body only, dataset format 3 and later)."""
    ds = Path(dataset)
    if not (ds / "manifest.json").exists():
        raise FileNotFoundError(f"{ds} is not a tracksuit dataset (no manifest.json); run `python -m tracksuit_train.build`")
    manifest = read_manifest(ds)
    mode = "r" if mmap else None
    if kind == "body":
        inputs = np.load(ds / "body_inputs.npy", mmap_mode=mode)
        targets = np.load(ds / "body_targets.npy", mmap_mode=mode)
        clip = np.load(ds / "body_window_clip.npy")
        clips = manifest["body_clips"]
        prefix = "body"
        skeletons = body_skeletons(ds, clip)
        roots = np.load(ds / "body_root_targets.npy", mmap_mode=mode) if (ds / "body_root_targets.npy").exists() else None
        exact = exact_windows(ds, manifest, len(clip))
        body = load_measurements(ds, len(clip)) if measurements else None
    elif kind == "hand":
        inputs = np.load(ds / "hand_inputs.npy", mmap_mode=mode)
        targets = np.load(ds / "hand_targets.npy", mmap_mode=mode)
        clip = np.load(ds / "hand_sample_clip.npy")
        clips = manifest["hand_clips"]
        prefix = "hand"
        skeletons = (None, None, None)
        roots = None
        exact = None
        body = None
    else:
        raise ValueError(f"unknown kind {kind!r}")
    if len(inputs) != len(targets) or len(inputs) != len(clip):
        raise ValueError(f"{ds}: {prefix} arrays disagree in length")
    clip_is_val = choose_val_clips(clips, val_fraction, val_seed)
    val_files = {c["file"] for c, v in zip(clips, clip_is_val) if v}
    is_val = clip_is_val[clip] if len(clip) else np.zeros(0, dtype=bool)
    stats = {
        "input_mean": np.load(ds / f"{prefix}_input_mean.npy"),
        "input_std": np.load(ds / f"{prefix}_input_std.npy"),
        "target_mean": np.load(ds / f"{prefix}_target_mean.npy"),
        "target_std": np.load(ds / f"{prefix}_target_std.npy"),
    }
    if roots is not None:
        if len(roots) != len(inputs):
            raise ValueError(f"{ds}: body_root_targets.npy disagrees in length")
        stats["root_mean"] = np.load(ds / "body_root_target_mean.npy")
        stats["root_std"] = np.load(ds / "body_root_target_std.npy")
    if body is not None:
        stats["measurement_mean"] = np.load(ds / "body_measurement_mean.npy")
        stats["measurement_std"] = np.load(ds / "body_measurement_std.npy")
    return Split(
        inputs=inputs,
        targets=targets,
        clip=clip,
        train_idx=np.flatnonzero(~is_val),
        val_idx=np.flatnonzero(is_val),
        val_clip_files=sorted(val_files),
        stats=stats,
        manifest=manifest,
        skeletons=skeletons[0],
        posed_skeletons=skeletons[1],
        skeleton_of=skeletons[2],
        roots=roots,
        exact=exact,
        measurements=body,
    )


def body_skeletons(ds: Path, clip: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The FK skeletons of a body dataset and each window's: one per copy of every clip where the
    build wrote them (``body_copy_offsets.npy``, ``body_copy_posed_offsets.npy``, format 4), else
    one per clip (its own skeleton, truth and posed alike)."""
    truth, posed = ds / "body_copy_offsets.npy", ds / "body_copy_posed_offsets.npy"
    if not (truth.exists() and posed.exists() and (ds / "body_window_copy.npy").exists()):
        offsets = np.load(ds / "body_clip_offsets.npy")
        return offsets, offsets, clip
    truth, posed = np.load(truth), np.load(posed)
    if truth.shape != posed.shape or truth.ndim != 4:
        raise ValueError(f"{ds}: body_copy_offsets.npy and body_copy_posed_offsets.npy disagree")
    clips, copies = truth.shape[:2]
    copy = np.load(ds / "body_window_copy.npy")
    if len(copy) != len(clip) or (len(clip) and (clip.max() >= clips or copy.max() >= copies)):
        raise ValueError(f"{ds}: body_window_copy.npy disagrees with body_copy_offsets.npy")
    flat = (clips * copies,) + truth.shape[2:]
    return truth.reshape(flat), posed.reshape(flat), clip.astype(np.int64) * copies + copy


def load_measurements(ds: Path, count: int) -> np.ndarray:
    """``body_measurements.npy`` ``[N, 10]``, checked against the window count."""
    path = ds / "body_measurements.npy"
    if not path.exists():
        raise FileNotFoundError(f"{ds} has no body_measurements.npy (dataset format 3): rebuild it with the current `tracksuit dataset`")
    body = np.load(path)
    if len(body) != count:
        raise ValueError(f"{ds}: body_measurements.npy disagrees in length")
    return body


def exact_windows(ds: Path, manifest: dict, count: int) -> np.ndarray | None:
    """Which body windows have exact trackers: every one of a build without augmentation, the
    ``--exact-copy`` copy's of an augmented one (``body_window_copy.npy``), none without it;
    None for older builds that lack the copy numbers."""
    opts = manifest.get("options", {})
    augmented = any(float(opts.get(k, 0.0)) > 0 for k in ("noise_pos_sigma_m", "noise_rot_sigma_rad", "offset_pos_sigma_m", "offset_rot_sigma_rad"))
    if not augmented:
        return np.ones(count, dtype=bool)
    if not opts.get("exact_copy", False):
        return np.zeros(count, dtype=bool)
    path = ds / "body_window_copy.npy"
    if not path.exists():
        return None
    copy = np.load(path)
    if len(copy) != count:
        raise ValueError(f"{ds}: body_window_copy.npy disagrees in length")
    return copy == int(opts.get("copies", 1))
