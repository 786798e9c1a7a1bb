"""The viewer's live source against python-osc: `tracksuit-viewer --vmc-in PORT` under a
virtual display (xvfb-run, Mesa's lavapipe) while python-osc sends the sample walk's trackers;
its screenshot's sidecar says where the trackers and the joints under them landed on screen:
all six trackers arrived live, and each tracked joint is drawn on its tracker."""

import json
import math
import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import pytest

from conftest import ROOT, tracksuit_binary
from test_vmc_interop import SAMPLE_LOG, send_log
from vmc_peer import free_udp_port, read_log


def test_the_viewer_draws_live_vmc_trackers(tmp_path):
    if shutil.which("xvfb-run") is None:
        pytest.skip("no xvfb-run (apt-get install xvfb xauth)")
    viewer = tracksuit_binary().with_name("tracksuit-viewer")
    if not viewer.is_file():
        pytest.skip(f"no viewer binary at {viewer} (cargo build -p tracksuit-viewer)")
    port = free_udp_port()
    png = Path(os.environ.get("TRACKSUIT_LIVE_PNG", tmp_path / "live.png"))
    moments = read_log(SAMPLE_LOG)
    stop = threading.Event()

    def sender():
        while not stop.is_set():
            send_log(moments, port)

    runtime_dir = tempfile.mkdtemp()
    thread = threading.Thread(target=sender, daemon=True)
    thread.start()
    try:
        out = subprocess.run(
            ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", str(viewer), "--vmc-in", str(port),
             "--screenshot", str(png), "--frames", "90"],
            cwd=ROOT, capture_output=True, text=True, timeout=300,
            env={**os.environ, "XDG_RUNTIME_DIR": runtime_dir})
    finally:
        stop.set()
    if out.returncode != 0 and ("xvfb-run" in out.stderr or "could not open" in out.stderr):
        pytest.skip(f"no virtual display: {out.stderr[-300:]}")
    assert out.returncode == 0, out.stderr[-3000:]
    sidecar = json.loads(png.with_suffix(".json").read_text())
    trackers, joints = sidecar["trackers"], sidecar["joints"]
    assert sorted(trackers) == sorted(
        ["head", "pelvis", "left_wrist", "right_wrist", "left_ankle", "right_ankle"]), sidecar
    # The picture is 1280 x 720 with the body about 400 px tall: 15 px is about 6 cm.
    for role in ("head", "left_wrist", "right_wrist", "pelvis"):
        apart = math.dist(trackers[role], joints[role])
        assert apart < 15, f"{role}: joint {joints[role]} vs tracker {trackers[role]}"
