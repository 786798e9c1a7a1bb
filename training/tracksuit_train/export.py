"""Export a trained model to a single-file ONNX graph, with metadata and parity fixtures.

    python -m tracksuit_train.export --config configs/body_noisy.toml [--checkpoint PATH] [--out FILE]

The normalisation travels inside the graph:

- body: ``features`` f32 ``[batch, 900]`` (10 frames x 90 raw tracker features, oldest first)
  -> ``body_pose_6d`` f32 ``[batch, 10, 120]`` (raw 6D local rotations of the 20 body joints)
- body with ``model.body_measurements`` (body-aware): ``features`` f32 ``[batch, 910]``, the 900
  window features followed by the 10 body measurements of docs/dataset.md
- body with ``model.root_output``: a second output ``root_pose`` f32 ``[batch, 10, 9]`` (per frame
  the pelvis joint's rotation as 6D in the frame's root frame, then its position minus the pelvis
  tracker's in that frame, metres; docs/dataset.md)
- hand: ``body_pose_6d_context`` f32 ``[batch, 360]`` (raw body 6D of frames t-1, t, t+1)
  -> ``finger_pose_6d`` f32 ``[batch, 180]`` (raw 6D of the 30 finger joints at t)

Opset 17, TorchScript exporter (``dynamo=False``: one file, no external data), dynamic batch
axis. ``metadata_props`` carry the config, dataset counts, date, training info and the layout.
With ``export.fixture_name`` set, ``models/fixtures/<name>_input.npy`` (synthetic rows drawn,
seeded, from N(mean, std) of the model's own input statistics: no data-derived values) and
``<name>_output.npy`` (the PyTorch float32 output; ``<name>_root_output.npy`` for the root) are written, and onnxruntime is checked
against PyTorch (max abs difference must be <= 1e-5).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import onnx
import torch
from tqdm import tqdm

from .config import load_config
from .fixtures import save_fixtures
from .train import load_checkpoint

PARITY_TOL = 1e-5

LAYOUT = {
    "body": {
        "input_name": "features",
        "output_name": "body_pose_6d",
        "input": "features f32 [batch, 900]: 10 frames x 90 raw tracker features, oldest first; per frame 6 trackers "
        "(head, pelvis, left_wrist, right_wrist, left_ankle, right_ankle) x 15 (pos_in_root 3, rot6d_in_root 6, "
        "lin_vel_in_root 3 m/s, ang_vel_in_root 3 rad/s); docs/dataset.md",
        "output": "body_pose_6d f32 [batch, 10, 120]: per frame (oldest first) the 6D local rotations "
        "[m00, m10, m20, m01, m11, m21] of the 20 body_target_joints (not normalised)",
        "measurements": "; then (body-aware, features f32 [batch, 910]) 10 body measurements: the T-pose positions (x, y; "
        "metres) of the head, left_wrist, right_wrist, left_ankle and right_ankle joints relative to the pelvis joint "
        "(tracksuit_features::BodyMeasurements)",
        "root_name": "root_pose",
        "root": "root_pose f32 [batch, 10, 9]: per frame (oldest first) the pelvis joint's world rotation as 6D in the "
        "frame's root frame (pelvis tracker on the floor, turned by its heading), then the pelvis joint's position minus "
        "the pelvis tracker's, in that frame (metres; not normalised)",
    },
    "hand": {
        "input_name": "body_pose_6d_context",
        "output_name": "finger_pose_6d",
        "input": "body_pose_6d_context f32 [batch, 360]: body pose 6D (120 per frame, as body_pose_6d) of frames t-1, t, t+1",
        "output": "finger_pose_6d f32 [batch, 180]: 6D local rotations of the 30 finger_joints at frame t (not normalised)",
    },
}


def fixture_inputs(model, rows: int, seed: int) -> np.ndarray:
    """Synthetic inputs: seeded draws from N(mean, std) of the model's input statistics."""
    mean = model.input_mean.detach().numpy().astype(np.float64)
    std = model.input_std.detach().numpy().astype(np.float64)
    rng = np.random.default_rng(seed)
    return (mean + std * rng.standard_normal((rows, mean.size))).astype(np.float32)


