#!/usr/bin/env python3
"""Writes a corpus of hostile input files for tracksuit's readers, and a manifest.

Usage: scripts/hostile_corpus.py OUT_DIR
       scripts/hostile_corpus.py --fuzz-seeds FUZZ_CORPUS_DIR   (fuzz/corpus: small seeds per target)

Every file is a valid base file with one hostile mutation (a truncation, a wild number, a
broken header, an odd encoding, ...). The base files are made from the project's own samples
(assets/samples) or written here; nothing comes from outside the repository. The output is
the same byte for byte on every run (fixed seeds), about 20 MB in all.

OUT_DIR/manifest.json lists every file:
  {"file": "csv/012_time_single_row_1e300.csv", "format": "csv", "mutation": "...",
   "expect": "error", "expect_lenient": "ok_or_error", "repair": true,
   "error_mentions": ["utf-16"]}
- expect: what a strict read must do. "error": a clean error exit. "ok_or_error": success or
  a clean error (a repair is allowed). "ok": the file is valid and must be accepted.
- expect_lenient: the same for `--lenient` runs (tracker logs only; defaults to expect).
- repair: a success must report what it repaired or dropped (a count).
- error_mentions: an error message must contain one of these words (case-insensitive).
The manifest also names the base files: "calibration_log" (a short valid tracker log to run
calibrations with). docs/hostile-input.md describes the corpus and the test that runs it.
"""

from __future__ import annotations

import json
import random
import sys
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SAMPLE_BVH = REPO / "assets/samples/procedural_walk.bvh"
SAMPLE_LOG = REPO / "assets/samples/procedural_walk_trackers.csv"

# Keep the corpus small: 30 frames of the sample BVH, the first second of the sample log.
BASE_BVH_FRAMES = 30
BASE_LOG_SECONDS = 1.0
LONG_LINE_BYTES = 2 * 1024 * 1024
DEEP_LEVELS = 10_000
ESCAPES = "\x1b]0;PWNED\x07\x1b[2J"
ROLES = ["head", "pelvis", "left_wrist", "right_wrist", "left_ankle", "right_ankle"]


@dataclass
class Case:
    """One corpus file and what is expected of the commands that read it."""

    file: str
    format: str
    mutation: str
    expect: str
    data: bytes
    expect_lenient: str | None = None
    repair: bool = False
    error_mentions: list[str] = field(default_factory=list)

    def manifest_entry(self) -> dict:
        entry = {"file": self.file, "format": self.format, "mutation": self.mutation, "expect": self.expect}
        if self.expect_lenient is not None:
            entry["expect_lenient"] = self.expect_lenient
        if self.repair:
            entry["repair"] = True
        if self.error_mentions:
            entry["error_mentions"] = self.error_mentions
        return entry


class Corpus:
    """Collects the cases of one format, numbering the files in order."""

    def __init__(self, fmt: str, ext: str):
        self.fmt = fmt
        self.ext = ext
        self.cases: list[Case] = []

    def add(self, name: str, data: bytes | str, expect: str, mutation: str, **extra) -> None:
        if isinstance(data, str):
            data = data.encode("utf-8")
        assert expect in ("error", "ok_or_error", "ok"), expect
        file = f"{self.fmt}/{len(self.cases):03d}_{name}.{self.ext}"
        self.cases.append(Case(file, self.fmt, mutation, expect, data, **extra))



def add_byte_order_marks(c: Corpus, base: str) -> None:
    """The same text with a UTF-8 byte-order mark (a repair allowed), and as UTF-16 LE and BE
    (an error that must say UTF-16): the same three cases for every format."""
    c.add("utf8_bom", "\ufeff" + base, "ok_or_error", "a UTF-8 byte-order mark", error_mentions=["bom", "byte-order", "byte order"])
    c.add("utf16_le", "\ufeff".encode("utf-16-le") + base.encode("utf-16-le"), "error", "UTF-16 LE with a BOM",
          error_mentions=["utf-16", "utf16"])
    c.add("utf16_be", "\ufeff".encode("utf-16-be") + base.encode("utf-16-be"), "error", "UTF-16 BE with a BOM",
          error_mentions=["utf-16", "utf16"])

def replace_once(text: str, old: str, new: str) -> str:
    """`text` with the first `old` replaced; fails loudly when `old` is absent (a stale base)."""
    index = text.find(old)
    assert index >= 0, f"{old!r} not in the base file"
    return text[:index] + new + text[index + len(old):]


def cut_before_whitespace(text: str, fraction: float, limit: int) -> str:
    """`text` cut at the first whitespace at or after `fraction` of its length, before `limit`."""
    start = int(len(text) * fraction)
    for i in range(start, limit):
        if text[i] in " \t\n":
            return text[:i]
    raise AssertionError(f"no whitespace after {fraction}")


# ---------------------------------------------------------------------------------------------
# BVH


def base_bvh() -> str:
    """The sample BVH cut to its first frames (LF endings)."""
    text = SAMPLE_BVH.read_text(encoding="utf-8").replace("\r\n", "\n")
    head, motion = text.split("MOTION\n", 1)
    lines = motion.splitlines()
    frames = [line for line in lines[2:] if line.strip()][:BASE_BVH_FRAMES]
    return head + "MOTION\n" + f"Frames: {len(frames)}\n" + lines[1] + "\n" + "\n".join(frames) + "\n"


def bvh_frame_lines(text: str) -> tuple[str, list[str]]:
    """The text up to the first frame line, and the frame lines."""
    head, motion = text.split("MOTION\n", 1)
    lines = motion.split("\n")
    return head + "MOTION\n" + lines[0] + "\n" + lines[1] + "\n", [line for line in lines[2:] if line]


