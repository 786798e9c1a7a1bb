#!/usr/bin/env bash
# Rebuild the datasets, train and export the shipped models (models/*.onnx + fixtures).
# CPU only, 2 cores, one run at a time with two threads: about 60-65 min on the development machine
# (dataset builds ~2.5 min; body_paper <= 16 min; body_calibrated, the shipped body
# model, 2572 s of epochs with 2 threads (58 min wall while evaluations shared the machine); hands < 1 min). Disk: /tmp/out/ds 2.7 GB, /tmp/out/ds-calibrated 15.8 GB (read
# memory-mapped).
#   TRACKSUIT_BIN=/path/to/tracksuit training/scripts/train_shipped.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-../.venv/bin/python}
export PYTHONPATH=$PWD
LOGS=${LOGS:-/tmp/train-logs}
mkdir -p "$LOGS"
$PY -m tracksuit_train.build --config configs/body_paper.toml   # /tmp/out/ds (exact trackers)
$PY -m tracksuit_train.build --config configs/body_calibrated.toml   # /tmp/out/ds-calibrated (Bandai + Mixamo, 4 resized noisy copies + 1 exact, each told and posed on a calibrated body)
$PY -m tracksuit_train.train --config configs/body_paper.toml --threads 2 > "$LOGS/body_paper.log" 2>&1
$PY -m tracksuit_train.train --config configs/body_calibrated.toml --threads 2 > "$LOGS/body_calibrated.log" 2>&1
$PY -m tracksuit_train.train --config configs/hand_reg.toml > "$LOGS/hand_reg.log" 2>&1
$PY -m tracksuit_train.train --config configs/hand_paper.toml > "$LOGS/hand_paper.log" 2>&1
$PY -m tracksuit_train.export --config configs/body_paper.toml   # models/body_paper.onnx
$PY -m tracksuit_train.export --config configs/body_calibrated.toml   # models/body.onnx (see models/README.md)
$PY -m tracksuit_train.export --config configs/hand_reg.toml     # models/hand.onnx
$PY -m tracksuit_train.export --config configs/hand_paper.toml   # models/hand_paper.onnx
$PY -m tracksuit_train.quantize --src ../models/body.onnx --dst ../models/body_int8.onnx --fixture-name body_int8   # the int8 fast path: per-row activation scales, u8u8 weights (models/README.md)