def _metadata(cfg: dict, ckpt: dict) -> dict[str, str]:
    info = dict(ckpt.get("info", {}))
    layout = LAYOUT[cfg["kind"]]
    meta = {
        "tracksuit.format": "1",
        "tracksuit.config": cfg["name"],
        "tracksuit.kind": cfg["kind"],
        "tracksuit.created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "tracksuit.dataset_counts": json.dumps(info.pop("dataset_counts", {}), sort_keys=True),
        "tracksuit.dataset_options": json.dumps(info.pop("dataset_options", {}), sort_keys=True),
        "tracksuit.model": json.dumps(cfg["model"], sort_keys=True),
        "tracksuit.train": json.dumps(cfg["train"], sort_keys=True),
        "tracksuit.training": json.dumps(
            dict(info, epoch=ckpt.get("epoch"), val_loss=ckpt.get("val_loss"), dataset=None), sort_keys=True
        ),
        "tracksuit.input": layout["input"] + (layout["measurements"] if cfg["model"].get("body_measurements") and cfg["kind"] == "body" else ""),
        "tracksuit.output": layout["output"] + (f"; {layout['root']}" if cfg["model"].get("root_output") and cfg["kind"] == "body" else ""),
        "tracksuit.normalisation": "inside the graph: raw input in, raw 6D out",
        "tracksuit.window_frames": str(cfg["model"]["window"]),
    }
    skel = Path(cfg["data"]["dataset"]) / "skeleton.json"
    if skel.exists():
        s = json.loads(skel.read_text())
        key = "body_target_joints" if cfg["kind"] == "body" else "finger_joints"
        meta[f"tracksuit.{key}"] = json.dumps(s.get(key, []))
        if cfg["kind"] == "hand":
            meta["tracksuit.body_target_joints"] = json.dumps(s.get("body_target_joints", []))
        else:
            meta["tracksuit.tracker_roles"] = json.dumps(s.get("tracker_roles", []))
    return meta


def copy_trunk_shape(cfg: dict) -> str:
    """Copy the dataset's ``trunk_shape.json`` (``tracksuit dataset`` writes it) to
    ``export.trunk_shape``; the engine's calibration reads it beside the body model."""
    src = Path(cfg["data"]["dataset"]) / "trunk_shape.json"
    if not src.exists():
        raise FileNotFoundError(f"{src} is missing: rebuild the dataset with this tracksuit (python -m tracksuit_train.build)")
    dst = Path(cfg["export"]["trunk_shape"])
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dst)
    return str(dst)


