"""`tracksuit serve` learns the user's body from the motion, as `tracksuit convert` and
`tracksuit calibrate` do from a log: a user 8 % taller than the character (the sample walk's
trackers scaled about the floor, played forward and back), replayed through `serve`, which
saves the body it learnt; it is the body `tracksuit calibrate` fits to the same log (one fit,
the same frames)."""

import json
import subprocess

from conftest import ROOT, tracksuit_binary

SAMPLE_LOG = ROOT / "assets" / "samples" / "procedural_walk_trackers.csv"
SCALE = 1.08
LAPS = 6  # 6 x 8 s: past the first fit at 30 s


def taller_user_log(path):
    lines = SAMPLE_LOG.read_text().splitlines()
    header = [line for line in lines if not line[:1].isdigit()]
    rows = [line.split(",") for line in lines if line[:1].isdigit()]
    t0, t1 = float(rows[0][0]), float(rows[-1][0])
    out = list(header)
    for lap in range(LAPS):
        for row in rows if lap % 2 == 0 else reversed(rows):
            along = float(row[0]) - t0 if lap % 2 == 0 else t1 - float(row[0])
            moved = [f"{lap * (t1 - t0) + along:.6f}", row[1]]
            moved += [f"{float(v) * SCALE:.6f}" for v in row[2:5]] + row[5:]
            out.append(",".join(moved))
    path.write_text("\n".join(out) + "\n")


def test_serve_learns_the_body_calibrate_fits(tmp_path):
    log, live, offline = tmp_path / "taller.csv", tmp_path / "live.json", tmp_path / "offline.json"
    taller_user_log(log)
    binary = str(tracksuit_binary())
    served = subprocess.run(
        [binary, "serve", "--replay", str(log), "--speed", "0", "--no-vmc-out", "--quiet",
         "--stats", "--save-calibration", str(live)],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert served.returncode == 0, served.stderr
    assert "body fitted from the last" in served.stderr, served.stderr
    stats = json.loads(served.stdout)
    assert stats["body_fits"] >= 1, stats
    subprocess.run([binary, "calibrate", str(log), "-o", str(offline)], check=True, cwd=ROOT,
                   capture_output=True)
    live_segments = json.loads(live.read_text())["segments_m"]
    offline_segments = json.loads(offline.read_text())["segments_m"]
    print("live", live_segments, "offline", offline_segments, "height", stats["body_height_m"])
    assert live_segments.keys() == offline_segments.keys()
    for name, length in offline_segments.items():
        assert abs(live_segments[name] - length) < 1e-3, (name, live_segments, offline_segments)
    # The character is 1.74 m tall (`tracksuit convert` of the sample says so): 8 % more.
    assert abs(stats["body_height_m"] - SCALE * 1.74) < 0.04, stats
    # The saved body serves: the next session starts on it.
    again = subprocess.run([binary, "serve", "--replay", str(log), "--speed", "0", "--no-vmc-out",
                            "--quiet", "--calibration", str(live)],
                           cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "body fitted" not in again.stderr


def test_save_calibration_without_enough_motion_says_so(tmp_path):
    """Eight seconds of motion are too few for a fit: nothing is written, and serve says why."""
    target = tmp_path / "me.json"
    served = subprocess.run(
        [str(tracksuit_binary()), "serve", "--replay", str(SAMPLE_LOG), "--speed", "0",
         "--no-vmc-out", "--quiet", "--save-calibration", str(target)],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert served.returncode == 1, served.stderr
    assert "no body was learnt" in served.stderr, served.stderr
    assert not target.exists()
