#!/usr/bin/env python3
"""Runs the same body model frame by frame (batch 1) through PyTorch eager, onnxruntime's Python
API (fp32 and int8) and tracksuit (`tracksuit bench`, whole engine frame and its body-model stage),
in one run, and prints p50/p99 and the ratios against ours. Measure on an idle machine.

    .venv/bin/python benches/compare_runtimes.py [--frames 2000] [--bin target/release/tracksuit]

The PyTorch model is rebuilt from the ONNX file's initializers (same names as the training
module's state_dict), so all three run identical weights.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "training"))


def percentiles(times_us: list[float]) -> tuple[float, float]:
    a = np.sort(np.asarray(times_us))
    return float(np.percentile(a, 50)), float(np.percentile(a, 99))


def time_calls(fn, x_rows: np.ndarray, frames: int) -> tuple[float, float]:
    for k in range(50):
        fn(x_rows[k % len(x_rows)])
    out = []
    for k in range(frames):
        t0 = time.perf_counter()
        fn(x_rows[k % len(x_rows)])
        out.append((time.perf_counter() - t0) * 1e6)
    return percentiles(out)


def torch_eager(onnx_path: Path, threads: int):
    import onnx
    import torch
    from onnx import numpy_helper

    from tracksuit_train.models import BodyAutoencoder

    torch.set_num_threads(threads)
    graph = onnx.load(str(onnx_path)).graph
    # models with the root output (a second graph output) have a wider last decoder layer
    model = BodyAutoencoder(root_output=len(graph.output) > 1)
    weights = {i.name: torch.from_numpy(numpy_helper.to_array(i).copy()) for i in graph.initializer}
    model.load_state_dict({k: weights[k] for k in model.state_dict()})
    model.eval()

    def run(row):
        with torch.no_grad():
            return model(torch.from_numpy(row))

    return run


def ort_session(path: Path, threads: int):
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = threads
    session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    name = session.get_inputs()[0].name
    return lambda row: session.run(None, {name: row})


def ours(binary: Path, model: Path, threads: int, frames: int) -> dict:
    out = subprocess.run([str(binary), "bench", "--frames", str(frames), "--threads", str(threads), "--model", str(model)], cwd=ROOT, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--bin", type=Path, default=ROOT / "target" / "release" / "tracksuit")
    args = ap.parse_args()
    fp32, int8 = ROOT / "models" / "body.onnx", ROOT / "models" / "body_int8.onnx"
    rng = np.random.default_rng(0)
    rows = rng.normal(size=(64, 1, 900)).astype(np.float32)
    results = []
    for threads in (1, 2):
        theirs = {
            "pytorch eager fp32": time_calls(torch_eager(fp32, threads), rows, args.frames),
            "onnxruntime-python fp32": time_calls(ort_session(fp32, threads), rows, args.frames),
            "onnxruntime-python int8": time_calls(ort_session(int8, threads), rows, args.frames),
        }
        for label, model in (("fp32", fp32), ("int8", int8)):
            report = ours(args.bin, model, threads, args.frames)
            body = (report["stages"]["body_model"]["p50_us"], report["stages"]["body_model"]["p99_us"])
            frame = (report["frame"]["p50_us"], report["frame"]["p99_us"])
            theirs[f"tracksuit {label} body model"] = body
            theirs[f"tracksuit {label} whole frame"] = frame
        for name, (p50, p99) in theirs.items():
            results.append((threads, name, p50, p99))
    ref = {t: dict(((n, (p50, p99)) for tt, n, p50, p99 in results if tt == t)) for t in (1, 2)}
    print("| threads | runtime (batch 1, frame by frame) | p50 (us) | p99 (us) | p50 / tracksuit int8 frame |")
    print("| --- | --- | --- | --- | --- |")
    for threads, name, p50, p99 in results:
        base = ref[threads]["tracksuit int8 whole frame"][0]
        print(f"| {threads} | {name} | {p50:.0f} | {p99:.0f} | {p50 / base:.2f} |")


if __name__ == "__main__":
    main()
