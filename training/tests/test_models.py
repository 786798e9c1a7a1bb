"""Shapes and sizes of the paper networks, and the 6D / FK helpers."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from tracksuit_train.config import DEFAULTS, TRAINING_DIR, load_config
from tracksuit_train.data import Split, choose_val_clips, choose_val_files
from tracksuit_train.kinematics import BodyFK, rot6d_to_matrix
from tracksuit_train.models import BodyAutoencoder, HandNet, build_model, count_parameters
from tracksuit_train.train import epoch_order, root_metrics

CONFIGS = TRAINING_DIR / "configs"

# 900->1024, 3x(1024+900)->..., ->300 ; 300->512, (512+300)->512 x2, (512+300)->1200
PAPER_BODY_PARAMS = (900 * 1024 + 1024) + 2 * (1924 * 1024 + 1024) + (1924 * 300 + 300) + (300 * 512 + 512) + 2 * (812 * 512 + 512) + (812 * 1200 + 1200)
PAPER_HAND_PARAMS = (360 * 64 + 64) + 2 * (64 * 64 + 64) + (64 * 180 + 180)


def test_paper_body_parameter_count():
    cfg = load_config(CONFIGS / "body_paper.toml")
    model = build_model(cfg)
    assert count_parameters(model) == PAPER_BODY_PARAMS == 7_404_748


def test_paper_body_concatenation_layout():
    m = BodyAutoencoder()
    assert [l.in_features for l in m.encoder] == [900, 1924, 1924, 1924]
    assert [l.out_features for l in m.encoder] == [1024, 1024, 1024, 300]
    assert [l.in_features for l in m.decoder] == [300, 812, 812, 812]
    assert [l.out_features for l in m.decoder] == [512, 512, 512, 1200]


def test_body_shapes_and_raw_io():
    m = BodyAutoencoder(input_mean=np.full(90, 2.0), input_std=np.full(90, 3.0), target_mean=np.full(120, 0.5), target_std=np.full(120, 4.0)).eval()
    x = torch.randn(3, 900)
    y = m(x)
    assert y.shape == (3, 10, 120)
    assert m.forward_normalised(x.reshape(3, 10, 90)).shape == (3, 1200)
    torch.testing.assert_close(m.normalise_targets(y), m.forward_normalised(x), rtol=1e-5, atol=1e-5)


def test_body_root_output_is_a_second_output_and_leaves_the_pose_alone():
    root_mean, root_std = np.linspace(-1, 1, 9), np.linspace(0.5, 2, 9)
    m = BodyAutoencoder(root_output=True, root_mean=root_mean, root_std=root_std).eval()
    assert m.decoder[-1].out_features == 1200 + 90
    x = torch.randn(3, 900)
    pose, root = m(x)
    assert pose.shape == (3, 10, 120) and root.shape == (3, 10, 9)
    pose_n, root_n = m.forward_both(x)
    torch.testing.assert_close(m.normalise_roots(root), root_n, rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(m.normalise_targets(pose), pose_n, rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(m.forward_normalised(x), pose_n)
    assert BodyAutoencoder().forward_both(x)[1] is None
    assert count_parameters(m) == PAPER_BODY_PARAMS + 812 * 90 + 90


def test_body_aware_model_reads_the_measurements_after_the_window():
    mean, std = np.linspace(0.1, 1.0, 10), np.linspace(0.5, 2.0, 10)
    m = BodyAutoencoder(measurements=10, measurement_mean=mean, measurement_std=std).eval()
    assert m.in_size == 910
    assert [l.in_features for l in m.encoder] == [910, 1934, 1934, 1934]
    np.testing.assert_allclose(m.input_mean[900:].numpy(), mean, rtol=1e-6)
    np.testing.assert_allclose(m.input_std[900:].numpy(), std, rtol=1e-6)
    x = torch.randn(2, 910)
    other = x.clone()
    other[:, 900:] += 0.1
    assert not torch.allclose(m(x), m(other)), "the body measurements reach the output"
    with pytest.raises(RuntimeError):
        m(torch.randn(2, 900))
    cfg = load_config(CONFIGS / "body_aware.toml")
    assert build_model(cfg).in_size == 910


def test_warm_start_copies_weights_and_grows_the_output_layer(tmp_path):
    from tracksuit_train.train import warm_start

    torch.manual_seed(0)
    old = BodyAutoencoder(encoder_hidden=32, latent=8, decoder_hidden=16)
    torch.save({"state_dict": old.state_dict()}, tmp_path / "old.pt")
    new = BodyAutoencoder(encoder_hidden=32, latent=8, decoder_hidden=16, root_output=True)
    info = warm_start(new, tmp_path / "old.pt")
    assert info["grown"] == 2 and not info["skipped"]
    x = torch.randn(4, 900)
    with torch.no_grad():
        torch.testing.assert_close(new(x)[0], old(x))


def test_paper_hand_parameter_count_and_shapes():
    cfg = load_config(CONFIGS / "hand_paper.toml")
    model = build_model(cfg)
    assert isinstance(model, HandNet)
    assert count_parameters(model) == PAPER_HAND_PARAMS == 43_124
    assert model.eval()(torch.randn(4, 360)).shape == (4, 180)


@pytest.mark.parametrize("name", sorted(p.stem for p in CONFIGS.glob("*.toml")))
def test_every_config_loads_and_builds(name):
    cfg = load_config(CONFIGS / f"{name}.toml")
    assert cfg["kind"] in ("body", "hand")
    assert cfg["export"]["opset"] == 17
    build_model(cfg)


def test_paper_config_matches_paper_sizes():
    m = load_config(CONFIGS / "body_paper.toml")["model"]
    assert (m["window"], m["encoder_layers"], m["encoder_hidden"], m["latent"], m["decoder_layers"], m["decoder_hidden"], m["dropout"]) == (10, 4, 1024, 300, 4, 512, 0.0)
    t = load_config(CONFIGS / "body_paper.toml")["train"]
    assert t["fk_weight"] == 0.0
    d = load_config(CONFIGS / "body_paper.toml")["data"]
    assert (d["copies"], d["noise_mm"], d["noise_deg"], d["offset_mm"], d["offset_deg"]) == (1, 0.0, 0.0, 0.0, 0.0)


def test_rot6d_identity_and_orthonormal():
    eye6 = torch.tensor([1.0, 0, 0, 0, 1, 0])
    torch.testing.assert_close(rot6d_to_matrix(eye6), torch.eye(3))
    r = rot6d_to_matrix(torch.randn(50, 6))
    torch.testing.assert_close(r.transpose(-1, -2) @ r, torch.eye(3).expand(50, 3, 3), atol=1e-5, rtol=0)
    assert torch.allclose(torch.linalg.det(r), torch.ones(50), atol=1e-5)


# pelvis -> spine -> head, pelvis -> leg
TINY_SKELETON = {
    "joints": ["pelvis", "spine", "head", "leg"],
    "parents": [-1, 0, 1, 0],
    "body_joints": ["pelvis", "spine", "head", "leg"],
    "body_target_joints": ["spine", "head", "leg"],
}
TINY_OFFSETS = [[0, 1.0, 0], [0, 0.1, 0], [0, 0.2, 0], [0.1, -0.1, 0]]


def test_fk_identity_pose_adds_offsets():
    fk = BodyFK(TINY_SKELETON)
    pose = torch.tensor([1.0, 0, 0, 0, 1, 0]).repeat(1, 2, 3)  # [1, 2 frames, 18]
    offsets = torch.tensor([TINY_OFFSETS])
    pos = fk.positions(pose, offsets)
    torch.testing.assert_close(pos[0, 1], torch.tensor([[0, 0.1, 0], [0, 0.3, 0], [0.1, -0.1, 0]]))


def test_root_metrics_read_the_pelvis_tracker_of_a_body_aware_input_too():
    fk = BodyFK(TINY_SKELETON)
    torch.manual_seed(0)
    n, frames = 2, 10
    pose = torch.tensor([1.0, 0, 0, 0, 1, 0]).repeat(n, frames, 3)
    root = torch.cat([torch.tensor([1.0, 0, 0, 0, 1, 0]).repeat(n, frames, 1), torch.zeros(n, frames, 3)], dim=-1)
    offsets = torch.tensor([TINY_OFFSETS]).repeat(n, 1, 1)
    window = torch.randn(n, frames, 90)
    plain = root_metrics(fk, window, pose, pose, root, root, (offsets, offsets))
    aware = root_metrics(fk, torch.cat([window.reshape(n, -1), torch.randn(n, 10)], dim=1), pose, pose, root, root, (offsets, offsets))
    for key, value in plain.items():
        torch.testing.assert_close(aware[key], value, msg=key)


def test_val_split_is_by_file_and_stable():
    files = [f"clip_{i:04d}.bvh" for i in range(200)]
    a = choose_val_files(files, 0.05, 1234)
    assert len(a) == 10
    assert a == choose_val_files(list(reversed(files)) + files, 0.05, 1234)
    assert choose_val_files(["only.bvh"], 0.05, 1) == set()


def test_adding_a_folder_keeps_the_other_folders_val_clips():
    bandai = [{"file": f"b_{i:04d}.bvh", "path": f"/data/bandai/b_{i:04d}.bvh"} for i in range(200)]
    mixamo = [{"file": f"m_{i:03d}.bvh", "path": f"/data/mixamo/m_{i:03d}.bvh"} for i in range(40)]
    alone = choose_val_clips(bandai, 0.05, 1234)
    both = choose_val_clips(mixamo + bandai, 0.05, 1234)
    assert (both[len(mixamo):] == alone).all()
    assert both[: len(mixamo)].sum() == 2 and alone.sum() == 10
    picked = {c["file"] for c, v in zip(bandai, alone) if v}
    assert picked == choose_val_files([c["file"] for c in bandai], 0.05, 1234)


def _split_with_exact(n_exact: int, n_aug: int) -> Split:
    exact = np.array([True] * n_exact + [False] * n_aug)
    n = len(exact)
    return Split(inputs=np.zeros((n, 1)), targets=np.zeros((n, 1)), clip=np.zeros(n, dtype=np.int32), train_idx=np.arange(n), val_idx=np.zeros(0, dtype=np.int64), val_clip_files=[], stats={}, manifest={}, exact=exact)


def test_epoch_order_draws_the_exact_share():
    split = _split_with_exact(100, 900)
    order = epoch_order(split, np.random.default_rng(0), 600, 0.5)
    assert len(order) == 600 and split.exact[order].sum() == 300
    assert len(np.unique(order[split.exact[order]])) == 100, "a small pool is used whole before repeating"
    assert len(np.unique(order[~split.exact[order]])) == 300, "no repeats while the pool lasts"
    plain = epoch_order(split, np.random.default_rng(0), 600, 0.0)
    assert len(np.unique(plain)) == 600
    assert np.array_equal(plain, np.random.default_rng(0).permutation(split.train_idx)[:600]), "share 0 keeps the old draw"


def test_epoch_order_refuses_a_share_it_cannot_draw():
    with pytest.raises(ValueError, match="exact_copy"):
        epoch_order(dataclasses.replace(_split_with_exact(0, 10), exact=None), np.random.default_rng(0), 8, 0.3)
    with pytest.raises(ValueError, match="both"):
        epoch_order(_split_with_exact(0, 10), np.random.default_rng(0), 8, 0.3)
    with pytest.raises(ValueError, match="share"):
        epoch_order(_split_with_exact(5, 5), np.random.default_rng(0), 8, 1.0)


def test_fixtures_write_the_root_output_and_drop_a_stale_one(tmp_path, monkeypatch):
    import tracksuit_train.fixtures as fixtures

    monkeypatch.setattr(fixtures, "FIXTURE_DIR", tmp_path)
    x, pose, root = np.zeros((2, 3), np.float32), np.ones((2, 4), np.float32), np.full((2, 5), 2.0, np.float32)
    written = fixtures.save_fixtures("m", x, [pose, root])
    assert [p.name for p in written] == ["m_input.npy", "m_output.npy", "m_root_output.npy"]
    assert np.array_equal(np.load(tmp_path / "m_root_output.npy"), root)
    fixtures.save_fixtures("m", x, [pose])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m_input.npy", "m_output.npy"]
