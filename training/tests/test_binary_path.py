"""Where the training scripts find the tracksuit binary: a relative TRACKSUIT_BIN or
CARGO_TARGET_DIR must work from any folder (scripts/test-all once passed a relative path that
broke once the tests ran from training/)."""

import os
from pathlib import Path

import pytest

from tracksuit_train import build


def test_relative_tracksuit_bin_is_taken_from_the_current_folder(tmp_path, monkeypatch):
    binary = tmp_path / "bin" / "tracksuit"
    binary.parent.mkdir()
    binary.write_text("")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TRACKSUIT_BIN", "bin/tracksuit")
    found = build.tracksuit_binary(build=False)
    assert found.is_absolute() and found == binary
    os.chdir("/")  # the path stays good after the folder changes
    assert found.is_file()


def test_missing_tracksuit_bin_says_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TRACKSUIT_BIN", "nope/tracksuit")
    with pytest.raises(build.BinaryUnavailable, match=str(tmp_path / "nope" / "tracksuit")):
        build.tracksuit_binary(build=False)


def test_relative_cargo_target_dir_is_taken_from_the_repository(tmp_path, monkeypatch):
    monkeypatch.delenv("TRACKSUIT_BIN", raising=False)
    monkeypatch.setenv("CARGO_TARGET_DIR", "no-such-target-dir")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(build.BinaryUnavailable, match=str(Path(build.REPO_DIR) / "no-such-target-dir")):
        build.tracksuit_binary(build=False)
