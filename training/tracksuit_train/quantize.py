"""Int8 fast path: dynamic quantisation of an exported body model (onnxruntime quantize_dynamic).

    python -m tracksuit_train.quantize --src ../models/body.onnx --dst ../models/body_int8.onnx --fixture-name body_int8

Weights become int8 (7.5 MB instead of 30 MB); activations are quantised per call. The model's
metadata is kept, with ``tracksuit.quantized`` added. Fixtures: the source model's fixture input
and the int8 model's own onnxruntime output, for the Rust parity test (the Rust side runs the
same runtime, so it must agree within 1e-4). Its accuracy against fp32 is measured on the test
split by ``tracksuit eval`` (see models/README.md).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
from onnxruntime.quantization import QuantType, quantize_dynamic

from .fixtures import FIXTURE_DIR, save_fixtures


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


def quantize(src: Path, dst: Path, per_channel: bool = False, fp32_output_layer: bool = False) -> str:
    """Writes the int8 model of ``src`` to ``dst`` (atomically), keeping the metadata; returns
    what was done, as recorded in ``tracksuit.quantized``."""
    layer = output_layer_nodes(src) if fp32_output_layer else []
    # quantize_dynamic first splits a Gemm into <name>_MatMul + <name>_Add: name both
    exclude = layer + [f"{n}_MatMul" for n in layer]
    how = "dynamic int8 weights (onnxruntime quantize_dynamic, QInt8" + (", per channel" if per_channel else "") + ")"
    if layer:
        how += f"; output layer in fp32 ({', '.join(layer)})"
    with tempfile.TemporaryDirectory(dir=dst.parent) as tmp:
        raw = Path(tmp) / "q.onnx"
        quantize_dynamic(str(src), str(raw), weight_type=QuantType.QInt8, per_channel=per_channel, nodes_to_exclude=exclude)
        model = onnx.load(str(raw))
        source = onnx.load(str(src), load_external_data=False)
        del model.metadata_props[:]
        for prop in source.metadata_props:
            model.metadata_props.add(key=prop.key, value=prop.value)
        model.metadata_props.add(key="tracksuit.quantized", value=how)
        done = Path(tmp) / "done.onnx"
        onnx.save(model, str(done))
        shutil.move(str(done), dst)
    return how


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
    ap.add_argument("--fixture-name", default="", help="write models/fixtures/<name>_{input,output}.npy")
    ap.add_argument("--src-fixture-name", default="body")
    ap.add_argument("--per-channel", action="store_true", help="one int8 scale per output channel instead of per tensor")
    ap.add_argument("--fp32-output-layer", action="store_true", help="keep the output layer (the MatMuls feeding the outputs) in fp32")
    args = ap.parse_args()
    how = quantize(args.src, args.dst, per_channel=args.per_channel, fp32_output_layer=args.fp32_output_layer)
    print(f"{args.dst}: {args.dst.stat().st_size / 1e6:.1f} MB, {how}")
    if args.fixture_name:
        diff = write_fixtures(args.src_fixture_name, args.dst, args.fixture_name)
        print(f"fixtures {args.fixture_name}: max |int8 - fp32| on the fixture rows = {diff:.4f}")


if __name__ == "__main__":
    main()