def with_frame_value(text: str, frame: int, value_index: int, value: str) -> str:
    """`text` with one channel value of one frame replaced."""
    head, frames = bvh_frame_lines(text)
    values = frames[frame].split()
    values[value_index] = value
    frames[frame] = " ".join(values)
    return head + "\n".join(frames) + "\n"


def with_frames_header(text: str, frames_line: str | None = None, time_line: str | None = None) -> str:
    head, motion = text.split("MOTION\n", 1)
    lines = motion.split("\n")
    if frames_line is not None:
        lines[0] = frames_line
    if time_line is not None:
        lines[1] = time_line
    return head + "MOTION\n" + "\n".join(lines)


def deep_bvh(levels: int) -> str:
    """A chain of `levels` joints, each inside the last, with one frame."""
    parts = ["HIERARCHY\nROOT root\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"]
    for k in range(levels):
        parts.append(f"JOINT j{k}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n")
    parts.append("End Site\n{\nOFFSET 0 1 0\n}\n")
    parts.append("}\n" * (levels + 1))
    channels = 6 + 3 * levels
    parts.append("MOTION\nFrames: 1\nFrame Time: 0.033333\n" + " ".join(["0"] * channels) + "\n")
    return "".join(parts)


def wide_bvh(joints: int) -> str:
    """A root with `joints` children, with one frame."""
    parts = ["HIERARCHY\nROOT root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"]
    for k in range(joints):
        parts.append(f"JOINT j{k}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{{\nOFFSET 0 1 0\n}}\n}}\n")
    parts.append("}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n" + " ".join(["0"] * (6 + 3 * joints)) + "\n")
    return "".join(parts)


