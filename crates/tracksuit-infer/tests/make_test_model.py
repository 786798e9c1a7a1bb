"""Writes tests/data/tiny.onnx (MatMul + Add + Elu, [batch, 4] -> [batch, 3], opset 17)
and its fixtures tiny_input.npy / tiny_output.npy, computed here in numpy; also two
weightless stand-ins with the body and hand model signatures (body_like.onnx,
hand_like.onnx, body_root_like.onnx with the body model's optional root output, and
body_aware_like.onnx with the body-aware model's 910-wide input) for testing the typed wrappers.

Run from anywhere: `.venv/bin/python crates/tracksuit-infer/tests/make_test_model.py`.
"""

from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OUT_DIR = Path(__file__).resolve().parent / "data"
IN_DIM, OUT_DIM, BATCH = 4, 3, 5


def make_weights(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    weight = rng.standard_normal((IN_DIM, OUT_DIM)).astype(np.float32)
    bias = rng.standard_normal(OUT_DIM).astype(np.float32)
    return weight, bias


def make_model(weight: np.ndarray, bias: np.ndarray) -> onnx.ModelProto:
    nodes = [
        helper.make_node("MatMul", ["x", "weight"], ["xw"]),
        helper.make_node("Add", ["xw", "bias"], ["xwb"]),
        helper.make_node("Elu", ["xwb"], ["y"], alpha=1.0),
    ]
    graph = helper.make_graph(
        nodes,
        "tiny",
        inputs=[helper.make_tensor_value_info("x", TensorProto.FLOAT, ["batch", IN_DIM])],
        outputs=[helper.make_tensor_value_info("y", TensorProto.FLOAT, ["batch", OUT_DIM])],
        initializer=[
            numpy_helper.from_array(weight, "weight"),
            numpy_helper.from_array(bias, "bias"),
        ],
    )
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", 17)],
        producer_name="tracksuit-infer tests",
    )
    model.ir_version = 8
    helper.set_model_props(model, {"tracksuit.kind": "tiny", "tracksuit.in_dim": str(IN_DIM)})
    onnx.checker.check_model(model)
    return model


def make_body_like() -> onnx.ModelProto:
    """features[batch, 900] -> body_pose_6d[batch, 10, 120]: concat(x, x[:, :300]) reshaped."""
    consts = [
        numpy_helper.from_array(np.array([0], np.int64), "starts"),
        numpy_helper.from_array(np.array([300], np.int64), "ends"),
        numpy_helper.from_array(np.array([1], np.int64), "axes"),
        numpy_helper.from_array(np.array([-1, 10, 120], np.int64), "shape"),
    ]
    nodes = [
        helper.make_node("Slice", ["features", "starts", "ends", "axes"], ["head"]),
        helper.make_node("Concat", ["features", "head"], ["wide"], axis=1),
        helper.make_node("Reshape", ["wide", "shape"], ["body_pose_6d"]),
    ]
    graph = helper.make_graph(
        nodes,
        "body_like",
        inputs=[helper.make_tensor_value_info("features", TensorProto.FLOAT, ["batch", 900])],
        outputs=[helper.make_tensor_value_info("body_pose_6d", TensorProto.FLOAT, ["batch", 10, 120])],
        initializer=consts,
    )
    return finish(graph)