def export_model(cfg: dict, checkpoint: str | Path | None = None, out: str | Path | None = None, fixtures: bool = True) -> dict:
    """Write the ONNX file (and fixtures); returns a report with the parity check."""
    checkpoint = Path(checkpoint) if checkpoint else Path(cfg["output"]["dir"]) / "model.pt"
    model, ckpt = load_checkpoint(checkpoint)
    model.eval()
    kind = cfg["kind"]
    layout = LAYOUT[kind]
    out = Path(out) if out else Path(cfg["export"]["path"])
    out.parent.mkdir(parents=True, exist_ok=True)
    steps = tqdm(total=4, desc=f"export {cfg['name']}", unit="step", dynamic_ncols=True)
    dummy = torch.zeros(2, model.in_size)
    outputs = [layout["output_name"]] + ([layout["root_name"]] if getattr(model, "root_output", False) else [])
    with torch.no_grad():
        torch.onnx.export(
            model,
            (dummy,),
            str(out),
            input_names=[layout["input_name"]],
            output_names=outputs,
            dynamic_axes={layout["input_name"]: {0: "batch"}, **{name: {0: "batch"} for name in outputs}},
            opset_version=int(cfg["export"]["opset"]),
            do_constant_folding=True,
            dynamo=False,
        )
    steps.update(1)
    proto = onnx.load(str(out))
    with torch.no_grad():
        out_shapes = [tuple(t.shape[1:]) for t in _as_tuple(model(dummy))]
    for k, shape in enumerate(out_shapes):
        _fix_output_dims(proto, shape, k)
    del proto.metadata_props[:]
    meta = _metadata(cfg, ckpt)
    summary = Path(cfg["output"]["dir"]) / "summary.json"
    if summary.exists() and checkpoint.parent == summary.parent:
        s = json.loads(summary.read_text())
        keep = ("epochs", "train_secs", "final_train_loss", "final_val_loss", "best_val_loss", "best_epoch", "finished")
        meta["tracksuit.summary"] = json.dumps({k: s.get(k) for k in keep}, sort_keys=True)
    for k, v in meta.items():
        entry = proto.metadata_props.add()
        entry.key, entry.value = k, v
    proto.producer_name = "tracksuit_train"
    onnx.checker.check_model(proto)
    onnx.save_model(proto, str(out), save_as_external_data=False)
    steps.update(1)
    x = fixture_inputs(model, int(cfg["export"]["fixture_rows"]), int(cfg["export"]["fixture_seed"]))
    with torch.no_grad():
        ys = [t.numpy().astype(np.float32) for t in _as_tuple(model(torch.from_numpy(x)))]
    diff = max(onnx_max_diff(out, x, y, k) for k, y in enumerate(ys))
    steps.update(1)
    report = {"onnx": str(out), "bytes": out.stat().st_size, "max_abs_diff_vs_torch": diff, "checkpoint": str(checkpoint)}
    if diff > PARITY_TOL:
        steps.close()
        raise RuntimeError(f"onnxruntime differs from PyTorch by {diff:.3g} > {PARITY_TOL}")
    name = cfg["export"]["fixture_name"]
    if fixtures and name:
        report["fixtures"] = [str(p) for p in save_fixtures(name, x, ys)]
    for extra in cfg["export"]["also"]:
        Path(extra).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out, extra)
    report["also"] = list(cfg["export"]["also"])
    if cfg["export"]["trunk_shape"]:
        report["trunk_shape"] = copy_trunk_shape(cfg)
    steps.update(1)
    steps.close()
    return report


def _as_tuple(y) -> tuple:
    return y if isinstance(y, tuple) else (y,)


def _fix_output_dims(proto, shape_after_batch: tuple[int, ...], index: int = 0) -> None:
    """Write the static output dims (a Reshape leaves them symbolic); the batch stays dynamic."""
    dims = proto.graph.output[index].type.tensor_type.shape.dim
    if len(dims) != 1 + len(shape_after_batch):
        raise RuntimeError(f"output rank {len(dims)} != {1 + len(shape_after_batch)}")
    dims[0].Clear()
    dims[0].dim_param = "batch"
    for d, size in zip(dims[1:], shape_after_batch):
        d.Clear()
        d.dim_value = int(size)


def onnx_max_diff(path: str | Path, x: np.ndarray, expected: np.ndarray, output: int = 0) -> float:
    """Run the ONNX file with onnxruntime on ``x``; max abs difference of output ``output`` to ``expected``."""
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    sess = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    got = sess.run(None, {sess.get_inputs()[0].name: x})[output]
    if got.shape != expected.shape:
        raise RuntimeError(f"onnx output shape {got.shape} != torch {expected.shape}")
    return float(np.max(np.abs(got.astype(np.float64) - expected.astype(np.float64))))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True)
    ap.add_argument("--checkpoint", help="default: <output.dir>/model.pt (best validation epoch)")
    ap.add_argument("--out", help="override export.path")
    ap.add_argument("--fixture-name", help="override export.fixture_name ('' for none)")
    ap.add_argument("--also", nargs="*", help="override export.also (extra copies of the file)")
    args = ap.parse_args(argv)
    over: dict = {"export": {}}
    if args.fixture_name is not None:
        over["export"]["fixture_name"] = args.fixture_name
    if args.also is not None:
        over["export"]["also"] = args.also
    cfg = load_config(args.config, over)
    torch.set_num_threads(int(cfg["threads"]))
    print(json.dumps(export_model(cfg, args.checkpoint, args.out), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
