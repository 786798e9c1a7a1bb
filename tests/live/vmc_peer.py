"""An independent VMC peer for tracksuit's tests, written on python-osc alone: reads a tracker
log (docs/tracker-log.md), turns each moment into a VMC bundle of /VMC/Ext/Tra/Pos messages in
Unity's coordinates (left-handed: x mirrored, quaternion (x, -y, -z, w)), and receives the
/VMC/Ext/Bone/Pos output, whose world positions it computes with its own forward kinematics
over Unity's HumanBodyBones hierarchy."""

import csv
import math
import socket
import threading
import time
from pathlib import Path

from pythonosc.osc_bundle_builder import IMMEDIATELY, OscBundleBuilder
from pythonosc.osc_message_builder import OscMessageBuilder
from pythonosc.dispatcher import Dispatcher
from pythonosc.osc_server import BlockingOSCUDPServer

ROLES = ["head", "pelvis", "left_wrist", "right_wrist", "left_ankle", "right_ankle"]

# Unity's humanoid: bone -> parent (the bones tracksuit sends).
UNITY_PARENT = {"Hips": None, "Spine": "Hips", "Chest": "Spine", "Neck": "Chest", "Head": "Neck"}
for side in ("Left", "Right"):
    UNITY_PARENT.update({
        f"{side}Shoulder": "Chest", f"{side}UpperArm": f"{side}Shoulder",
        f"{side}LowerArm": f"{side}UpperArm", f"{side}Hand": f"{side}LowerArm",
        f"{side}UpperLeg": "Hips", f"{side}LowerLeg": f"{side}UpperLeg",
        f"{side}Foot": f"{side}LowerLeg", f"{side}Toes": f"{side}Foot",
    })
    for finger in ("Thumb", "Index", "Middle", "Ring", "Little"):
        UNITY_PARENT[f"{side}{finger}Proximal"] = f"{side}Hand"
        UNITY_PARENT[f"{side}{finger}Intermediate"] = f"{side}{finger}Proximal"
        UNITY_PARENT[f"{side}{finger}Distal"] = f"{side}{finger}Intermediate"


def read_log(path: Path):
    """[(time, {role: (px, py, pz, qx, qy, qz, qw)})] in our coordinates, one per moment."""
    moments = []
    with open(path, newline="") as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        next(rows)  # the column header
        for row in rows:
            t = float(row[0])
            if not moments or moments[-1][0] != t:
                moments.append((t, {}))
            moments[-1][1][row[1]] = tuple(float(v) for v in row[2:9])
    return moments


def to_unity(pose):
    px, py, pz, qx, qy, qz, qw = pose
    return (-px, py, pz, qx, -qy, -qz, qw)


def vmc_bundle(poses_unity: dict, serials: dict | None = None) -> bytes:
    """One bundle of /VMC/Ext/Tra/Pos messages, serial = the role name unless mapped."""
    bundle = OscBundleBuilder(IMMEDIATELY)
    for role, pose in poses_unity.items():
        message = OscMessageBuilder(address="/VMC/Ext/Tra/Pos")
        message.add_arg((serials or {}).get(role, role), "s")
        for value in pose:
            message.add_arg(float(value), "f")
        bundle.add_content(message.build())
    return bundle.build().dgram


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_rotate(q, v):
    x, y, z, w = q
    vx, vy, vz = v
    # v + 2 w (q x v) + 2 q x (q x v)
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    ccx, ccy, ccz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (vx + 2 * (w * cx + ccx), vy + 2 * (w * cy + ccy), vz + 2 * (w * cz + ccz))


def world_positions(bones: dict) -> dict:
    """Unity world positions of the bones from their local (position, rotation), root at the
    origin (as /VMC/Ext/Root/Pos says)."""
    world = {}

    def solve(bone):
        if bone in world:
            return world[bone]
        pos, rot = bones[bone]
        parent = UNITY_PARENT[bone]
        if parent is None:
            world[bone] = (pos, rot)
        else:
            ppos, prot = solve(parent)
            offset = quat_rotate(prot, pos)
            world[bone] = (tuple(p + o for p, o in zip(ppos, offset)), quat_mul(prot, rot))
        return world[bone]

    for bone in bones:
        solve(bone)
    return {bone: p for bone, (p, _) in world.items()}


class BoneReceiver:
    """Collects the frames of tracksuit's VMC output: one dict of bones per /VMC/Ext/T."""

    def __init__(self, port: int):
        self.frames = []  # (T, arrival wall time, {bone: (pos, rot)})
        self.lock = threading.Lock()
        dispatcher = Dispatcher()
        dispatcher.map("/VMC/Ext/T", self._time)
        dispatcher.map("/VMC/Ext/Bone/Pos", self._bone)
        self.server = BlockingOSCUDPServer(("127.0.0.1", port), dispatcher)
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    def _time(self, _address, t):
        with self.lock:
            self.frames.append((t, time.monotonic(), {}))

    def _bone(self, _address, name, px, py, pz, qx, qy, qz, qw):
        with self.lock:
            if self.frames:
                self.frames[-1][2][name] = ((px, py, pz), (qx, qy, qz, qw))

    def close(self):
        self.server.shutdown()
        self.server.server_close()


def distance(a, b):
    return math.dist(a, b)
