"""tracksuit serve against an independent VMC implementation (python-osc): tracker messages
in, HumanBodyBones out, the received skeleton checked against the trackers that were sent."""

import bisect
import json
import os
import statistics
import time
from pathlib import Path

from conftest import ROOT
from vmc_peer import (BoneReceiver, ROLES, distance, free_udp_port, read_log, to_unity,
                      vmc_bundle, world_positions)
import socket
import subprocess

import pytest
from conftest import tracksuit_binary

SAMPLE_LOG = ROOT / "assets" / "samples" / "procedural_walk_trackers.csv"

# The bone whose world position should sit on each tracker.
BONE_OF = {"head": "Head", "left_wrist": "LeftHand", "right_wrist": "RightHand"}


def send_log(moments, port, speed=1.0):
    """Sends each moment as one bundle at the log's timing (speed times faster)."""
    datagrams = [(t, vmc_bundle({r: to_unity(p) for r, p in poses.items()}))
                 for t, poses in moments]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        start, t0 = time.monotonic(), datagrams[0][0]
        for t, datagram in datagrams:
            wait = start + (t - t0) / speed - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            sock.sendto(datagram, ("127.0.0.1", port))


def read_recording(path: Path):
    """Arrival time of each recorded moment (the server's clock), in order."""
    return [t for t, _ in read_log(path)]


def tracker_at(moments, arrivals, role, t):
    """The sent tracker position (Unity) at server time t, interpolated between packets."""
    k = bisect.bisect_right(arrivals, t) - 1
    if k < 0 or k + 1 >= len(arrivals):
        return None
    a, b = to_unity(moments[k][1][role])[:3], to_unity(moments[k + 1][1][role])[:3]
    w = (t - arrivals[k]) / max(arrivals[k + 1] - arrivals[k], 1e-9)
    return tuple(x + (y - x) * w for x, y in zip(a, b))


def run_clip(serve, tmp_path, log, extra_args=()):
    vmc_in, vmc_out = free_udp_port(), free_udp_port()
    receiver = BoneReceiver(vmc_out)
    recording = tmp_path / "recording.csv"
    server = serve("--vmc-in", vmc_in, "--vmc-out", f"127.0.0.1:{vmc_out}", "--delay", 1,
                   "--record", recording, "--stats", "--quiet", *extra_args)
    moments = read_log(log)
    send_log(moments, vmc_in)
    time.sleep(0.3)
    stats = json.loads(server.stop())
    receiver.close()
    return moments, read_recording(recording), receiver.frames, stats


# The engine starts with every tracker lost and glides onto the first readings over its
# recovery (tracksuit_engine::RECOVERY_FRAMES: 10 frames at 30 fps); those frames are left out.
RECOVERY_SECS = 10 / 30


def errors_cm(moments, arrivals, frames):
    """Per role, the distance of its bone from its tracker over the frames the trackers span,
    after the first recovery."""
    errors = {role: [] for role in BONE_OF}
    for t, _, bones in frames:
        if len(bones) < 51 or t < arrivals[0] + RECOVERY_SECS:
            continue
        world = world_positions(bones)
        for role, bone in BONE_OF.items():
            tracker = tracker_at(moments, arrivals, role, t)
            if tracker is not None:
                errors[role].append(100 * distance(world[bone], tracker))
    return errors


def check_clip(serve, tmp_path, log, extra_args=()):
    moments, arrivals, frames, stats = run_clip(serve, tmp_path, log, extra_args)
    assert stats["packets"] == len(moments)
    assert stats["dropped"] == 0
    assert stats["readings"] == 6 * len(moments)
    # The recording holds every reading, at the position that was sent.
    assert len(arrivals) == len(moments)
    recorded = read_log(tmp_path / "recording.csv")
    for (_, sent), (_, got) in zip(moments, recorded):
        for role in ROLES:
            assert distance(sent[role][:3], got[role][:3]) < 1e-5
    errors = errors_cm(moments, arrivals, frames)
    report = {role: (round(statistics.mean(e), 2), round(max(e), 2), len(e))
              for role, e in errors.items()}
    print("bone to tracker, cm (mean, max, frames):", report)
    for role, (mean, _, count) in report.items():
        assert count > 100, report
        assert mean < 2.0, f"{role}: {report}"


def test_the_received_skeleton_follows_the_sent_trackers(serve, tmp_path):
    """The project's own sample walk (never trained on), on the character's body; the
    recording of the session then converts to an animation like any tracker log."""
    check_clip(serve, tmp_path, SAMPLE_LOG)
    glb = tmp_path / "session.glb"
    subprocess.run([str(tracksuit_binary()), "convert", str(tmp_path / "recording.csv"), "-o",
                    str(glb), "--no-calibrate"], check=True, cwd=ROOT, capture_output=True)
    assert glb.stat().st_size > 10_000


def test_bad_arguments_and_files_are_clear_errors(tmp_path):
    binary = str(tracksuit_binary())
    bad_map = tmp_path / "map.json"
    bad_map.write_text('{"format": "tracksuit-tracker-map", "version": 1, "trackers": {"x": "tail"}}')
    cases = [
        (["--vmc-in", "not-a-port"], "expected a port"),
        (["--tracker-map", str(bad_map)], 'unknown role "tail"'),
        (["--replay", str(tmp_path / "missing.csv")], "missing.csv"),
        (["--delay", "11"], "from 1 to 10"),
    ]
    for args, says in cases:
        out = subprocess.run([binary, "serve", *args, "--duration", "1"], cwd=ROOT,
                             capture_output=True, text=True, timeout=60)
        assert out.returncode in (1, 2), (args, out.returncode, out.stderr)
        assert says in out.stderr, (args, out.stderr)


def shared_data() -> Path | None:
    root = Path(os.environ.get("TRACKSUIT_DATA", Path.home() / ".cache" / "tracksuit-data"))
    return root if (root / "bandai-namco" / "test").is_dir() else None


def test_a_held_out_mocap_clip_on_a_calibrated_body(serve, tmp_path):
    """A Bandai Namco test-split clip, as a user would run it: its trackers, a calibration
    fitted to them (`tracksuit calibrate`), then `tracksuit serve --calibration`."""
    data = shared_data()
    if data is None:
        pytest.skip("no shared motion data (../shared/data/unpack.sh)")
    clip = sorted((data / "bandai-namco" / "test").glob("*walk*.bvh"))[0]
    log, calibration = tmp_path / "clip.csv", tmp_path / "me.json"
    binary = str(tracksuit_binary())
    subprocess.run([binary, "trackers", str(clip), "-o", str(log)], check=True, cwd=ROOT)
    subprocess.run([binary, "calibrate", str(log), "-o", str(calibration)], check=True,
                   cwd=ROOT, capture_output=True)
    check_clip(serve, tmp_path, log, ["--calibration", calibration])
