"""The shipped ONNX files reproduce their PyTorch fixtures (onnxruntime, <= 1e-5) and say what they are."""

import json

import numpy as np
import pytest

from tracksuit_train.config import REPO_DIR

MODELS = REPO_DIR / "models"
FIXTURES = MODELS / "fixtures"
SHIPPED = [
    # file, fixture name, input name, input width, output name, output shape after batch
    # (the shipped body model is body-aware: 900 window features, then 10 body measurements)
    ("body.onnx", "body", "features", 910, "body_pose_6d", (10, 120)),
    ("body_paper.onnx", "body_paper", "features", 900, "body_pose_6d", (10, 120)),
    ("hand.onnx", "hand", "body_pose_6d_context", 360, "finger_pose_6d", (180,)),
    ("hand_paper.onnx", "hand_paper", "body_pose_6d_context", 360, "finger_pose_6d", (180,)),
]


@pytest.mark.parametrize("file,fixture,in_name,in_width,out_name,out_shape", SHIPPED)
def test_shipped_model_matches_fixture(file, fixture, in_name, in_width, out_name, out_shape):
    ort = pytest.importorskip("onnxruntime")
    onnx = pytest.importorskip("onnx")
    path = MODELS / file
    if not path.exists():
        pytest.skip(f"{path} not exported yet (python -m tracksuit_train.export --config ...)")
    x = np.load(FIXTURES / f"{fixture}_input.npy")
    expected = np.load(FIXTURES / f"{fixture}_output.npy")
    assert x.dtype == np.float32 and expected.dtype == np.float32
    assert x.shape[1] == in_width and expected.shape[1:] == out_shape
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    (inp,), outs = sess.get_inputs(), sess.get_outputs()
    assert inp.name == in_name and outs[0].name == out_name
    assert isinstance(inp.shape[0], str), "batch axis must be dynamic"
    root_fixture = FIXTURES / f"{fixture}_root_output.npy"
    if len(outs) > 1:  # the body model's optional root output
        assert [o.name for o in outs] == [out_name, "root_pose"] and root_fixture.exists()
        expected = [expected, np.load(root_fixture)]
        assert expected[1].shape[1:] == (10, 9)
    else:
        assert not root_fixture.exists(), f"{root_fixture} belongs to no output of {file}"
        expected = [expected]
    got = sess.run(None, {in_name: x})
    one = sess.run(None, {in_name: x[:1]})  # dynamic batch: one row alone gives the same answer
    for k, e in enumerate(expected):
        assert np.max(np.abs(got[k] - e)) <= 1e-5
        assert np.max(np.abs(one[k] - e[:1])) <= 1e-5
    proto = onnx.load(str(path), load_external_data=False)
    assert proto.opset_import[0].version == 17
    meta = {p.key: p.value for p in proto.metadata_props}
    for key in ("tracksuit.config", "tracksuit.dataset_counts", "tracksuit.created", "tracksuit.training", "tracksuit.input", "tracksuit.output"):
        assert key in meta, key
    json.loads(meta["tracksuit.training"])
