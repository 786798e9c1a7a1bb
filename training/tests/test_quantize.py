"""The int8 body model (``models/body_int8.onnx``, tracksuit_train.quantize): a window's output
does not depend on its batch, nor on the CPU's int8 kernels.

CPU independence is shown two ways. Structurally: the weights are 8-bit codes stored as uint8,
which ONNX Runtime multiplies with its u8u8 kernels (16-bit operands, exact int32 sums), or int8
codes within +-64, for which the u8s8 kernels of x86 CPUs without AVX-512 VNNI / AVX-VNNI
(VPMADDUBSW: pairs of u8 x s8 products added into saturating 16-bit sums) cannot saturate.
Numerically: ONNX Runtime's session (its integer kernels for this CPU) against the ONNX
reference evaluator (``onnx.reference``: numpy, int32 MatMulInteger, no kernel of any CPU).
Measured on an AMD EPYC with AVX2 and no VNNI, 1 thread, the 8 fixture rows and 256 synthetic
rows: identical, max abs difference 0.0 on both outputs. The same scheme with full-range int8
codes (+-127) differs there by 0.22 on every row (the saturation); see models/README.md, "int8".
"""

import numpy as np
import pytest

from tracksuit_train.config import REPO_DIR

ort = pytest.importorskip("onnxruntime")
onnx = pytest.importorskip("onnx")
from onnx import helper, numpy_helper  # noqa: E402
from onnx.reference import ReferenceEvaluator  # noqa: E402

from tracksuit_train.quantize import SATURATION_FREE_WEIGHT_CODE, Scheme, check_no_saturation, quantize, weight_codes  # noqa: E402

MODEL = REPO_DIR / "models" / "body_int8.onnx"
FIXTURES = REPO_DIR / "models" / "fixtures"
# Integer kernels vs the integer reference: measured 0.0 (bit-identical); the margin covers a
# float epilogue (Elu's exp, the scale products) rounding one ulp differently on another build.
REFERENCE_TOLERANCE = 1e-5
BATCH_TOLERANCE = 1e-4


def session(path, threads: int = 1):
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])


def windows(count: int, seed: int) -> np.ndarray:
    """The fixture rows, then ``count`` synthetic rows drawn from N(mean, std) of the model's own
    input statistics (nothing derived from the motion data): all different windows."""
    proto = onnx.load(str(MODEL), load_external_data=False)
    init = {i.name: numpy_helper.to_array(i) for i in proto.graph.initializer}
    mean, std = init["input_mean"], init["input_std"]
    rng = np.random.default_rng(seed)
    synthetic = (mean + std * rng.standard_normal((count, len(mean)))).astype(np.float32)
    return np.concatenate([np.load(FIXTURES / "body_int8_input.npy"), synthetic])


def max_diff(a: list[np.ndarray], b: list[np.ndarray]) -> float:
    return max(float(np.abs(x - y).max()) for x, y in zip(a, b))


def alone_vs_batch(sess, x: np.ndarray) -> float:
    """Largest difference between each row run alone and the same row in the batch ``x`` (and
    in ``x`` reversed: other neighbours, other positions)."""
    batch = sess.run(None, {"features": x})
    worst = max_diff([y[::-1] for y in sess.run(None, {"features": x[::-1].copy()})], batch)
    for row in range(len(x)):
        alone = sess.run(None, {"features": x[row : row + 1]})
        worst = max(worst, max_diff(alone, [y[row : row + 1] for y in batch]))
    return worst


@pytest.fixture(scope="module")
def model():
    if not MODEL.exists():
        pytest.skip(f"{MODEL} not made yet (python -m tracksuit_train.quantize ...)")
    return onnx.load(str(MODEL))


def test_int8_weights_cannot_saturate_non_vnni_kernels(model):
    assert SATURATION_FREE_WEIGHT_CODE == 64 and 2 * 255 * SATURATION_FREE_WEIGHT_CODE <= 32767
    assert check_no_saturation(model) == 8  # the 8 dense layers, all quantised
    for name, code in weight_codes(model).items():
        assert code.dtype == np.uint8 or np.abs(code.astype(np.int32)).max() <= SATURATION_FREE_WEIGHT_CODE, name
    ops = [node.op_type for node in model.graph.node]
    assert ops.count("MatMulInteger") == 8
    assert "DynamicQuantizeLinear" not in ops  # its scale is taken over the whole batch


