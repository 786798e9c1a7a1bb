"""End to end on the shipped sample motion: build a dataset with the tracksuit binary, train tiny
body (with the FK loss) and hand configs for a few steps, export ONNX, check onnxruntime == PyTorch."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from tracksuit_train.build import BinaryUnavailable, build_dataset, tracksuit_binary
from tracksuit_train.config import REPO_DIR, TRAINING_DIR, load_config
from tracksuit_train.data import load_split, read_skeleton
from tracksuit_train.kinematics import BodyFK
from tracksuit_train.export import export_model, fixture_inputs, onnx_max_diff
from tracksuit_train.train import load_checkpoint, train

SAMPLE = REPO_DIR / "assets" / "samples" / "procedural_walk.bvh"

TINY = """
name = "{name}"
kind = "{kind}"
seed = 0
threads = 1
[data]
dataset = "{ds}"
body = ["{bvh}"]
hands = ["{bvh}"]
val_fraction = 0.5
mmap = {mmap}
[model]
encoder_hidden = 32
latent = 8
decoder_hidden = 16
root_output = {root}
body_measurements = {root}
hand_hidden = 16
[train]
epochs = 2
batch_size = 32
samples_per_epoch = 96
max_steps = 5
fk_weight = {fk}
grad_clip = {clip}
val_batch_size = 64
[output]
dir = "{out}"
[export]
path = "{out}/{name}.onnx"
fixture_name = ""
"""


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    try:
        binary = tracksuit_binary()
    except BinaryUnavailable as e:
        pytest.skip(f"tracksuit binary unavailable: {e} (set TRACKSUIT_BIN or install cargo)")
    except subprocess.CalledProcessError as e:
        pytest.skip(f"cargo build of the tracksuit binary failed: {e}")
    root = tmp_path_factory.mktemp("smoke")
    bvh = root / "bvh"
    bvh.mkdir()
    # two copies so the by-clip validation split has a clip on each side
    shutil.copyfile(SAMPLE, bvh / "walk_a.bvh")
    shutil.copyfile(SAMPLE, bvh / "walk_b.bvh")
    return root, bvh, binary


def _config(root: Path, bvh: Path, kind: str, fk: float, root_output: bool = False) -> dict:
    name = f"tiny_{kind}" + ("_root" if root_output else "")
    # the root-output run is also body-aware, reads the arrays memory-mapped and clips its gradient
    text = TINY.format(name=name, kind=kind, ds=root / "ds", bvh=bvh, out=root / name, fk=fk, root="true" if root_output else "false", mmap="true" if root_output else "false", clip=1.0 if root_output else 0.0)
    path = root / f"{name}.toml"
    path.write_text(text)
    return load_config(path)


def test_build_train_export_body_and_hand(tiny_dataset):
    root, bvh, binary = tiny_dataset
    body = _config(root, bvh, "body", fk=1.0)
    ds = build_dataset(body, binary=binary)
    manifest = json.loads((ds / "manifest.json").read_text())
    assert manifest["counts"]["body_windows"] > 0 and manifest["counts"]["hand_samples"] > 0
    rooted = _config(root, bvh, "body", fk=0.0, root_output=True)
    rooted["train"]["keep"] = "last"
    # the dataset's mean trunk shape ships beside the body model
    rooted["export"]["trunk_shape"] = str(root / "shipped" / "trunk_shape.json")
    for cfg in (body, rooted, _config(root, bvh, "hand", fk=0.0)):
        summary = train(cfg, quiet=True)
        assert summary["info"]["total_steps"] == 5
        assert summary["info"]["val_samples"] > 0 and summary["info"]["train_samples"] > 0
        assert np.isfinite(summary["final_train_loss"]) and np.isfinite(summary["final_val_loss"])
        out = Path(cfg["output"]["dir"])
        assert (out / "log.csv").read_text().count("\n") == 1 + summary["epochs"]
        assert json.loads((out / "log.json").read_text())["epochs"]
        if cfg["train"]["keep"] == "last":
            assert torch.load(out / "model.pt", weights_only=False)["epoch"] == summary["epochs"]
        report = export_model(cfg, fixtures=False)
        assert report["max_abs_diff_vs_torch"] <= 1e-5
        if cfg["export"]["trunk_shape"]:
            shipped = json.loads(Path(report["trunk_shape"]).read_text())
            assert shipped == json.loads((ds / "trunk_shape.json").read_text())
            assert shipped["format"] == "tracksuit trunk shape" and shipped["skeletons"] == 1
        onnx_path = Path(report["onnx"])
        assert onnx_path.exists() and not list(onnx_path.parent.glob("*.data"))
        # independent check on another batch size, against the PyTorch checkpoint
        model, _ = load_checkpoint(out / "model.pt")
        x = fixture_inputs(model, 5, seed=3)
        with torch.no_grad():
            expected = model(torch.from_numpy(x))
        expected = [t.numpy() for t in (expected if isinstance(expected, tuple) else (expected,))]
        assert len(expected) == (2 if cfg["model"]["root_output"] and cfg["kind"] == "body" else 1)
        for k, e in enumerate(expected):
            assert onnx_max_diff(onnx_path, x, e, k) <= 1e-5
        if len(expected) > 1:
            assert expected[1].shape == (5, 10, 9)
            # body-aware: the window's 900 features, then the 10 body measurements, normalised
            # by the dataset's own statistics
            assert x.shape == (5, 910)
            assert np.allclose(model.input_mean[900:].numpy(), np.load(ds / "body_measurement_mean.npy"))
            assert "root_mse" in summary["val_best"] and "mpjpe_root_cm" in summary["val_best"]
        # and through the Rust side (tracksuit-infer, the engine's path); further outputs go
        # beside the first as <stem>_<name>.npy
        np.save(root / "rust_in.npy", x)
        subprocess.run([str(binary), "run-model", "--model", str(onnx_path), "--input", str(root / "rust_in.npy"), "--output", str(root / "rust_out.npy")], check=True, capture_output=True)
        rust = [np.load(root / "rust_out.npy")] + ([np.load(root / "rust_out_root_pose.npy")] if len(expected) > 1 else [])
        for r, e in zip(rust, expected):
            assert r.shape == e.shape
            assert np.abs(r - e).max() <= 1e-4


def test_memory_mapped_split_equals_the_loaded_one(tiny_dataset):
    root, bvh, binary = tiny_dataset
    cfg = _config(root, bvh, "body", fk=0.0)
    ds = build_dataset(cfg, binary=binary)
    loaded = load_split(ds, "body", 0.5, 1234)
    mapped = load_split(ds, "body", 0.5, 1234, mmap=True)
    assert isinstance(mapped.inputs, np.memmap) and not isinstance(loaded.inputs, np.memmap)
    for name in ("inputs", "targets", "roots", "clip", "train_idx", "val_idx"):
        assert np.array_equal(getattr(loaded, name), getattr(mapped, name)), name


def test_exact_windows_of_an_augmented_build_are_the_exact_build(tiny_dataset):
    root, bvh, binary = tiny_dataset
    exact_cfg = _config(root, bvh, "body", fk=0.0)
    exact = load_split(build_dataset(exact_cfg, binary=binary), "body", 0.5, 1234, measurements=True)
    assert exact.exact.all(), "a build without augmentation is all exact"
    mixed_cfg = _config(root, bvh, "body", fk=0.0)
    # resized bodies too: the exact copy keeps the clip's own skeleton
    mixed_cfg["data"].update(dataset=str(root / "ds_mixed"), copies=2, exact_copy=True, noise_mm=5.0, offset_mm=10.0, height_sigma=0.05, limb_sigma=0.05)
    mixed = load_split(build_dataset(mixed_cfg, binary=binary), "body", 0.5, 1234, measurements=True)
    assert mixed.exact.sum() == len(exact.exact) and len(mixed.exact) == 3 * len(exact.exact)
    assert json.loads((root / "ds_mixed" / "manifest.json").read_text())["options"]["limb_sigma"] > 0
    assert np.array_equal(mixed.inputs[mixed.exact], exact.inputs)
    assert not np.allclose(mixed.inputs[~mixed.exact][: len(exact.exact)], exact.inputs)
    # the body measurements are those of each copy's skeleton: the clip's own for the exact copy
    assert np.array_equal(mixed.measurements[mixed.exact], exact.measurements)
    assert np.allclose(exact.measurements, exact.measurements[0])
    assert not np.allclose(mixed.measurements[~mixed.exact], exact.measurements[0])


def test_cli_entry_points_run(tiny_dataset):
    root, bvh, binary = tiny_dataset
    cfg = _config(root, bvh, "hand", fk=0.0)
    path = root / "tiny_hand.toml"
    env = {"PYTHONPATH": str(TRAINING_DIR), "TRACKSUIT_BIN": str(binary), "PATH": "/usr/bin:/bin"}
    for mod, extra in (("build", ["--out", str(root / "ds_cli")]), ("train", ["--dataset", str(root / "ds_cli"), "--max-steps", "2"]), ("export", [])):
        proc = subprocess.run([sys.executable, "-m", f"tracksuit_train.{mod}", "--config", str(path), *extra], capture_output=True, text=True, env=env, cwd=TRAINING_DIR)
        assert proc.returncode == 0, proc.stderr[-2000:]
    assert Path(cfg["export"]["path"]).exists()


def test_a_calibrated_body_build_gives_each_copy_a_true_and_a_posed_skeleton(tiny_dataset):
    root, bvh, binary = tiny_dataset
    cfg = _config(root, bvh, "body", fk=1.0)
    cfg["data"].update(dataset=str(root / "ds_calibrated"), copies=2, exact_copy=True, noise_mm=5.0, height_sigma=0.05, limb_sigma=0.05, calibrated_body_mm=20.0)
    ds = build_dataset(cfg, binary=binary)
    assert json.loads((ds / "manifest.json").read_text())["options"]["calibrated_body_length_sigma_m"] == pytest.approx(0.02)
    split = load_split(ds, "body", 0.5, 1234, measurements=True)
    clips, copies = 2, 3
    assert split.skeletons.shape == split.posed_skeletons.shape == (clips * copies, 64, 3)
    # each window's skeleton is its clip's copy's
    copy = np.load(ds / "body_window_copy.npy")
    assert np.array_equal(split.skeleton_of, split.clip * copies + copy)
    assert len(np.unique(split.skeleton_of)) == clips * copies
    # the true pose on the posed skeleton misses the truth by the calibration's error: the FK
    # loss sees it; on a build without a calibrated body the two skeletons are one
    fk = BodyFK(read_skeleton(ds))
    idx = np.arange(0, len(split.clip), 7)
    y = torch.from_numpy(np.ascontiguousarray(split.targets[idx]))
    which = torch.from_numpy(split.skeleton_of[idx])
    truth = fk.positions(y, torch.from_numpy(split.skeletons)[which])
    posed = fk.positions(y, torch.from_numpy(split.posed_skeletons)[which])
    assert 0.005 < float((truth - posed).norm(dim=-1).mean()) < 0.15
    own = load_split(build_dataset(_config(root, bvh, "body", fk=1.0), binary=binary), "body", 0.5, 1234)
    assert np.array_equal(own.skeletons, own.posed_skeletons) and np.array_equal(own.skeleton_of, own.clip)
    # and a training step runs on it
    cfg["train"]["keep"] = "last"
    cfg["output"]["dir"] = str(root / "tiny_calibrated")
    summary = train(cfg, quiet=True)
    assert np.isfinite(summary["final_train_loss"]) and "mpjpe_cm" in summary["val_best"]
