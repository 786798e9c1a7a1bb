"""scripts/check-instructions: the comparison passes within the limit and fails above it.

The summaries here have the shape of gungraun 0.20's `--output-format=json` lines (one JSON
record per benchmark, Ir under profiles[].data.total.metrics.Ir.values.new). When
TRACKSUIT_INSTRUCTIONS_SUMMARY names a saved real run (scripts/test-all sets it), that run is
also checked against its own baseline and against a deliberately lowered copy of it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHECKER = ROOT / "scripts" / "check-instructions"
COMMITTED = ROOT / "benches" / "baselines" / "instructions.json"


def record(name: str, ir: int) -> dict:
    function, bench_id = name.split(".")
    return {
        "function_name": function,
        "id": bench_id,
        "group": "stages",
        "kind": "LibraryBenchmark",
        "version": "7",
        "profiles": [{"tool": "Callgrind", "data": {"parts": [], "total": {"metrics": {"Ir": {"values": {"new": ir}}}, "regressions": []}}}],
    }


def summary_write(path: Path, counts: dict[str, int]) -> Path:
    path.write_text("".join(json.dumps(record(n, c)) + "\n" for n, c in counts.items()))
    return path


def baseline_write(path: Path, counts: dict[str, int], limit_pct: float = 10.0) -> Path:
    path.write_text(json.dumps({"limit_pct": limit_pct, "frames_per_benchmark": 10, "stages": counts}))
    return path


def check(summary: Path, baseline: Path, *extra: str) -> subprocess.CompletedProcess:
    command = [sys.executable, str(CHECKER), "--summary", str(summary), "--baseline", str(baseline), *extra]
    return subprocess.run(command, capture_output=True, text=True, check=False)


COUNTS = {"features.walk": 52_500, "body_model.int8": 13_392_437, "frame.int8": 14_527_778}


def test_same_counts_pass(tmp_path):
    out = check(summary_write(tmp_path / "s.jsonl", COUNTS), baseline_write(tmp_path / "b.json", COUNTS))
    assert out.returncode == 0, out.stdout + out.stderr
    assert "passed" in out.stdout


@pytest.mark.parametrize("growth_pct, code", [(9.0, 0), (11.0, 1), (-30.0, 0)])
def test_growth_limit(tmp_path, growth_pct, code):
    now = dict(COUNTS, **{"body_model.int8": round(COUNTS["body_model.int8"] * (1 + growth_pct / 100))})
    out = check(summary_write(tmp_path / "s.jsonl", now), baseline_write(tmp_path / "b.json", COUNTS))
    assert out.returncode == code, out.stdout + out.stderr
    row = next(line for line in out.stdout.splitlines() if line.startswith("body_model.int8"))
    assert ("FAIL" in row) == (code == 1)
    others = [line for line in out.stdout.splitlines() if line.startswith(("features.walk", "frame.int8"))]
    assert others and all("FAIL" not in line for line in others)


def test_missing_and_unknown_stages_fail(tmp_path):
    now = {k: v for k, v in COUNTS.items() if k != "frame.int8"} | {"ik.walk": 153_281}
    out = check(summary_write(tmp_path / "s.jsonl", now), baseline_write(tmp_path / "b.json", COUNTS))
    assert out.returncode == 1
    assert "not measured" in out.stdout and "not in the baseline" in out.stdout


def test_update_writes_a_baseline_that_passes(tmp_path):
    summary = summary_write(tmp_path / "s.jsonl", COUNTS)
    baseline = tmp_path / "new" / "b.json"
    assert check(summary, baseline, "--update").returncode == 0
    written = json.loads(baseline.read_text())
    assert written["stages"] == COUNTS and written["limit_pct"] == 10.0
    assert {"cpu", "valgrind", "gungraun", "onnxruntime"} <= set(written["taken_on"])
    assert check(summary, baseline).returncode == 0


def test_not_a_gungraun_summary_is_an_error(tmp_path):
    bad = tmp_path / "s.jsonl"
    bad.write_text('{"function_name": "x"}\n')
    out = check(bad, baseline_write(tmp_path / "b.json", COUNTS))
    assert out.returncode == 2 and "not a gungraun Callgrind record" in out.stderr


def lowered_copy(baseline: Path, path: Path, factor: float) -> Path:
    data = json.loads(baseline.read_text())
    data["stages"] = {k: round(v * factor) for k, v in data["stages"].items()}
    path.write_text(json.dumps(data))
    return path


def test_committed_baseline_lowered_fails_every_stage(tmp_path):
    stages = json.loads(COMMITTED.read_text())["stages"]
    summary = summary_write(tmp_path / "s.jsonl", stages)
    assert check(summary, COMMITTED).returncode == 0
    out = check(summary, lowered_copy(COMMITTED, tmp_path / "low.json", 0.85))
    assert out.returncode == 1
    rows = [line for line in out.stdout.splitlines() if line.split(" ")[0] in stages]
    assert len(rows) == len(stages) and all("FAIL: grew" in row for row in rows)


@pytest.mark.skipif(not os.environ.get("TRACKSUIT_INSTRUCTIONS_SUMMARY"), reason="no saved real run")
def test_real_run_fails_against_a_lowered_baseline(tmp_path):
    summary = Path(os.environ["TRACKSUIT_INSTRUCTIONS_SUMMARY"])
    assert check(summary, COMMITTED).returncode == 0
    out = check(summary, lowered_copy(COMMITTED, tmp_path / "low.json", 0.85))
    assert out.returncode == 1 and "FAIL: grew" in out.stdout