def test_check_no_saturation_rejects_full_range_int8_weights(model):
    spoiled = onnx.ModelProto()
    spoiled.CopyFrom(model)
    name = sorted(weight_codes(spoiled))[0]
    tensor = next(i for i in spoiled.graph.initializer if i.name == name)
    code = numpy_helper.to_array(tensor).astype(np.int16) - 128
    code.flat[0] = 127
    tensor.CopyFrom(numpy_helper.from_array(code.astype(np.int8), name))
    with pytest.raises(ValueError, match="saturate"):
        check_no_saturation(spoiled)


def test_int8_kernels_match_integer_reference(model):
    x = windows(24, seed=11)
    fast = session(MODEL).run(None, {"features": x})
    reference = ReferenceEvaluator(model).run(None, {"features": x})
    diff = max_diff(fast, reference)
    print(f"onnxruntime integer kernels vs onnx reference evaluator: max abs diff {diff}")
    assert diff <= REFERENCE_TOLERANCE


@pytest.mark.parametrize("threads", [1, 2])
def test_int8_window_alone_equals_in_batch(model, threads):
    x = windows(120, seed=5)
    worst = alone_vs_batch(session(MODEL, threads), x)
    print(f"{threads} threads: window alone vs in a batch of {len(x)}: max abs diff {worst}")
    assert worst <= BATCH_TOLERANCE


def tiny_dense_model() -> onnx.ModelProto:
    """features [batch, 6] -> Gemm 6x5 -> Elu -> Gemm 5x3 -> out, with fixed random weights."""
    rng = np.random.default_rng(3)
    w1, b1 = rng.standard_normal((5, 6)).astype(np.float32), rng.standard_normal(5).astype(np.float32)
    w2, b2 = rng.standard_normal((3, 5)).astype(np.float32), rng.standard_normal(3).astype(np.float32)
    nodes = [
        helper.make_node("Gemm", ["features", "w1", "b1"], ["h"], name="l1", transB=1),
        helper.make_node("Elu", ["h"], ["a"], name="act"),
        helper.make_node("Gemm", ["a", "w2", "b2"], ["out"], name="l2", transB=1),
    ]
    graph = helper.make_graph(
        nodes,
        "tiny",
        [helper.make_tensor_value_info("features", onnx.TensorProto.FLOAT, ["batch", 6])],
        [helper.make_tensor_value_info("out", onnx.TensorProto.FLOAT, ["batch", 3])],
        [numpy_helper.from_array(a, n) for a, n in ((w1, "w1"), (b1, "b1"), (w2, "w2"), (b2, "b2"))],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)], ir_version=8)
    model.metadata_props.add(key="tracksuit.kind", value="body")
    return model


@pytest.mark.parametrize("weights", ["u8", "s7"])
def test_quantize_per_row_is_batch_independent_and_close(tmp_path, weights):
    src, dst = tmp_path / "tiny.onnx", tmp_path / "tiny_int8.onnx"
    onnx.save(tiny_dense_model(), str(src))
    how = quantize(src, dst, scheme=Scheme(kind="per_row", weights=weights))
    quantized = onnx.load(str(dst))
    meta = {p.key: p.value for p in quantized.metadata_props}
    assert meta["tracksuit.kind"] == "body" and meta["tracksuit.quantized"] == how
    assert check_no_saturation(quantized) == 2
    x = np.random.default_rng(4).standard_normal((40, 6)).astype(np.float32) * np.linspace(0.1, 10, 40, dtype=np.float32)[:, None]
    assert alone_vs_batch(session(dst), x) <= BATCH_TOLERANCE
    exact = session(src).run(None, {"features": x})[0]
    got = session(dst).run(None, {"features": x})[0]
    # per-row scales: the error follows each row's own size (a tiny row is not drowned by a big
    # one); measured on this 6-5-3 net: mean 0.011, worst 0.063 (u8) / 0.072 (s7) of the row's
    # largest output; a wrong zero point, scale or transposition gives errors of order 1
    relative = np.abs(got - exact).max(axis=1) / np.abs(exact).max(axis=1)
    assert relative.mean() < 0.03 and relative.max() < 0.15, relative
    assert max_diff(session(dst).run(None, {"features": x}), ReferenceEvaluator(quantized).run(None, {"features": x})) <= REFERENCE_TOLERANCE


def test_quantize_reproduces_the_shipped_model(model, tmp_path):
    """The committed body_int8.onnx is what quantize.py makes of body.onnx, byte for byte (the
    script and the model belong together)."""
    src = REPO_DIR / "models" / "body.onnx"
    if not src.exists():
        pytest.skip(f"{src} not exported")
    dst = tmp_path / "body_int8.onnx"
    quantize(src, dst)
    assert dst.read_bytes() == MODEL.read_bytes()
