"""Int8 fast path: per-row quantisation of an exported body model.

    python -m tracksuit_train.quantize --src ../models/body.onnx --dst ../models/body_int8.onnx --fixture-name body_int8

Every dense layer (Gemm / MatMul with constant weights) becomes a ``MatMulInteger`` whose input
is quantised **per row**: each window gets its own uint8 scale and zero point from its own min
and max (0 included, as ``DynamicQuantizeLinear`` does for a whole tensor), so a window's output
does not depend on the other windows of its batch (the earlier ``quantize_dynamic`` model took
one scale over the whole batch). The zero point is taken out afterwards in float
(``z_row * colsum(W_q)``), so the integer product has no zero points on the activation side.

Weights are per output channel and cannot saturate any x86 kernel: ``--weights u8`` (the
default) stores 8-bit codes as uint8 around 128, which ONNX Runtime multiplies with its u8u8
kernels (16-bit operands, exact int32 sums); ``--weights s7`` keeps int8 codes within +-64, so
the u8s8 kernels of CPUs without AVX-512 VNNI / AVX-VNNI, which add pairs of u8 x s8 products
into saturating 16-bit sums (VPMADDUBSW), cannot saturate: 2 x 255 x 64 = 32,640 <= 32,767.
``check_no_saturation`` refuses any other model; ``training/tests/test_quantize.py`` compares
onnxruntime with the ONNX reference evaluator.

``--scheme static`` makes the onnxruntime ``quantize_static`` (QDQ) variant instead, with static
activation scales calibrated on windows of the config's *training* split (never its validation
clips, never a test split); it was measured on the validation clips and not chosen
(models/README.md, "int8").

The model's metadata is kept, with ``tracksuit.quantized`` added. Fixtures: the source model's
fixture input and the int8 model's own onnxruntime output, for the Rust parity test. Its
accuracy against fp32 is measured by ``tracksuit eval`` (models/README.md).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
from onnx import numpy_helper
from onnxruntime.quantization import CalibrationDataReader, CalibrationMethod, QuantFormat, QuantType, quantize_static

from .config import load_config
from .data import load_split
from .fixtures import FIXTURE_DIR, save_fixtures

# Largest |s8 weight code| for which a pair of u8 x s8 products fits a signed 16-bit sum.
SATURATION_FREE_WEIGHT_CODE = 32767 // (2 * 255)  # 64
CALIBRATION_BATCH = 256


@dataclass(frozen=True)
class Scheme:
    """How to quantise: per row or static, the weights' codes, and (static) the calibration."""

    kind: str = "per_row"  # "per_row": per-window activation scales; "static": calibrated scales (QDQ)
    weights: str = "u8"  # "u8": 8-bit codes as uint8 (u8u8 kernels); "s7": int8 with 7-bit codes (u8s8 kernels)
    method: str = "minmax"  # "minmax" | "percentile" | "entropy"
    percentile: float = 99.999
    fp32_output_layer: bool = False

    def describe(self, windows: int) -> str:
        """What was done, for ``tracksuit.quantized`` (``windows``: calibration windows, static)."""
        if self.kind == "per_row":
            weights = {"s7": "int8 weights with 7-bit codes", "u8": "8-bit weights stored as uint8 around 128 (u8u8)"}[self.weights]
            text = (
                f"per-row int8 (tracksuit_train.quantize): {weights} per output channel; uint8 activations "
                "with one scale and zero point per window (its own min and max, 0 included), MatMulInteger"
            )
            return text + ("; output layer in fp32" if self.fp32_output_layer else "")
        weights = {"s7": "int8 weights with 7-bit codes (reduce_range)", "u8": "uint8 weights (u8u8)"}[self.weights]
        method = f"percentile {self.percentile}" if self.method == "percentile" else self.method
        text = (
            f"static QDQ (onnxruntime quantize_static): {weights}, per channel; uint8 activations with "
            f"static scales, {method} calibration on {windows} training windows"
        )
        return text + ("; output layer in fp32" if self.fp32_output_layer else "")


class WindowReader(CalibrationDataReader):
    """Feeds calibration windows to quantize_static in batches."""

    def __init__(self, input_name: str, windows: np.ndarray):
        self.input_name = input_name
        self.batches = [windows[i : i + CALIBRATION_BATCH] for i in range(0, len(windows), CALIBRATION_BATCH)]
        self.position = 0

    def get_next(self) -> dict | None:
        if self.position >= len(self.batches):
            return None
        self.position += 1
        return {self.input_name: self.batches[self.position - 1]}

    def rewind(self) -> None:
        self.position = 0


