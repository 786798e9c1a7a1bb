"""`tracksuit serve` learns the user's body from the motion, as `tracksuit convert` and
`tracksuit calibrate` do from a log: a user 8 % taller than the character (the sample walk's
trackers scaled about the floor, played forward and back). Sent live by python-osc, the bones
that come back change to the user's proportions once the first fit is in, the avatar's head
and hands still on the trackers; replayed through `serve`, the body saved is the body
`tracksuit calibrate` fits to the same log (one fit, the same frames)."""

import json
import statistics
import subprocess

from conftest import ROOT, tracksuit_binary
from test_vmc_interop import errors_cm, run_clip
from vmc_peer import distance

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


def thigh_m(bones):
    """The left thigh's length in a frame of bones: the knee's offset in its parent."""
    return distance(bones["LeftLowerLeg"][0], (0.0, 0.0, 0.0))


def test_a_taller_user_sent_live_gets_their_body_while_serving(serve, tmp_path):
    log = tmp_path / "taller.csv"
    taller_user_log(log)
    moments, arrivals, frames, stats = run_clip(serve, tmp_path, log)
    assert stats["dropped"] == 0, stats
    assert stats["body_fits"] >= 1, stats
    frames = [f for f in frames if "LeftLowerLeg" in f[2]]
    first = thigh_m(frames[0][2])
    changed = [k for k, f in enumerate(frames) if abs(thigh_m(f[2]) - first) > 1e-3]
    assert changed, "the bones never took the learnt body"
    fitted_at = frames[changed[0]][0]
    last = thigh_m(frames[-1][2])
    print(f"thigh {first:.3f} m -> {last:.3f} m from t = {fitted_at - arrivals[0]:.1f} s; {stats}")
    assert abs(last / first - SCALE) < 0.05, (first, last)
    # After the new body (and a second for the engine to settle on it), the avatar's head and
    # hands are still on the trackers.
    before = [f for f in frames if f[0] < fitted_at]
    for role, errors in errors_cm(moments, arrivals, before).items():
        print(f"{role}: {statistics.mean(errors):.2f} cm mean on the character's body")
    after = [f for f in frames if f[0] >= fitted_at + 1.0]
    assert len(after) > 60, len(after)
    for role, errors in errors_cm(moments, arrivals, after).items():
        mean = statistics.mean(errors)
        print(f"{role}: {mean:.2f} cm mean, {max(errors):.2f} max after the fit")
        assert mean < 2.0, (role, mean)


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
