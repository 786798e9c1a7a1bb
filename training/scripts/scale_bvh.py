"""Scale every BVH of a folder: a shorter or taller performer, or one of other proportions,
doing the same motion.

    python scripts/scale_bvh.py SRC_DIR DST_DIR [FACTOR] [--legs F] [--arms F] [--spine F]

FACTOR (default 1) scales the whole body: every OFFSET and every position channel (of any
joint: Bandai Namco files have them on all joints, Mixamo files on the root only). The part
factors then scale the bones of one part on top of it, along their own directions, rotations
kept:

- ``--legs``: thigh and shin (the bones ending at the knee and the ankle: Bandai Namco
  ``LowerLeg_*``, ``Foot_*``; Mixamo ``*Leg``, ``*Foot``). The root's vertical position follows
  the longer or shorter legs (its height times ``(S + (legs - 1) * (thigh + shin)) / S``, with
  ``S`` the root's standing height, the 90th percentile over the clip), so the feet stay on the
  floor.
- ``--arms``: upper and lower arm (the bones ending at the elbow and the wrist: ``LowerArm_*``,
  ``Hand_*``; ``*ForeArm``, ``*Hand``) and the fingers under the hands.
- ``--spine``: the trunk and neck (the bones ending at ``Spine*``, ``Chest``, ``Neck``, ``Head``).

Joint names may carry a namespace (``mixamorig:LeftLeg``). Used to build the resized and
reproportioned validation and test sets of models/README.md ("Other bodies") and the
calibration measurements of docs/engine.md. Write the output outside the repository: it is
derived from the licensed motion data.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

LEG_JOINTS = {"lowerleg_l", "lowerleg_r", "foot_l", "foot_r", "leftleg", "rightleg", "leftfoot", "rightfoot"}
ARM_JOINTS = {"lowerarm_l", "lowerarm_r", "hand_l", "hand_r", "leftforearm", "rightforearm", "lefthand", "righthand"}
HAND_JOINTS = {"hand_l", "hand_r", "lefthand", "righthand"}
SPINE_JOINTS = {"chest", "neck", "head"}


def _bare(name: str) -> str:
    """The joint name without a namespace, lower case."""
    return name.rsplit(":", 1)[-1].lower()


def _part(name: str, under_hand: bool) -> str | None:
    """Which part the bone ending at joint ``name`` belongs to."""
    bare = _bare(name)
    if bare in LEG_JOINTS:
        return "legs"
    if bare in ARM_JOINTS or under_hand:
        return "arms"
    if bare.startswith("spine") or bare in SPINE_JOINTS:
        return "spine"
    return None


def scale_bvh(text: str, factor: float, legs: float = 1.0, arms: float = 1.0, spine: float = 1.0) -> str:
    """The BVH ``text`` with its offsets and position channels times ``factor``, and the bones of
    the legs, arms and spine times their own factors (see the module's help)."""
    parts = {"legs": legs, "arms": arms, "spine": spine}
    lines = text.splitlines()
    out: list[str] = []
    channel_factor: list[float] = []  # per channel: the factor of a position channel, 0 for rotations
    root_y_channel: int | None = None
    stack: list[tuple[str, bool]] = []  # (joint name, under a hand) of the open joints
    pending: tuple[str, bool] | None = None
    leg_lengths: list[float] = []
    in_motion = False
    for number, line in enumerate(lines, start=1):
        words = line.split()
        if in_motion:
            break
        if words[:1] in (["ROOT"], ["JOINT"]):
            name = words[1] if len(words) > 1 else ""
            under = bool(stack) and (stack[-1][1] or _bare(stack[-1][0]) in HAND_JOINTS)
            pending = (name, under)
        elif words[:2] == ["End", "Site"]:
            under = bool(stack) and (stack[-1][1] or _bare(stack[-1][0]) in HAND_JOINTS)
            pending = ("End Site", under)
        elif words[:1] == ["{"]:
            stack.append(pending or ("", False))
            pending = None
        elif words[:1] == ["}"]:
            if stack:
                stack.pop()
        elif words[:1] == ["OFFSET"]:
            name, under = stack[-1] if stack else ("", False)
            bone = factor * parts.get(_part(name, under) or "", 1.0)
            values = [float(v) * bone for v in words[1:]]
            if _part(name, under) == "legs":
                leg_lengths.append(sum(v * v for v in values) ** 0.5 / legs if legs else 0.0)
            line = line[: line.index("OFFSET")] + "OFFSET " + " ".join(f"{v:.6f}" for v in values)
        elif words[:1] == ["CHANNELS"]:
            name, under = stack[-1] if stack else ("", False)
            bone = factor * parts.get(_part(name, under) or "", 1.0)
            for channel in words[2:]:
                if len(stack) == 1 and channel == "Yposition":
                    root_y_channel = len(channel_factor)
                channel_factor.append(bone if channel.endswith("position") else 0.0)
        elif words[:2] == ["Frame", "Time:"]:
            in_motion = True
        out.append(line)
    frames = []
    first = len(out)
    for number, line in enumerate(lines[first:], start=first + 1):
        words = line.split()
        if not words:
            continue
        if len(words) != len(channel_factor):
            raise ValueError(f"line {number}: {len(words)} values, the hierarchy has {len(channel_factor)} channels")
        frames.append(words)
    lift = _root_lift(frames, root_y_channel, factor, legs, leg_lengths)
    for words in frames:
        values = [f"{float(v) * f:.6f}" if f else v for v, f in zip(words, channel_factor)]
        if root_y_channel is not None:
            values[root_y_channel] = f"{float(words[root_y_channel]) * factor * lift:.6f}"
        out.append(" ".join(values))
    return "\n".join(out) + "\n"


def _root_lift(frames: list[list[str]], y: int | None, factor: float, legs: float, leg_lengths: list[float]) -> float:
    """How much the root's height grows with the legs: ``(S + (legs - 1) * (thigh + shin)) / S``."""
    if y is None or legs == 1.0 or not frames or not leg_lengths:
        return 1.0
    heights = sorted(float(f[y]) * factor for f in frames)
    standing = heights[round(0.9 * (len(heights) - 1))]
    thigh_and_shin = 2.0 * sum(leg_lengths) / len(leg_lengths)  # mean bone, two per leg
    if standing <= 0.0:
        return 1.0
    return (standing + (legs - 1.0) * thigh_and_shin) / standing


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("src", type=Path)
    parser.add_argument("dst", type=Path)
    parser.add_argument("factor", type=float, nargs="?", default=1.0)
    parser.add_argument("--legs", type=float, default=1.0)
    parser.add_argument("--arms", type=float, default=1.0)
    parser.add_argument("--spine", type=float, default=1.0)
    args = parser.parse_args()
    for value in (args.factor, args.legs, args.arms, args.spine):
        if not 0.1 <= value <= 10.0:
            print(f"factor {value} is outside 0.1 .. 10", file=sys.stderr)
            return 2
    args.dst.mkdir(parents=True, exist_ok=True)
    files = sorted(args.src.glob("*.bvh"))
    for f in files:
        try:
            scaled = scale_bvh(f.read_text(), args.factor, args.legs, args.arms, args.spine)
            (args.dst / f.name).write_text(scaled)
        except ValueError as e:
            print(f"{f}: {e}", file=sys.stderr)
            return 1
    print(
        f"{len(files)} files scaled by {args.factor} (legs x{args.legs}, arms x{args.arms}, spine x{args.spine}) into {args.dst}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