def calibration_windows(cfg: dict, count: int, seed: int = 0, dataset: str | Path | None = None) -> np.ndarray:
    """``count`` model input rows (window features, then the body measurements for a body-aware
    model) drawn with ``seed`` from the training windows of the config's dataset (the
    validation clips, chosen as in training, are left out)."""
    body_aware = bool(cfg["model"].get("body_measurements", False))
    split = load_split(
        dataset or cfg["data"]["dataset"],
        "body",
        cfg["data"]["val_fraction"],
        cfg["data"]["val_seed"],
        mmap=True,
        measurements=body_aware,
    )
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(split.train_idx, size=min(count, len(split.train_idx)), replace=False))
    rows = np.asarray(split.inputs[idx], dtype=np.float32).reshape(len(idx), -1)
    if body_aware:
        rows = np.concatenate([rows, np.asarray(split.measurements[idx], dtype=np.float32)], axis=1)
    return np.ascontiguousarray(rows)


def output_layer_nodes(src: Path) -> list[str]:
    """Names of the MatMul/Gemm nodes whose result feeds a graph output without another
    MatMul/Gemm in between (the output layer), to keep them in fp32."""
    model = onnx.load(str(src), load_external_data=False)
    producer = {out: node for node in model.graph.node for out in node.output}
    found: list[str] = []
    stack = [o.name for o in model.graph.output]
    seen: set[str] = set()
    while stack:
        name = stack.pop()
        node = producer.get(name)
        if node is None or node.name in seen:
            continue
        seen.add(node.name)
        if node.op_type in ("MatMul", "Gemm"):
            found.append(node.name)
            continue
        stack.extend(node.input)
    return sorted(found)


def weight_codes(model: onnx.ModelProto) -> dict[str, np.ndarray]:
    """The integer weight tensors of a quantised model, by name: the second input of every
    MatMulInteger, and every initializer dequantised into the second input of a MatMul/Gemm (QDQ)."""
    inits = {i.name: i for i in model.graph.initializer}
    producer = {out: node for node in model.graph.node for out in node.output}
    found: dict[str, np.ndarray] = {}
    for node in model.graph.node:
        if node.op_type == "MatMulInteger" and node.input[1] in inits:
            found[node.input[1]] = numpy_helper.to_array(inits[node.input[1]])
            continue
        if node.op_type not in ("MatMul", "Gemm") or len(node.input) < 2:
            continue
        dq = producer.get(node.input[1])
        if dq is not None and dq.op_type == "DequantizeLinear" and dq.input[0] in inits:
            found[dq.input[0]] = numpy_helper.to_array(inits[dq.input[0]])
    return found


def check_no_saturation(model: onnx.ModelProto) -> int:
    """Raises ValueError unless every quantised weight is uint8 or an int8 code within
    +-SATURATION_FREE_WEIGHT_CODE (so non-VNNI u8s8 kernels cannot saturate); returns the count
    of weight tensors checked."""
    codes = weight_codes(model)
    if not codes:
        raise ValueError("no quantised MatMul/Gemm weights found")
    for name, code in codes.items():
        if code.dtype == np.int8 and int(np.abs(code.astype(np.int32)).max()) > SATURATION_FREE_WEIGHT_CODE:
            raise ValueError(f"weight {name}: int8 codes beyond +-{SATURATION_FREE_WEIGHT_CODE} can saturate u8s8 kernels without VNNI")
    return len(codes)


def extra_options(scheme: Scheme) -> dict:
    """quantize_static's extra options: the MatMul/Gemm results stay float (QGemm with a float
    output: no requantisation of the layer outputs, and the model's outputs are not rounded to
    256 levels), and the calibration percentile."""
    options: dict = {"OpTypesToExcludeOutputQuantization": ["MatMul", "Gemm"]}
    if scheme.method == "percentile":
        options["CalibPercentile"] = scheme.percentile
    return options