def bvh_cases(rng: random.Random) -> Corpus:
    c = Corpus("bvh", "bvh")
    base = base_bvh()
    motion_at = base.index("MOTION")
    first_frame_at = len(bvh_frame_lines(base)[0])
    last_space = base.rstrip().rindex(" ")

    c.add("valid", base, "ok", "the base file itself (the sample cut to 30 frames)")
    c.add("empty", b"", "error", "empty file")
    c.add("whitespace_only", " \n\t\n   \n" * 100, "error", "only whitespace")

    # Truncations: at keywords, then at fractions of the file (never mid-number).
    for name, marker in [("hierarchy_word", "HIERARCHY\n"), ("root_name", "ROOT pel"), ("first_offset", "OFFSET 0 95"),
                         ("first_channels", "CHANNELS 6 Xposition"), ("before_motion", "MOTION"),
                         ("after_motion", "MOTION\n"), ("frames_line", "Frames:"), ("frame_time", "Frame Time:")]:
        end = base.index(marker) + len(marker)
        if marker.endswith("MOTION"):
            end = base.index(marker)
        c.add(f"truncated_{name}", base[:end], "error", f"truncated just after {marker!r}")
    for fraction in [0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99]:
        c.add(f"truncated_at_{int(fraction * 100):02d}pct", cut_before_whitespace(base, fraction, last_space + 1),
              "error", f"truncated at {fraction:.0%} of the file (at a token boundary)")
    c.add("truncated_first_frame", cut_before_whitespace(base, first_frame_at / len(base) + 0.0005, last_space + 1), "error",
          "truncated inside the first frame line")
    c.add("truncated_last_frame", base[:last_space], "error", "the last frame lacks its last value")
    c.add("missing_last_frame", base[:base.rstrip().rindex("\n") + 1], "error", "one frame fewer than Frames: says")

    # Wild numbers in channel values (frame 3; value 0 is Xposition of the root, 4 a rotation).
    for name, value, expect in [("1e300", "1e300", "error"), ("1e20", "1e20", "error"), ("1e38", "3.4e38", "error"),
                                ("nan", "NaN", "error"), ("inf", "inf", "error"), ("neg_inf", "-inf", "error"),
                                ("huge_integer", "1" + "0" * 40, "error"), ("neg_zero", "-0", "ok"),
                                ("1e-300", "1e-300", "ok_or_error"), ("hex", "0x10", "error"), ("word", "abc", "error")]:
        c.add(f"position_{name}", with_frame_value(base, 3, 0, value), expect, f"root Xposition of frame 3 is {value[:20]}")
    for name, value in [("1e20", "1e20"), ("nan", "nan"), ("1e300", "1e300")]:
        c.add(f"rotation_{name}", with_frame_value(base, 3, 4, value), "error", f"a rotation channel of frame 3 is {value}")
    for name, value in [("1e20", "1e20"), ("1e300", "1e300"), ("nan", "NaN")]:
        c.add(f"offset_{name}", replace_once(base, "OFFSET 0 10 0", f"OFFSET 0 {value} 0"), "error", f"a joint OFFSET of {value}")

    # The MOTION header.
    for name, line, expect in [("frames_huge", "Frames: 99999999999999", "error"), ("frames_u64_overflow", "Frames: 18446744073709551617", "error"),
                               ("frames_negative", "Frames: -1", "error"), ("frames_float", "Frames: 30.5", "error"),
                               ("frames_missing_number", "Frames:", "error"), ("frames_zero", "Frames: 0", "error")]:
        c.add(name, with_frames_header(base, frames_line=line), expect, f"the frame count line is {line!r} (30 frames follow)")
    for name, line, expect in [("frame_time_zero", "Frame Time: 0", "error"), ("frame_time_negative", "Frame Time: -0.033333", "error"),
                               ("frame_time_1e-300", "Frame Time: 1e-300", "error"), ("frame_time_1e300", "Frame Time: 1e300", "error"),
                               ("frame_time_nan", "Frame Time: NaN", "error"), ("frame_time_inf", "Frame Time: inf", "error")]:
        c.add(name, with_frames_header(base, time_line=line), expect, f"the frame time line is {line!r}")

    # Structure.
    hierarchy = base[:motion_at]
    second_root = hierarchy.replace("HIERARCHY\n", "", 1).replace("ROOT pelvis", "ROOT pelvis2", 1)
    c.add("two_roots", hierarchy + second_root + base[motion_at:], "error", "two ROOT blocks (the hierarchy twice), frames for one")
    renamed = "".join(line.replace("JOINT ", "JOINT b_", 1) + "\n" for line in second_root.splitlines())
    head, frames = bvh_frame_lines(base)
    c.add("two_roots_consistent", hierarchy + renamed + head[motion_at:] + "".join(f"{f} {f}\n" for f in frames), "error",
          "two ROOT blocks with distinct joint names and frames carrying both")
    c.add("missing_close_brace", hierarchy[:hierarchy.rindex("}")] + base[motion_at:], "error", "one '}' missing")
    c.add("extra_close_brace", hierarchy + "}\n" + base[motion_at:], "error", "one '}' too many")
    c.add("missing_hierarchy_word", base.replace("HIERARCHY\n", "", 1), "error", "no HIERARCHY line")
    c.add("missing_motion_word", base.replace("MOTION\n", "", 1), "error", "no MOTION line")
    c.add("hierarchy_twice", "HIERARCHY\n" + base, "error", "HIERARCHY twice")
    c.add("duplicate_joint_name", base.replace("JOINT chest", "JOINT spine", 1), "error", "two joints named spine")
    c.add("channels_huge", replace_once(base, "CHANNELS 3 Zrotation", "CHANNELS 4000000000 Zrotation"), "error", "CHANNELS 4000000000")
    c.add("channels_negative", replace_once(base, "CHANNELS 3 Zrotation", "CHANNELS -3 Zrotation"), "error", "CHANNELS -3")
    c.add("channels_count_mismatch", replace_once(base, "CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation"),
          "error", "CHANNELS 3 naming two channels")
    c.add("channels_unknown_name", replace_once(base, "CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"), "error", "an unknown channel name")
    c.add("channels_repeated", replace_once(base, "CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Zrotation Zrotation"),
          "error", "the same channel three times")
    c.add("deep_nesting_10000", deep_bvh(DEEP_LEVELS), "ok_or_error", f"a chain of {DEEP_LEVELS} nested joints")
    c.add("braces_only_100000", "HIERARCHY\nROOT a\n" + "{\n" * 100_000, "error", "100,000 '{' and nothing else")
    c.add("wide_20000_joints", wide_bvh(20_000), "ok_or_error", "a root with 20,000 child joints")
    head, frames = bvh_frame_lines(base)
    c.add("frame_extra_values", head + "\n".join([frames[0] + " 0" * (LONG_LINE_BYTES // 2)] + frames[1:]) + "\n", "error",
          "a 2 MB frame line with a million values too many")
    c.add("frame_missing_value", head + "\n".join([frames[0].rsplit(" ", 1)[0]] + frames[1:]) + "\n", "error", "a frame one value short")
    c.add("extra_frame", base + frames[0] + "\n", "error", "one frame more than Frames: says")
    c.add("long_joint_name", replace_once(base, "JOINT spine", "JOINT " + "s" * LONG_LINE_BYTES), "error", "a 2 MB joint name")

    # Bytes: NUL, garbage, escapes, encodings, line endings.
    c.add("nul_in_joint_name", replace_once(base, "JOINT spine", "JOINT sp\x00ine"), "ok_or_error", "a NUL byte in a joint name")
    c.add("nul_in_frame", with_frame_value(base, 2, 5, "1\x002"), "error", "a NUL byte inside a channel value")
    c.add("nul_bytes_only", b"\x00" * 65536, "error", "64 KiB of NUL bytes")
    c.add("binary_garbage", rng.randbytes(65536), "error", "64 KiB of random bytes")
    garbage = rng.randbytes(512)
    c.add("garbage_in_hierarchy", base[:200].encode() + garbage + base[200:].encode(), "error", "512 random bytes inside the hierarchy")
    c.add("garbage_after_frames", base.encode() + garbage, "error", "512 random bytes after the last frame")
    c.add("escapes_in_joint_name", replace_once(base, "JOINT spine", f"JOINT sp{ESCAPES}ine"), "ok_or_error",
          "terminal escape sequences in a joint name")
    c.add("escapes_in_channel_name", replace_once(base, "CHANNELS 3 Zrotation", f"CHANNELS 3 {ESCAPES}"), "error",
          "terminal escape sequences where a channel name belongs")
    c.add("escapes_in_value", with_frame_value(base, 1, 3, ESCAPES), "error", "terminal escape sequences as a channel value")
    c.add("latin1_joint_name", base.encode().replace(b"JOINT spine", b"JOINT sp\xe9ine", 1), "ok_or_error",
          "a joint name in Latin-1 (not UTF-8)")
    add_byte_order_marks(c, base)
    c.add("crlf", base.replace("\n", "\r\n"), "ok", "CRLF line endings")
    c.add("cr_only", base.replace("\n", "\r"), "ok_or_error", "CR-only line endings (classic Mac)", error_mentions=["carriage return", "cr-only", "cr only", "\\r", "line ending"])
    c.add("mixed_endings", "".join(line + ("\r\n" if k % 2 else "\n") for k, line in enumerate(base.split("\n")[:-1])), "ok",
          "LF and CRLF line endings mixed")
    c.add("lowercase_keywords", base.replace("HIERARCHY", "hierarchy").replace("ROOT", "root").replace("OFFSET", "offset"), "ok",
          "keywords in lower case (documented as accepted)")
    c.add("tracker_log_given", SAMPLE_LOG.read_bytes()[:4096], "error", "a tracker log where a BVH belongs")
    return c


# ---------------------------------------------------------------------------------------------
# Tracker logs


def base_log() -> tuple[list[str], list[str]]:
    """The header lines and the data rows of the sample log's first second."""
    lines = SAMPLE_LOG.read_text(encoding="utf-8").splitlines()
    header = lines[:3]
    rows = [line for line in lines[3:] if line and not line.startswith("#") and float(line.split(",")[0]) <= BASE_LOG_SECONDS]
    return header, rows


def log_text(header: list[str], rows: list[str]) -> str:
    return "\n".join(header + rows) + "\n"


def with_field(rows: list[str], index: int, column: int, value: str) -> list[str]:
    """`rows` with one field of one row replaced."""
    out = list(rows)
    fields = out[index].split(",")
    fields[column] = value
    out[index] = ",".join(fields)
    return out


def shifted_times(rows: list[str], start: int, shift_s: float) -> list[str]:
    """`rows` with the time of every row from `start` on moved by `shift_s`."""
    out = list(rows[:start])
    for row in rows[start:]:
        fields = row.split(",")
        fields[0] = f"{float(fields[0]) + shift_s:.6f}"
        out.append(",".join(fields))
    return out


def csv_cases(rng: random.Random) -> Corpus:
    c = Corpus("csv", "csv")
    header, rows = base_log()
    base = log_text(header, rows)
    mid = len(rows) // 2
    row_fault = {"expect_lenient": "ok_or_error", "repair": True}

    c.add("valid", base, "ok", "the base file itself (the sample's first second)")
    c.add("empty", b"", "error", "empty file")
    c.add("whitespace_only", " \n\t\n   \n" * 100, "error", "only whitespace")
    c.add("header_only", log_text(header, []), "error", "the header and no rows")

    # Truncations: inside the header (always fatal), and inside the last row (a malformed row).
    for name, marker in [("format_line", "# tracksuit tracker"), ("units_line", "# units: time=s position"), ("column_header", "time_s,role,px")]:
        c.add(f"truncated_{name}", base[:base.index(marker) + len(marker)], "error", f"truncated after {marker!r}")
    body_at = len("\n".join(header)) + 1
    for fraction in [0.1, 0.25, 0.5, 0.75, 0.9, 0.999]:
        at = body_at + int((len(base) - body_at) * fraction)
        cut = base.index(",", at)
        c.add(f"truncated_row_at_{fraction * 100:04.1f}pct", base[:cut], "error",
              f"truncated at {fraction:.1%} of the rows, before a comma (the last row lacks columns)", **row_fault)

    # Wild numbers in one row (row `mid`; column 2 is px, 8 is qw).
    for name, value, expect in [("1e300", "1e300", "error"), ("1e30", "1e30", "error"), ("1e20", "1e20", "error"),
                                ("nan", "NaN", "error"), ("inf", "inf", "error"), ("neg_inf", "-inf", "error"),
                                ("huge_integer", "9" * 40, "error"), ("neg_zero", "-0", "ok"), ("1e-300", "1e-300", "ok_or_error"),
                                ("empty_field", "", "error"), ("hex", "0x10", "error")]:
        extra = row_fault if expect == "error" else {}
        c.add(f"position_{name}", log_text(header, with_field(rows, mid, 2, value)), expect, f"px of one row is {value[:20]!r}", **extra)
    c.add("quaternion_1e300", log_text(header, with_field(rows, mid, 8, "1e300")), "error", "qw of one row is 1e300", **row_fault)
    c.add("quaternion_1e20", log_text(header, [",".join(r.split(",")[:5] + ["1e20"] * 4) if k == mid else r for k, r in enumerate(rows)]),
          "error", "one row's quaternion is (1e20, 1e20, 1e20, 1e20): its norm overflows f32", **row_fault)
    c.add("quaternion_zero", log_text(header, [",".join(r.split(",")[:5] + ["0"] * 4) if k == mid else r for k, r in enumerate(rows)]),
          "error", "one row's quaternion is zero", **row_fault)

    # Timestamps.
    for name, value in [("1e300", "1e300"), ("1e12", "1e12"), ("plus_1e6", None), ("nan", "nan"), ("inf", "inf"), ("neg_1e300", "-1e300")]:
        if value is None:
            value = f"{float(rows[mid].split(',')[0]) + 1e6:.6f}"
        c.add(f"time_single_row_{name}", log_text(header, with_field(rows, mid, 0, value)), "error",
              f"one row's time is {value}", **row_fault)
    c.add("time_jump_1e6_s", log_text(header, shifted_times(rows, mid, 1e6)), "error",
          "the second half of the rows 1e6 s later", expect_lenient="ok_or_error", repair=True)
    c.add("time_jump_1e12_s", log_text(header, shifted_times(rows, mid, 1e12)), "error",
          "the second half of the rows 1e12 s later", expect_lenient="ok_or_error", repair=True)
    c.add("time_gap_1_hour", log_text(header, shifted_times(rows, mid, 3600.0)), "error",
          "a one-hour gap in the middle", expect_lenient="ok_or_error", repair=True)
    c.add("time_backwards_one_row", log_text(header, with_field(rows, mid, 0, "0.000000")), "ok_or_error",
          "one row's time goes back to 0 (dropped as out of order)", repair=True)
    c.add("time_backwards_all", log_text(header, list(reversed(rows))), "ok_or_error", "every row in reverse time order", repair=True)
    c.add("time_all_equal", log_text(header, [",".join(["0.000000"] + r.split(",")[1:]) for r in rows]), "ok_or_error",
          "every row at time 0")
    c.add("time_unix_epoch", log_text(header, shifted_times(rows, 0, 1767225600.0)), "ok",
          "times counted from the Unix epoch (valid: any epoch)")

    # Headers.
    c.add("missing_format_line", log_text(header[1:], rows), "error", "no format line")
    c.add("format_line_v2", log_text(["# tracksuit tracker log v2"] + header[1:], rows), "error", "format version 2")
    c.add("missing_units_line", log_text([header[0], header[2]], rows), "error", "no units line")
    c.add("duplicate_units_line", log_text([header[0], header[1], header[1], header[2]], rows), "error", "the units line twice")
    c.add("units_feet", log_text([header[0], header[1].replace("position=m", "position=ft"), header[2]], rows), "error", "position unit ft")
    c.add("units_unknown_key", log_text([header[0], header[1] + " colour=blue", header[2]], rows), "error", "an unknown units key")
    c.add("units_cm", log_text([header[0], header[1].replace("position=m", "position=cm"), header[2]],
                               [",".join(f[:2] + [f"{float(x) * 100:.4f}" for x in f[2:5]] + f[5:]) for f in (r.split(",") for r in rows)]),
          "ok", "positions in centimetres (valid)")
    c.add("missing_column_header", log_text(header[:2], rows), "error", "no column header")
    c.add("column_header_reordered", log_text(header[:2] + ["role,time_s,px,py,pz,qx,qy,qz,qw"], rows), "error", "columns reordered")
    c.add("column_header_twice", log_text(header, rows[:mid] + [header[2]] + rows[mid:]), "error", "the column header again mid-file",
          **row_fault)
    c.add("header_repeated", log_text(header, rows[:mid] + header + rows[mid:]), "error", "the whole header again mid-file",
          **row_fault)

    # Rows.
    c.add("role_escapes", log_text(header, with_field(rows, mid, 1, ESCAPES)), "error", "a role of terminal escape sequences", **row_fault)
    c.add("role_upper_case", log_text(header, with_field(rows, mid, 1, "HEAD")), "error", "role HEAD", **row_fault)
    c.add("role_nul", log_text(header, with_field(rows, mid, 1, "he\x00ad")), "error", "a NUL byte in a role", **row_fault)
    c.add("extra_column", log_text(header, rows[:mid] + [rows[mid] + ",1.0"] + rows[mid + 1:]), "error", "one row with 10 columns",
          **row_fault)
    c.add("missing_column", log_text(header, rows[:mid] + [rows[mid].rsplit(",", 1)[0]] + rows[mid + 1:]), "error",
          "one row with 8 columns", **row_fault)
    c.add("only_commas", log_text(header, rows[:mid] + [",,,,,,,,"] + rows[mid + 1:]), "error", "one row of empty fields", **row_fault)
    c.add("long_line_commas", log_text(header, rows[:mid] + ["," * LONG_LINE_BYTES] + rows[mid:]), "error", "a 2 MB line of commas",
          **row_fault)
    c.add("long_line_digits", log_text(header, rows[:mid] + ["1" * LONG_LINE_BYTES + ",head,0,0,0,0,0,0,1"] + rows[mid:]), "error",
          "a row whose time is 2 million digits", **row_fault)
    c.add("long_header_line", log_text([header[0], "# " + "x" * LONG_LINE_BYTES] + header[1:], rows), "ok_or_error",
          "a 2 MB comment line in the header")
    c.add("nul_in_row", log_text(header, rows[:mid] + [rows[mid].replace(",", ",\x00", 1)] + rows[mid + 1:]), "error",
          "a NUL byte inside a row", **row_fault)
    c.add("nul_in_header", log_text([header[0].replace("tracker", "trac\x00ker")] + header[1:], rows), "error", "a NUL byte in the format line")
    c.add("nul_bytes_only", b"\x00" * 65536, "error", "64 KiB of NUL bytes")
    c.add("binary_garbage", rng.randbytes(65536), "error", "64 KiB of random bytes")
    garbage = bytes(b if b not in (10, 13) else 0x21 for b in rng.randbytes(512))
    c.add("garbage_line", log_text(header, rows[:mid]).encode() + garbage + b"\n" + log_text([], rows[mid:]).encode(), "error",
          "a line of 512 random bytes (not UTF-8) among the rows", **row_fault)
    c.add("escapes_in_comment", log_text(header, rows[:mid] + [f"# {ESCAPES}"] + rows[mid:]), "ok",
          "terminal escapes in a comment (ignored)")
    c.add("quoted_fields", log_text(header, rows[:mid] + ['"' + rows[mid].replace(",", '","') + '"'] + rows[mid + 1:]), "error",
          "one row with every field quoted", **row_fault)
    c.add("tab_separated", log_text(header, [r.replace(",", "\t") for r in rows]), "error", "tab-separated rows",
          expect_lenient="error")
    c.add("only_head_role", log_text(header, [r for r in rows if r.split(",")[1] == "head"]), "ok_or_error",
          "only the head tracker (a role may be missing)")
    c.add("spaces_around_fields", log_text(header, [" , ".join(r.split(",")) for r in rows]), "ok", "spaces around fields (allowed)")
    c.add("many_comments", log_text(header, [r for row in rows for r in (row, "# comment")]), "ok", "a comment after every row")
    c.add("bvh_given", SAMPLE_BVH.read_bytes()[:4096], "error", "a BVH where a tracker log belongs")

    # Encodings and line endings.
    add_byte_order_marks(c, base)
    c.add("crlf", base.replace("\n", "\r\n"), "ok", "CRLF line endings (documented as accepted)")
    c.add("cr_only", base.replace("\n", "\r"), "ok_or_error", "CR-only line endings (classic Mac)", error_mentions=["carriage return", "cr-only", "cr only", "\\r", "line ending"])
    c.add("no_final_newline", base.rstrip("\n"), "ok", "no newline after the last row")
    return c


# ---------------------------------------------------------------------------------------------
# Calibration JSON


def base_calibration() -> dict:
    """A valid calibration as `Calibration::save` writes it (docs/engine.md)."""
    offsets = {}
    for k, role in enumerate(ROLES):
        offsets[role] = {"pos_local_m": [0.01 * k, -0.02, 0.03], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0]}
    return {"format": "tracksuit calibration", "version": 1, "scale": 1.05, "offsets": offsets}


def dump(value) -> str:
    return json.dumps(value, indent=2) + "\n"


def mutated(change, compact: bool = False) -> str:
    """The base calibration changed by `change`; `compact` drops the indentation (huge arrays)."""
    value = base_calibration()
    change(value)
    return json.dumps(value, separators=(",", ":")) + "\n" if compact else dump(value)


def calibration_cases(rng: random.Random) -> Corpus:
    c = Corpus("calibration", "json")
    base = dump(base_calibration())

    def set_scale(v):
        return lambda d: d.__setitem__("scale", v)

    def set_pos(v, role="left_wrist"):
        return lambda d: d["offsets"][role].__setitem__("pos_local_m", v)

    def set_rot(v, role="left_wrist"):
        return lambda d: d["offsets"][role].__setitem__("rot_local_xyzw", v)

    c.add("valid", base, "ok", "the base file itself")
    c.add("empty", b"", "error", "empty file")
    c.add("whitespace_only", " \n\t\n" * 100, "error", "only whitespace")
    last_brace = base.rindex("}")
    for fraction in [0.01, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99]:
        c.add(f"truncated_at_{int(fraction * 100):02d}pct", base[:int(last_brace * fraction)], "error", f"truncated at {fraction:.0%}")
    c.add("truncated_last_brace", base[:last_brace], "error", "the final '}' missing")

    # Wild and wrong-typed scales (raw text where JSON cannot say it).
    for name, text in [("1e300", "1e300"), ("1e400", "1e400"), ("nan", "NaN"), ("infinity", "Infinity"), ("neg_zero", "-0"),
                       ("zero", "0"), ("negative", "-1.05"), ("1e-300", "1e-300"), ("huge_integer", "9" * 40), ("string", '"1.05"'),
                       ("bool", "true"), ("null", "null"), ("array", "[1.05]"), ("plus_sign", "+1.05"), ("hex", "0x1")]:
        c.add(f"scale_{name}", base.replace('"scale": 1.05', f'"scale": {text}', 1), "error", f"scale is {text[:20]}")
    c.add("scale_missing", mutated(lambda d: d.pop("scale")), "error", "no scale")

    # Offsets.
    for name, pos in [("1e20", [1e20, 0, 0]), ("1e300", [1e300, 0, 0]), ("1e38", [3.4e38, 0, 0])]:
        c.add(f"offset_{name}", mutated(set_pos(pos)), "error", f"an offset of {pos[0]:g} m (beyond f32 or any body)")
    c.add("offset_neg_zero", base.replace('"pos_local_m": [\n        0.0,', '"pos_local_m": [\n        -0.0,', 1), "ok",
          "an offset component of -0.0")
    c.add("offset_1e-300", mutated(set_pos([1e-300, 0, 0])), "ok_or_error", "an offset component of 1e-300")
    c.add("offset_two_values", mutated(set_pos([0.0, 0.0])), "error", "an offset with two components")
    c.add("offset_strings", mutated(set_pos(["0", "0", "0"])), "error", "an offset of strings")
    c.add("offset_object", mutated(set_pos({"x": 0, "y": 0, "z": 0})), "error", "an offset as an object")
    c.add("offset_huge_array", mutated(set_pos([0] * 400_000), compact=True), "error", "an offset of 400,000 components")
    c.add("rotation_zero", mutated(set_rot([0, 0, 0, 0])), "error", "a zero rotation")
    c.add("rotation_1e300", mutated(set_rot([1e300, 0, 0, 1])), "error", "a rotation component of 1e300 (inf as f32)")
    c.add("rotation_1e20", mutated(set_rot([1e20, 1e20, 1e20, 1e20])), "error", "a rotation of 1e20s (its norm overflows f32)")
    c.add("rotation_five_values", mutated(set_rot([0, 0, 0, 1, 0])), "error", "a rotation with five components")
    c.add("role_missing", mutated(lambda d: d["offsets"].pop("right_ankle")), "error", "no right_ankle offset")
    c.add("role_null", mutated(lambda d: d["offsets"].__setitem__("head", None)), "error", "the head offset is null")
    c.add("offsets_array", mutated(lambda d: d.__setitem__("offsets", list(d["offsets"].values()))), "error", "offsets as an array")
    c.add("offsets_string", mutated(lambda d: d.__setitem__("offsets", "none")), "error", "offsets as a string")
    c.add("role_extra", mutated(lambda d: d["offsets"].__setitem__("tail", d["offsets"]["head"])), "ok_or_error", "an unknown role")
    c.add("role_escapes", mutated(lambda d: d["offsets"].__setitem__(ESCAPES, d["offsets"]["head"])), "ok_or_error",
          "an unknown role named with terminal escapes (as JSON \\u escapes)")
    c.add("role_escapes_instead", mutated(lambda d: d["offsets"].__setitem__(ESCAPES, d["offsets"].pop("head"))), "error",
          "the head offset under a name of terminal escapes")

    # Version and format.
    for name, text in [("4", "4"), ("string", '"1"'), ("float", "1.0"), ("negative", "-1"), ("u64_overflow", "18446744073709551617")]:
        expect = "ok_or_error" if name == "float" else "error"
        c.add(f"version_{name}", base.replace('"version": 1', f'"version": {text}', 1), expect, f"version is {text}")
    c.add("version_missing", mutated(lambda d: d.pop("version")), "error", "no version")

    # Version 2: named segment lengths (metres) instead of the scale.
    segments = {"pelvis_to_hip_m": 0.09, "thigh_m": 0.42, "shin_m": 0.40, "ankle_height_m": 0.07,
                "pelvis_to_neck_m": 0.51, "neck_to_head_m": 0.10, "shoulder_m": 0.17, "upper_arm_m": 0.28,
                "lower_arm_m": 0.25}

    def v2(change=None):
        def edit(d):
            d["version"] = 2
            d.pop("scale")
            d["segments_m"] = dict(segments)
            if change:
                change(d)
        return mutated(edit)

    c.add("v2_segments", v2(), "ok", "version 2 with every segment length")
    c.add("v2_scale_only", mutated(lambda d: d.__setitem__("version", 2)), "ok", "version 2 with a uniform scale")
    c.add("v2_neither", v2(lambda d: d.pop("segments_m")), "ok", "version 2, the base skeleton as it is")
    c.add("v2_scale_and_segments", v2(lambda d: d.__setitem__("scale", 1.0)), "error", "both a scale and segment lengths")
    c.add("v1_segments", v2(lambda d: d.update(version=1, scale=1.0)), "error", "segment lengths in a version 1 file")
    c.add("v2_thigh_huge", v2(lambda d: d["segments_m"].__setitem__("thigh_m", 4.2)), "error", "a 4.2 m thigh")
    c.add("v2_shin_negative", v2(lambda d: d["segments_m"].__setitem__("shin_m", -0.4)), "error", "a negative shin")
    c.add("v2_segment_missing", v2(lambda d: d["segments_m"].pop("lower_arm_m")), "error", "no lower arm")
    c.add("v2_segment_unknown", v2(lambda d: d["segments_m"].__setitem__("tail_m", 0.3)), "error", "an unknown segment")
    c.add("v2_segments_array", v2(lambda d: d.__setitem__("segments_m", list(segments.values()))), "error",
          "segment lengths as an array")
    c.add("v2_segment_string", v2(lambda d: d["segments_m"].__setitem__("thigh_m", "0.42")), "error", "a length as a string")
    # Version 3: the trunk shape (bones per metre of height) beside the segment lengths.
    trunk = {"left_upper_leg": [0.05, -0.03, 0.0], "right_upper_leg": [-0.05, -0.03, 0.0],
             "left_shoulder": [0.033, 0.07, 0.0], "right_shoulder": [-0.033, 0.07, 0.0],
             "left_upper_arm": [0.068, 0.0, 0.0], "right_upper_arm": [-0.068, 0.0, 0.0],
             "spine": [0.0, 0.06, 0.0], "chest": [0.0, 0.133, 0.0], "neck": [0.0, 0.088, 0.0],
             "head": [0.0, 0.047, 0.005]}

    def v3(change=None):
        def edit(d):
            d["version"] = 3
            d["trunk_bones_per_m_height"] = {k: list(v) for k, v in trunk.items()}
            if change:
                change(d)
        return v2(edit)

    c.add("v3_trunk", v3(), "ok", "version 3 with a trunk shape")
    c.add("v2_trunk", v3(lambda d: d.__setitem__("version", 2)), "error", "a trunk shape in a version 2 file")
    c.add("v3_trunk_bone_missing", v3(lambda d: d["trunk_bones_per_m_height"].pop("spine")), "error", "no spine bone")
    c.add("v3_trunk_bone_unknown", v3(lambda d: d["trunk_bones_per_m_height"].__setitem__(ESCAPES, [0.0, 0.1, 0.0])), "error",
          "a trunk bone named with terminal escapes")
    c.add("v3_trunk_bone_huge", v3(lambda d: d["trunk_bones_per_m_height"].__setitem__("neck", [0.0, 1e39, 0.0])), "error",
          "a trunk bone beyond the f32 range")
    c.add("v3_trunk_bone_short", v3(lambda d: d["trunk_bones_per_m_height"].__setitem__("neck", [0.0, 0.1])), "error",
          "a trunk bone of two numbers")
    c.add("v3_trunk_array", v3(lambda d: d.__setitem__("trunk_bones_per_m_height", list(trunk.values()))), "error",
          "trunk bones as an array")
    c.add("format_wrong", mutated(lambda d: d.__setitem__("format", "something else")), "error", "format is not 'tracksuit calibration'")
    c.add("format_escapes", mutated(lambda d: d.__setitem__("format", ESCAPES)), "error", "format is terminal escapes")
    c.add("format_missing", mutated(lambda d: d.pop("format")), "ok_or_error", "no format field")

    # JSON structure.
    c.add("duplicate_key_scale", base.replace('"scale": 1.05,', '"scale": 1.05,\n  "scale": 5.0,', 1), "ok_or_error", "scale twice")
    c.add("duplicate_key_offsets", base.replace('"version": 1,', '"version": 1,\n  "offsets": {},', 1), "ok_or_error",
          "offsets twice (an empty one first)")
    c.add("unknown_field", mutated(lambda d: d.__setitem__("comment", "made by hand")), "ok_or_error", "an unknown top-level field")
    c.add("unknown_field_deep_10000", base.replace("{", '{"deep": ' + "[" * DEEP_LEVELS + "]" * DEEP_LEVELS + ",", 1), "ok_or_error",
          f"an unknown field nested {DEEP_LEVELS} arrays deep")
    c.add("deep_nesting_10000", "[" * DEEP_LEVELS + "]" * DEEP_LEVELS, "error", f"{DEEP_LEVELS} nested arrays and nothing else")
    c.add("deep_objects_10000", '{"a":' * DEEP_LEVELS + "1" + "}" * DEEP_LEVELS, "error", f"{DEEP_LEVELS} nested objects")
    c.add("unknown_field_huge_array", mutated(lambda d: d.__setitem__("samples", [0] * 1_000_000), compact=True), "ok_or_error",
          "an unknown field holding an array of a million numbers")
    c.add("unknown_field_long_string", mutated(lambda d: d.__setitem__("note", "x" * LONG_LINE_BYTES)), "ok_or_error",
          "an unknown field holding a 2 MB string")
    c.add("long_role_name", mutated(lambda d: d["offsets"].__setitem__("r" * LONG_LINE_BYTES, d["offsets"]["head"])), "ok_or_error",
          "a role name of 2 MB")
    c.add("top_level_array", dump([base_calibration()]), "error", "the calibration inside an array")
    c.add("top_level_null", "null\n", "error", "null")
    c.add("top_level_number", "1.05\n", "error", "a number")
    c.add("trailing_garbage", base + "}}}garbage", "error", "text after the closing brace")
    c.add("trailing_comma", base.replace('"scale": 1.05,', '"scale": 1.05,,', 1), "error", "a doubled comma")
    c.add("comment", "// calibration\n" + base, "error", "a // comment")
    c.add("single_quotes", base.replace('"', "'"), "error", "single-quoted strings")
    c.add("escaped_nul_in_key", base.replace('"scale"', '"sc\\u0000ale"', 1), "error", "a \\u0000 inside the scale key")
    c.add("raw_nul", base.replace('"scale"', '"sc\x00ale"', 1), "error", "a raw NUL byte inside a key")
    c.add("raw_escapes_in_string", base.replace("tracksuit calibration", ESCAPES, 1), "error",
          "raw terminal escapes inside a string (control characters are not JSON)")
    c.add("lone_surrogate", base.replace('"version"', '"\\ud800version"', 1), "error", "a lone UTF-16 surrogate escape in a key")
    c.add("invalid_utf8", base.encode().replace(b"tracksuit calibration", b"tracksuit \xff\xfe calibration", 1), "error",
          "bytes that are not UTF-8 inside a string")
    c.add("nul_bytes_only", b"\x00" * 65536, "error", "64 KiB of NUL bytes")
    c.add("binary_garbage", rng.randbytes(65536), "error", "64 KiB of random bytes")
    add_byte_order_marks(c, base)
    c.add("crlf", base.replace("\n", "\r\n"), "ok", "CRLF line endings")
    c.add("cr_only", base.replace("\n", "\r"), "ok", "CR-only line endings (CR is JSON whitespace)")
    c.add("minified", json.dumps(base_calibration(), separators=(",", ":")), "ok", "no whitespace at all")
    c.add("tracker_log_given", SAMPLE_LOG.read_bytes()[:4096], "error", "a tracker log where a calibration belongs")
    return c


# The cargo-fuzz target seeded by each format, and the largest corpus file worth a seed.
FUZZ_TARGETS = {"bvh": "bvh_parse", "csv": "tracker_log_read", "calibration": "calibration_load"}
MAX_SEED_BYTES = 4096


def small_bases() -> dict[str, bytes]:
    """Valid files small enough to fuzz fast: a 2-frame BVH, a 12-row log."""
    head, frames = bvh_frame_lines(base_bvh())
    bvh = with_frames_header(head + "\n".join(frames[:2]) + "\n", frames_line="Frames: 2")
    header, rows = base_log()
    return {"bvh": bvh.encode(), "csv": log_text(header, rows[:12]).encode(), "calibration": dump(base_calibration()).encode()}


def write_fuzz_seeds(out: Path, corpora: list[Corpus]) -> int:
    """Writes `seed-*` files into OUT/TARGET/: the small bases and every corpus file up to
    MAX_SEED_BYTES; returns how many."""
    count = 0
    for fmt, data in small_bases().items():
        folder = out / FUZZ_TARGETS[fmt]
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "seed-small-valid").write_bytes(data)
        count += 1
    for corpus in corpora:
        folder = out / FUZZ_TARGETS[corpus.fmt]
        for case in corpus.cases:
            if len(case.data) <= MAX_SEED_BYTES:
                (folder / f"seed-{Path(case.file).stem}").write_bytes(case.data)
                count += 1
    return count


def main() -> int:
    args = sys.argv[1:]
    seeds = args[:1] == ["--fuzz-seeds"]
    if seeds:
        args = args[1:]
    if len(args) != 1:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    out = Path(args[0])
    rng = random.Random(12)
    corpora = [bvh_cases(rng), csv_cases(rng), calibration_cases(rng)]
    if seeds:
        print(f"wrote {write_fuzz_seeds(out, corpora)} seeds to {out}")
        return 0
    entries = []
    for corpus in corpora:
        (out / corpus.fmt).mkdir(parents=True, exist_ok=True)
        for case in corpus.cases:
            (out / case.file).write_bytes(case.data)
            entries.append(case.manifest_entry())
    manifest = {
        "generator": "scripts/hostile_corpus.py",
        "calibration_log": "csv/000_valid.csv",
        "counts": {corpus.fmt: len(corpus.cases) for corpus in corpora},
        "files": entries,
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    total = sum(len(case.data) for corpus in corpora for case in corpus.cases)
    counts = ", ".join(f"{len(corpus.cases)} {corpus.fmt}" for corpus in corpora)
    print(f"wrote {len(entries)} files ({counts}; {total / 1e6:.1f} MB) and manifest.json to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
