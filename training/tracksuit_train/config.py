"""Run configuration: TOML files under ``training/configs`` read with the stdlib ``tomllib``.

Paths in a config may use ``~``, ``$VAR``/``${VAR}`` and ``$TRACKSUIT_DATA`` (default
``~/.cache/tracksuit-data``). Relative ``export.path`` values are resolved against the repository
root (the folder above ``training/``), every other relative path against the current directory.
"""

from __future__ import annotations

import copy
import os
import tomllib
from pathlib import Path
from typing import Any

TRAINING_DIR = Path(__file__).resolve().parent.parent
REPO_DIR = TRAINING_DIR.parent

DEFAULTS: dict[str, Any] = {
    "name": "",
    "kind": "body",  # "body" | "hand"
    "seed": 0,
    "threads": 2,
    "data": {
        "dataset": "",  # folder built by `tracksuit dataset`
        "body": [],
        "hands": [],
        "fps": 30.0,
        "stride": 1,
        "copies": 1,
        "noise_mm": 0.0,
        "noise_deg": 0.0,
        "offset_mm": 0.0,
        "offset_deg": 0.0,
        # Random body size / limb lengths per augmented copy (std of the log scale factors).
        "height_sigma": 0.0,
        "limb_sigma": 0.0,
        # Train for a calibrated engine: every copy is told and posed on the skeleton a
        # calibration would give, its segment lengths off by this many mm (None: its own skeleton).
        "calibrated_body_mm": None,
        "seed": 0,
        "val_fraction": 0.05,
        "val_seed": 1234,
        # Extra datasets (folders) whose held-out clips are also scored after training,
        # e.g. the noise-augmented set for the paper baseline.
        "extra_val": [],
        # read the arrays through the page cache instead of copying them into memory (large
        # builds; runs on the same dataset then share one copy)
        "mmap": False,
    },
    "model": {
        "window": 10,
        "frame_features": 90,
        "pose_features": 120,
        "encoder_layers": 4,
        "encoder_hidden": 1024,
        "latent": 300,
        "decoder_layers": 4,
        "decoder_hidden": 512,
        "dropout": 0.0,
        # a second output: the root (pelvis joint) relative to the pelvis tracker, 9 per frame
        "root_output": False,
        "root_features": 9,
        # body-aware: the 10 body measurements of the dataset (body_measurements.npy) follow the
        # 900 window features in the input
        "body_measurements": False,
        # hand model
        "context_frames": 3,
        "hand_layers": 4,
        "hand_hidden": 64,
        "finger_features": 180,
    },
    "train": {
        "epochs": 10,
        "batch_size": 512,
        "samples_per_epoch": 0,  # 0 = all training samples every epoch
        "max_steps": 0,  # 0 = no limit (the smoke test sets a few)
        "lr": 1e-3,
        "lr_min": 1e-5,
        "schedule": "cosine",  # "cosine" | "constant"
        "weight_decay": 0.0,
        "optimizer": "adamw",  # "adamw" | "adam"
        "fk_weight": 0.0,  # weight of the forward-kinematics position loss (metres^2 -> cm^2)
        "root_weight": 1.0,  # weight of the root output's normalised MSE (model.root_output)
        "grad_clip": 0.0,  # clip the gradient to this global L2 norm (0 = off)
        # share of each epoch's windows drawn from the exact-tracker copy (dataset built with
        # exact_copy; 0 = every training window equally likely)
        "exact_share": 0.0,
        # which epoch model.pt keeps: "best" (lowest validation loss) or "last" (the end of the
        # schedule; for validation sets whose loss is dominated by a few hard clips)
        "keep": "best",
        # warm start: a checkpoint (model.pt) whose weights are copied where the shapes allow
        # (an output layer that grew keeps the old rows; the new rows start as initialised)
        "init_from": "",
        # "all", or "root": only the root rows of the body model's output layer learn (the rest
        # keeps the warm start, so the pose output stays exactly the init model's)
        "trainable": "all",
        "val_batch_size": 4096,
        "max_val_samples": 0,  # 0 = every held-out sample
    },
    "output": {
        "dir": "/tmp/train-runs/{name}",
    },
    "export": {
        "path": "",  # e.g. "models/body.onnx"; empty = <output.dir>/model.onnx
        "also": [],  # extra copies, e.g. ["models/body.onnx"]
        # where to copy the dataset's trunk_shape.json (the mean hip, shoulder and trunk bones
        # of its bodies, which the engine's calibration gives a user), e.g.
        # "models/trunk_shape.json"; empty = not copied
        "trunk_shape": "",
        "opset": 17,
        "fixture_name": "",  # models/fixtures/<fixture_name>_{input,output}.npy; empty = no fixtures
        "fixture_rows": 8,
        "fixture_seed": 7,
    },
}


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def expand_path(value: str) -> Path:
    """Expand ``~`` and environment variables (with a default for ``TRACKSUIT_DATA``)."""
    env = dict(os.environ)
    env.setdefault("TRACKSUIT_DATA", str(Path.home() / ".cache" / "tracksuit-data"))
    text = str(value)
    for key in sorted(env, key=len, reverse=True):
        text = text.replace("${" + key + "}", env[key]).replace("$" + key, env[key])
    return Path(os.path.expanduser(text))


def load_config(path: str | Path, overrides: dict | None = None) -> dict:
    """Read a TOML config, fill the defaults, apply ``overrides`` and expand the paths."""
    path = Path(path)
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    cfg = _merge(DEFAULTS, raw)
    if overrides:
        cfg = _merge(cfg, overrides)
    if not cfg["name"]:
        cfg["name"] = path.stem
    if cfg["train"]["keep"] not in ("best", "last"):
        raise ValueError(f"{path}: train.keep must be 'best' or 'last', got {cfg['train']['keep']!r}")
    cfg["config_path"] = str(path.resolve())
    return resolve_paths(cfg)


def resolve_paths(cfg: dict) -> dict:
    data = cfg["data"]
    data["dataset"] = str(expand_path(data["dataset"])) if data["dataset"] else ""
    data["body"] = [str(expand_path(p)) for p in data["body"]]
    data["hands"] = [str(expand_path(p)) for p in data["hands"]]
    data["extra_val"] = [str(expand_path(p)) for p in data["extra_val"]]
    if cfg["train"].get("init_from"):
        cfg["train"]["init_from"] = str(expand_path(cfg["train"]["init_from"]))
    cfg["output"]["dir"] = str(expand_path(cfg["output"]["dir"].format(name=cfg["name"])))
    exp = cfg["export"]
    exp["path"] = str(_repo_path(exp["path"])) if exp["path"] else str(Path(cfg["output"]["dir"]) / "model.onnx")
    exp["also"] = [str(_repo_path(p)) for p in exp["also"]]
    exp["trunk_shape"] = str(_repo_path(exp["trunk_shape"])) if exp["trunk_shape"] else ""
    return cfg


def _repo_path(value: str) -> Path:
    p = expand_path(value)
    return p if p.is_absolute() else REPO_DIR / p