def dense_weight(node: onnx.NodeProto, inits: dict[str, onnx.TensorProto]) -> tuple[np.ndarray, np.ndarray | None] | None:
    """The ``[K, N]`` weight matrix and the bias (or None) of a MatMul, or of a Gemm computing
    ``X @ B(^T) + C`` with alpha = beta = 1 and X not transposed, whose weights are
    initializers; None for any other node."""
    if node.op_type not in ("MatMul", "Gemm") or len(node.input) < 2 or node.input[1] not in inits:
        return None
    attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
    if node.op_type == "Gemm" and (attrs.get("alpha", 1.0) != 1.0 or attrs.get("beta", 1.0) != 1.0 or attrs.get("transA", 0)):
        return None
    weight = numpy_helper.to_array(inits[node.input[1]]).astype(np.float32)
    if weight.ndim != 2:
        return None
    if attrs.get("transB", 0):
        weight = weight.T
    bias = None
    if node.op_type == "Gemm" and len(node.input) > 2 and node.input[2]:
        if node.input[2] not in inits:
            return None
        bias = numpy_helper.to_array(inits[node.input[2]]).astype(np.float32)
    return weight, bias


def weight_initializers(p: str, weight: np.ndarray, weights: str) -> list[onnx.TensorProto]:
    """The ``[K, N]`` ``weight`` as codes per output channel (``p/weight_code``: int8 within
    +-64 for "s7", 8-bit codes stored as uint8 around 128 for "u8"), their scales, the codes'
    column sums (for the zero-point correction) and the constants of ``row_quantized_nodes``."""
    top = SATURATION_FREE_WEIGHT_CODE if weights == "s7" else 127
    scale = np.maximum(np.abs(weight).max(axis=0), np.float32(1e-30)) / top
    code = np.clip(np.round(weight / scale), -top, top).astype(np.int8)
    stored = code if weights == "s7" else (code.astype(np.int16) + 128).astype(np.uint8)
    inits = [
        numpy_helper.from_array(stored, f"{p}/weight_code"),
        numpy_helper.from_array(scale.astype(np.float32), f"{p}/weight_scale"),
        numpy_helper.from_array(code.astype(np.int64).sum(axis=0).astype(np.float32), f"{p}/weight_code_colsum"),
        numpy_helper.from_array(np.array(0.0, np.float32), f"{p}/zero"),
        numpy_helper.from_array(np.array(255.0, np.float32), f"{p}/u8_max"),
        numpy_helper.from_array(np.array(np.finfo(np.float32).tiny, np.float32), f"{p}/tiny"),
    ]
    if weights != "s7":
        inits.append(numpy_helper.from_array(np.array(128, np.uint8), f"{p}/weight_zero_point"))
    return inits


def row_code_nodes(p: str, x: str) -> list[onnx.NodeProto]:
    """Nodes quantising ``x`` per row: ``p/scale`` and ``p/zp`` (float, ``[rows, 1]``) from each
    row's min and max with 0 included, and the codes ``p/x_code`` (uint8)."""
    h = onnx.helper
    return [
        h.make_node("ReduceMin", [x], [f"{p}/min"], axes=[-1], keepdims=1),
        h.make_node("ReduceMax", [x], [f"{p}/max"], axes=[-1], keepdims=1),
        h.make_node("Min", [f"{p}/min", f"{p}/zero"], [f"{p}/lo"]),
        h.make_node("Max", [f"{p}/max", f"{p}/zero"], [f"{p}/hi"]),
        h.make_node("Sub", [f"{p}/hi", f"{p}/lo"], [f"{p}/span"]),
        h.make_node("Div", [f"{p}/span", f"{p}/u8_max"], [f"{p}/scale_raw"]),
        h.make_node("Max", [f"{p}/scale_raw", f"{p}/tiny"], [f"{p}/scale"]),
        h.make_node("Div", [f"{p}/lo", f"{p}/scale"], [f"{p}/lo_steps"]),
        h.make_node("Neg", [f"{p}/lo_steps"], [f"{p}/zp_raw"]),
        h.make_node("Round", [f"{p}/zp_raw"], [f"{p}/zp_round"]),
        h.make_node("Clip", [f"{p}/zp_round", f"{p}/zero", f"{p}/u8_max"], [f"{p}/zp"]),
        h.make_node("Div", [x, f"{p}/scale"], [f"{p}/x_steps"]),
        h.make_node("Round", [f"{p}/x_steps"], [f"{p}/x_round"]),
        h.make_node("Add", [f"{p}/x_round", f"{p}/zp"], [f"{p}/x_shift"]),
        h.make_node("Clip", [f"{p}/x_shift", f"{p}/zero", f"{p}/u8_max"], [f"{p}/x_clip"]),
        h.make_node("Cast", [f"{p}/x_clip"], [f"{p}/x_code"], to=onnx.TensorProto.UINT8),
    ]


