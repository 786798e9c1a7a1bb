#!/usr/bin/env python3
"""The user's path of issue 13 over a folder of motion: for every .bvh,

    tracksuit trackers CLIP.bvh -o LOG.csv [--noise-mm 5 --noise-deg 1 --offset-mm 10 --offset-deg 3]
    tracksuit convert LOG.csv -o OUT.bvh --delay 1 --fps 30 [--calibration FILE]
    tracksuit retarget CLIP.bvh -o GT.bvh --fps 30
    tracksuit compare GT.bvh OUT.bvh --shift 0 --json

then prints each clip's numbers and the means (over clips, and weighted by frames as
`tracksuit eval` weights them). Clip i of the folder (sorted, as `tracksuit eval` lists it) gets
`tracksuit eval`'s seed for it (`clip_seed`: seed ^ i * 0x9E3779B97F4A7C15), so `--noisy` draws
the very trackers `tracksuit eval --trackers noisy --seed SEED` feeds. Scratch files go to a
temporary folder (or --work).

    scripts/user_path.py $TRACKSUIT_DATA/bandai-namco/test --noisy --limit 20

Without a calibration option `convert` calibrates as it does by default; `--calibrations
DIR/calibrations` converts each clip with the calibration `tracksuit eval --out DIR` fitted for
it, which reproduces eval's `calibrated` numbers through the user's commands.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

GOLDEN = 0x9E37_79B9_7F4A_7C15
NOISE = ["--noise-mm", "5", "--noise-deg", "1", "--offset-mm", "10", "--offset-deg", "3"]


def clip_seed(seed, index):
    """tracksuit_eval::clip_seed: the seed of clip `index` of an evaluation seeded `seed`."""
    return seed ^ ((index * GOLDEN) % 2**64)


def run(binary, args):
    done = subprocess.run([binary, *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"tracksuit {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout


def one_clip(binary, clip, work, options, seed, calibration):
    log, out, gt = work / "log.csv", work / "out.bvh", work / "gt.bvh"
    trackers = ["trackers", str(clip), "-o", str(log), "--force", "--seed", str(seed)]
    run(binary, trackers + (NOISE if options.noisy else []))
    convert = ["convert", str(log), "-o", str(out), "--delay", str(options.delay)]
    convert += ["--fps", "30", "--force"]
    if calibration:
        convert += ["--calibration", str(calibration)]
    run(binary, convert)
    run(binary, ["retarget", str(clip), "-o", str(gt), "--fps", "30", "--force"])
    return json.loads(run(binary, ["compare", str(gt), str(out), "--shift", options.shift, "--json"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="folder of .bvh motion (as tracksuit eval --data)")
    parser.add_argument("--bin", default=os.environ.get("TRACKSUIT_BIN", "target/release/tracksuit"))
    parser.add_argument("--noisy", action="store_true", help="the noisy trackers of tracksuit eval")
    parser.add_argument("--calibration", type=Path, help="passed to convert --calibration")
    parser.add_argument("--calibrations", type=Path,
                        help="a folder of per-clip calibrations as tracksuit eval --out DIR writes "
                             "them (DIR/calibrations/NNNN-NAME.json): clip i converts with its own")
    parser.add_argument("--delay", type=int, default=1)
    parser.add_argument("--shift", default="0", help="compare --shift: 0 (as eval scores) or auto")
    parser.add_argument("--seed", type=int, default=0, help="tracksuit eval --seed")
    parser.add_argument("--limit", type=int, help="only the first N clips (sorted)")
    parser.add_argument("--work", type=Path, help="scratch folder (default: a temporary one)")
    options = parser.parse_args()
    listed = sorted(p for p in options.folder.iterdir() if p.suffix.lower() == ".bvh")
    clips = list(enumerate(listed))[: options.limit]
    if not clips:
        sys.exit(f"no .bvh files in {options.folder}")
    with tempfile.TemporaryDirectory() as scratch:
        work = options.work or Path(scratch)
        work.mkdir(parents=True, exist_ok=True)
        rows = []
        for index, clip in clips:
            try:
                calibration = options.calibration
                if options.calibrations:
                    calibration = options.calibrations / f"{index:04}-{clip.stem}.json"
                c = one_clip(options.bin, clip, work, options, clip_seed(options.seed, index),
                             calibration)
            except RuntimeError as error:
                print(f"{clip.name}: skipped: {error}", file=sys.stderr)
                continue
            rows.append(c)
            print(f"{clip.name}: {c['mpjpe_cm']:.2f} cm, {c['mpjre_deg']:.2f} deg, "
                  f"shift {c['shift_frames']}, {c['frames']} frames", flush=True)
    if not rows:
        sys.exit("no clip could be scored")
    frames = sum(r["frames"] for r in rows)
    for key, unit in (("mpjpe_cm", "cm"), ("mpjre_deg", "deg")):
        per_clip = sum(r[key] for r in rows) / len(rows)
        weighted = sum(r[key] * r["frames"] for r in rows) / frames
        print(f"{key}: mean over {len(rows)} clips {per_clip:.2f} {unit}, "
              f"over {frames} frames {weighted:.2f} {unit}")


if __name__ == "__main__":
    main()
