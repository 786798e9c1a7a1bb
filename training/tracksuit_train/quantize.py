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

FIXTURE_DIR = Path(__file__).resolve().parents[2] / "models" / "fixtures"


def quantize(src: Path, dst: Path) -> None:
    """Writes the int8 model of ``src`` to ``dst`` (atomically), keeping the metadata."""
    with tempfile.TemporaryDirectory(dir=dst.parent) as tmp:
        raw = Path(tmp) / "q.onnx"
        quantize_dynamic(str(src), str(raw), weight_type=QuantType.QInt8)
        model = onnx.load(str(raw))
        source = onnx.load(str(src), load_external_data=False)
        del model.metadata_props[:]
        for prop in source.metadata_props:
            model.metadata_props.add(key=prop.key, value=prop.value)
        model.metadata_props.add(key="tracksuit.quantized", value="dynamic int8 weights (onnxruntime quantize_dynamic, QInt8)")
        done = Path(tmp) / "done.onnx"
        onnx.save(model, str(done))
        shutil.move(str(done), dst)


def write_fixtures(src_name: str, dst: Path, name: str) -> float:
    """Fixture input of ``src_name``, output of the int8 model; returns its max difference to fp32."""
    x = np.load(FIXTURE_DIR / f"{src_name}_input.npy")
    fp32 = np.load(FIXTURE_DIR / f"{src_name}_output.npy")
    session = ort.InferenceSession(str(dst), providers=["CPUExecutionProvider"])
    y = session.run(None, {session.get_inputs()[0].name: x})[0].astype(np.float32)
    np.save(FIXTURE_DIR / f"{name}_input.npy", x)
    np.save(FIXTURE_DIR / f"{name}_output.npy", y)
    return float(np.abs(y - fp32).max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", required=True, type=Path)
    ap.add_argument("--dst", required=True, type=Path)
    ap.add_argument("--fixture-name", default="", help="write models/fixtures/<name>_{input,output}.npy")
    ap.add_argument("--src-fixture-name", default="body")
    args = ap.parse_args()
    quantize(args.src, args.dst)
    print(f"{args.dst}: {args.dst.stat().st_size / 1e6:.1f} MB")
    if args.fixture_name:
        diff = write_fixtures(args.src_fixture_name, args.dst, args.fixture_name)
        print(f"fixtures {args.fixture_name}: max |int8 - fp32| on the fixture rows = {diff:.4f}")


if __name__ == "__main__":
    main()