def product_nodes(p: str, y: str, weights: str, bias: bool) -> list[onnx.NodeProto]:
    """Nodes from the codes to ``y``: the integer product, the zero-point correction, both
    scales and the bias (``p/bias``, when ``bias``)."""
    h = onnx.helper
    matmul_inputs = [f"{p}/x_code", f"{p}/weight_code"] + ([] if weights == "s7" else ["", f"{p}/weight_zero_point"])
    nodes = [
        h.make_node("MatMulInteger", matmul_inputs, [f"{p}/acc"]),
        h.make_node("Cast", [f"{p}/acc"], [f"{p}/acc_f"], to=onnx.TensorProto.FLOAT),
        h.make_node("Mul", [f"{p}/zp", f"{p}/weight_code_colsum"], [f"{p}/zp_term"]),
        h.make_node("Sub", [f"{p}/acc_f", f"{p}/zp_term"], [f"{p}/centred"]),
        h.make_node("Mul", [f"{p}/centred", f"{p}/scale"], [f"{p}/row_scaled"]),
        h.make_node("Mul", [f"{p}/row_scaled", f"{p}/weight_scale"], [f"{p}/product" if bias else y]),
    ]
    if bias:
        nodes.append(h.make_node("Add", [f"{p}/product", f"{p}/bias"], [y]))
    return nodes


def row_quantized_nodes(node: onnx.NodeProto, weight: np.ndarray, bias: np.ndarray | None, weights: str = "u8") -> tuple[list, list]:
    """Nodes and initializers computing ``node``'s result with its input quantised per row (one
    uint8 scale and zero point per window, from that row's own min and max, 0 included, as
    DynamicQuantizeLinear does per tensor) and its weights as codes per output channel
    (``weight_initializers``): ``y = s_row * w_col * (q @ W_q - z_row * colsum(W_q)) + bias``."""
    p = f"{node.name}/rowq"
    inits = weight_initializers(p, weight, weights)
    nodes = row_code_nodes(p, node.input[0]) + product_nodes(p, node.output[0], weights, bias is not None)
    if bias is not None:
        inits.append(numpy_helper.from_array(bias, f"{p}/bias"))
    return nodes, inits


def quantize_per_row(src: Path, exclude: list[str], weights: str = "u8") -> tuple[onnx.ModelProto, int]:
    """``src`` with every dense layer (but ``exclude``) quantised per row
    (``row_quantized_nodes``); returns the model and the count of layers quantised."""
    model = onnx.load(str(src))
    inits = {i.name: i for i in model.graph.initializer}
    nodes, added, done, replaced = [], [], 0, set()
    for node in model.graph.node:
        dense = None if node.name in exclude else dense_weight(node, inits)
        if dense is None:
            nodes.append(node)
            continue
        new_nodes, new_inits = row_quantized_nodes(node, *dense, weights)
        nodes.extend(new_nodes)
        added.extend(new_inits)
        replaced.update(node.input[1:])
        done += 1
    still_used = {name for node in nodes for name in node.input}
    kept = [i for i in model.graph.initializer if i.name not in replaced or i.name in still_used]
    del model.graph.node[:]
    model.graph.node.extend(nodes)
    del model.graph.initializer[:]
    model.graph.initializer.extend(kept + added)
    onnx.checker.check_model(model)
    return model, done


def quantize(src: Path, dst: Path, windows: np.ndarray | None = None, scheme: Scheme = Scheme()) -> str:
    """Writes the int8 model of ``src`` to ``dst`` (atomically), keeping the metadata; the
    static scheme is calibrated on ``windows``. Returns what was done, as recorded in
    ``tracksuit.quantized``."""
    layer = output_layer_nodes(src) if scheme.fp32_output_layer else []
    with tempfile.TemporaryDirectory(dir=dst.parent) as tmp:
        if scheme.kind == "per_row":
            model, _ = quantize_per_row(src, layer, scheme.weights)
            how = scheme.describe(0)
        else:
            if windows is None or not len(windows):
                raise ValueError("the static scheme needs calibration windows")
            model = quantize_static_model(src, Path(tmp) / "q.onnx", windows, scheme, layer)
            how = scheme.describe(len(windows))
        check_no_saturation(model)
        source = onnx.load(str(src), load_external_data=False)
        del model.metadata_props[:]
        for prop in source.metadata_props:
            model.metadata_props.add(key=prop.key, value=prop.value)
        model.metadata_props.add(key="tracksuit.quantized", value=how)
        done = Path(tmp) / "done.onnx"
        onnx.save(model, str(done))
        shutil.move(str(done), dst)
    return how


