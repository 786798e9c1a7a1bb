#!/usr/bin/env bash
# Rebuild the datasets, train and export the shipped models (models/*.onnx + fixtures).
# CPU only, 2 cores: the two body runs go side by side with one thread each (on a 2-core
# machine shared with other work this was ~3x faster than one run with two threads),
# the hand runs follow. About 32 min of training on the development machine (body_root_scratch,
# the shipped body model, 31 min; body_paper 16 min alongside; hands < 1 min).
#   TRACKSUIT_BIN=/path/to/tracksuit training/scripts/train_shipped.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-../.venv/bin/python}
export PYTHONPATH=$PWD
LOGS=${LOGS:-/tmp/train-logs}
mkdir -p "$LOGS"
$PY -m tracksuit_train.build --config configs/body_paper.toml   # /tmp/out/ds (exact trackers)
$PY -m tracksuit_train.build --config configs/body_noisy.toml   # /tmp/out/ds-noisy (2 noisy copies)
$PY -m tracksuit_train.train --config configs/body_paper.toml --threads 1 > "$LOGS/body_paper.log" 2>&1 &
$PY -m tracksuit_train.train --config configs/body_root_scratch.toml --threads 1 > "$LOGS/body_root_scratch.log" 2>&1 &
wait
$PY -m tracksuit_train.train --config configs/hand_reg.toml > "$LOGS/hand_reg.log" 2>&1
$PY -m tracksuit_train.train --config configs/hand_paper.toml > "$LOGS/hand_paper.log" 2>&1
$PY -m tracksuit_train.export --config configs/body_paper.toml   # models/body_paper.onnx
$PY -m tracksuit_train.export --config configs/body_root_scratch.toml   # models/body.onnx (see models/README.md)
$PY -m tracksuit_train.export --config configs/hand_reg.toml     # models/hand.onnx
$PY -m tracksuit_train.export --config configs/hand_paper.toml   # models/hand_paper.onnx
$PY -m tracksuit_train.quantize --src ../models/body.onnx --dst ../models/body_int8.onnx --fixture-name body_int8 --per-channel   # the int8 fast path