def make_body_root_like(width: int = 900, root_start: int = 0, name: str = "body_root_like") -> onnx.ModelProto:
    """features[batch, width] -> body_pose_6d[batch, 10, 120]: concat(x, x[:, :1200 - width])
    reshaped, and root_pose[batch, 10, 9]: columns root_start..root_start + 90 reshaped. With the
    defaults, body_like plus the root (the first 90 features)."""
    consts = [
        numpy_helper.from_array(np.array([0], np.int64), "starts"),
        numpy_helper.from_array(np.array([1200 - width], np.int64), "ends"),
        numpy_helper.from_array(np.array([root_start], np.int64), "root_starts"),
        numpy_helper.from_array(np.array([root_start + 90], np.int64), "root_ends"),
        numpy_helper.from_array(np.array([1], np.int64), "axes"),
        numpy_helper.from_array(np.array([-1, 10, 120], np.int64), "shape"),
        numpy_helper.from_array(np.array([-1, 10, 9], np.int64), "root_shape"),
    ]
    nodes = [
        helper.make_node("Slice", ["features", "starts", "ends", "axes"], ["head"]),
        helper.make_node("Concat", ["features", "head"], ["wide"], axis=1),
        helper.make_node("Reshape", ["wide", "shape"], ["body_pose_6d"]),
        helper.make_node("Slice", ["features", "root_starts", "root_ends", "axes"], ["root_flat"]),
        helper.make_node("Reshape", ["root_flat", "root_shape"], ["root_pose"]),
    ]
    graph = helper.make_graph(
        nodes,
        name,
        inputs=[helper.make_tensor_value_info("features", TensorProto.FLOAT, ["batch", width])],
        outputs=[
            helper.make_tensor_value_info("body_pose_6d", TensorProto.FLOAT, ["batch", 10, 120]),
            helper.make_tensor_value_info("root_pose", TensorProto.FLOAT, ["batch", 10, 9]),
        ],
        initializer=consts,
    )
    return finish(graph)


def make_body_aware_like() -> onnx.ModelProto:
    """features[batch, 910] (window, then 10 body measurements): the pose concat(x, x[:, :290]),
    the root the last 90 columns (so both outputs carry the measurements)."""
    return make_body_root_like(width=910, root_start=820, name="body_aware_like")


def make_hand_like() -> onnx.ModelProto:
    """body_pose_6d_context[batch, 360] -> finger_pose_6d[batch, 180]: the first 180 columns."""
    consts = [
        numpy_helper.from_array(np.array([0], np.int64), "starts"),
        numpy_helper.from_array(np.array([180], np.int64), "ends"),
        numpy_helper.from_array(np.array([1], np.int64), "axes"),
    ]
    nodes = [helper.make_node("Slice", ["body_pose_6d_context", "starts", "ends", "axes"], ["finger_pose_6d"])]
    graph = helper.make_graph(
        nodes,
        "hand_like",
        inputs=[helper.make_tensor_value_info("body_pose_6d_context", TensorProto.FLOAT, ["batch", 360])],
        outputs=[helper.make_tensor_value_info("finger_pose_6d", TensorProto.FLOAT, ["batch", 180])],
        initializer=consts,
    )
    return finish(graph)


def finish(graph: onnx.GraphProto) -> onnx.ModelProto:
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)], producer_name="tracksuit-infer tests")
    model.ir_version = 8
    onnx.checker.check_model(model)
    return model


def elu(x: np.ndarray) -> np.ndarray:
    return np.where(x > 0, x, np.expm1(x)).astype(np.float32)


def main() -> None:
    rng = np.random.default_rng(17)
    weight, bias = make_weights(rng)
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    onnx.save(make_model(weight, bias), OUT_DIR / "tiny.onnx")
    x = rng.standard_normal((BATCH, IN_DIM)).astype(np.float32)
    y = elu(x @ weight + bias)
    np.save(OUT_DIR / "tiny_input.npy", x)
    np.save(OUT_DIR / "tiny_output.npy", y)
    onnx.save(make_body_like(), OUT_DIR / "body_like.onnx")
    onnx.save(make_hand_like(), OUT_DIR / "hand_like.onnx")
    onnx.save(make_body_root_like(), OUT_DIR / "body_root_like.onnx")
    onnx.save(make_body_aware_like(), OUT_DIR / "body_aware_like.onnx")
    print(f"wrote {OUT_DIR}/tiny.onnx, input {x.shape}, output {y.shape}")


if __name__ == "__main__":
    main()