def quantize_static_model(src: Path, raw: Path, windows: np.ndarray, scheme: Scheme, exclude: list[str]) -> onnx.ModelProto:
    """onnxruntime quantize_static (QDQ) of ``src`` into ``raw``, calibrated on ``windows``."""
    methods = {"minmax": CalibrationMethod.MinMax, "percentile": CalibrationMethod.Percentile, "entropy": CalibrationMethod.Entropy}
    input_name = onnx.load(str(src), load_external_data=False).graph.input[0].name
    quantize_static(
        str(src),
        str(raw),
        WindowReader(input_name, windows),
        quant_format=QuantFormat.QDQ,
        op_types_to_quantize=["MatMul", "Gemm"],
        per_channel=True,
        reduce_range=scheme.weights == "s7",
        activation_type=QuantType.QUInt8,
        weight_type=QuantType.QInt8 if scheme.weights == "s7" else QuantType.QUInt8,
        nodes_to_exclude=exclude,
        calibrate_method=methods[scheme.method],
        extra_options=extra_options(scheme),
    )
    return onnx.load(str(raw))


def write_fixtures(src_name: str, dst: Path, name: str) -> float:
    """Fixture input of ``src_name``, outputs of the int8 model (``<name>_output.npy``, and
    ``<name>_root_output.npy`` for a body model with the root output); returns the max
    difference of the first output to fp32."""
    x = np.load(FIXTURE_DIR / f"{src_name}_input.npy")
    fp32 = np.load(FIXTURE_DIR / f"{src_name}_output.npy")
    session = ort.InferenceSession(str(dst), providers=["CPUExecutionProvider"])
    ys = [y.astype(np.float32) for y in session.run(None, {session.get_inputs()[0].name: x})]
    save_fixtures(name, x, ys)
    return float(np.abs(ys[0] - fp32).max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", required=True, type=Path)
    ap.add_argument("--dst", required=True, type=Path)
    ap.add_argument("--scheme", choices=["per_row", "static"], default="per_row", help="per_row: per-window activation scales; static: calibrated (QDQ)")
    ap.add_argument("--config", default="", help="static: the source model's training config (its dataset and validation split)")
    ap.add_argument("--dataset", default="", help="a build of the config's data (default: the config's data.dataset)")
    ap.add_argument("--windows", type=int, default=4096, help="calibration windows drawn from the training split")
    ap.add_argument("--seed", type=int, default=0, help="seed of the calibration draw")
    ap.add_argument("--weights", choices=["u8", "s7"], default="u8", help="u8: 8-bit codes stored as uint8 (u8u8 kernels); s7: int8 with 7-bit codes (u8s8 kernels)")
    ap.add_argument("--method", choices=["minmax", "percentile", "entropy"], default="minmax")
    ap.add_argument("--percentile", type=float, default=99.999)
    ap.add_argument("--fp32-output-layer", action="store_true", help="keep the output layer (the MatMuls feeding the outputs) in fp32")
    ap.add_argument("--fixture-name", default="", help="write models/fixtures/<name>_{input,output}.npy")
    ap.add_argument("--src-fixture-name", default="body")
    args = ap.parse_args()
    windows = None
    if args.scheme == "static":
        if not args.config:
            ap.error("--scheme static needs --config (the calibration windows come from its training split)")
        windows = calibration_windows(load_config(args.config), args.windows, args.seed, args.dataset or None)
    scheme = Scheme(args.scheme, args.weights, args.method, args.percentile, args.fp32_output_layer)
    how = quantize(args.src, args.dst, windows, scheme)
    print(f"{args.dst}: {args.dst.stat().st_size / 1e6:.1f} MB, {how}")
    if args.fixture_name:
        diff = write_fixtures(args.src_fixture_name, args.dst, args.fixture_name)
        print(f"fixtures {args.fixture_name}: max |int8 - fp32| on the fixture rows = {diff:.4f}")


if __name__ == "__main__":
    main()
