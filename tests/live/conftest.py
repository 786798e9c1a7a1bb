"""Fixtures of the live tests: the tracksuit binary (TRACKSUIT_BIN, as scripts/test-all passes
it, else the workspace's debug or release build) and a running `tracksuit serve`."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))


def tracksuit_binary() -> Path:
    named = os.environ.get("TRACKSUIT_BIN")
    candidates = [Path(named)] if named else [
        ROOT / "target" / "debug" / "tracksuit", ROOT / "target" / "release" / "tracksuit"]
    for path in candidates:
        if path.is_file():
            return path
    pytest.skip(f"no tracksuit binary (set TRACKSUIT_BIN or cargo build): tried {candidates}")


class Serve:
    """`tracksuit serve ARGS...` in the background; its stderr collected as it runs."""

    def __init__(self, args):
        self.process = subprocess.Popen(
            [str(tracksuit_binary()), "serve", *map(str, args)], cwd=ROOT,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.stderr_lines = []
        self.ready = threading.Event()
        self.reader = threading.Thread(target=self._read_stderr, daemon=True)
        self.reader.start()
        if not self.ready.wait(60):
            self.process.kill()
            raise AssertionError("tracksuit serve did not start:\n" + "".join(self.stderr_lines))
        self.started = time.monotonic()

    def _read_stderr(self):
        for line in self.process.stderr:
            self.stderr_lines.append(line)
            if line.startswith("serving:"):
                self.ready.set()
        self.ready.set()

    def rss_kib(self) -> int:
        for line in Path(f"/proc/{self.process.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
        return 0

    def stop(self) -> str:
        """Ctrl-C, then its stdout (the --stats JSON)."""
        self.process.send_signal(signal.SIGINT)
        out, _ = self.process.communicate(timeout=60)
        self.reader.join(5)
        assert self.process.returncode == 0, "".join(self.stderr_lines)
        return out


@pytest.fixture
def serve():
    started = []

    def start(*args):
        s = Serve(args)
        started.append(s)
        return s

    yield start
    for s in started:
        if s.process.poll() is None:
            s.process.kill()
            s.process.wait()
