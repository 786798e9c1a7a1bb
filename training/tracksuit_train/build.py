"""Build a config's dataset with the ``tracksuit dataset`` command (docs/dataset.md).

    python -m tracksuit_train.build --config configs/body_noisy.toml [--out DIR]

The binary is ``$TRACKSUIT_BIN``, else ``target/release/tracksuit`` of the repository (or of
``$CARGO_TARGET_DIR``), brought up to date with ``cargo build --release -p tracksuit-cli`` first
(seconds when nothing changed) so a binary older than the sources is never used; without cargo,
the binary found there as it is.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

from tqdm import tqdm

from .config import REPO_DIR, load_config


class BinaryUnavailable(RuntimeError):
    """Neither ``$TRACKSUIT_BIN`` nor a built binary exists, and cargo is not installed."""


def tracksuit_binary(build: bool = True) -> Path:
    """Path of the tracksuit CLI: ``$TRACKSUIT_BIN``, else the release binary, built or brought up
    to date with cargo when ``build`` and cargo is installed."""
    env = os.environ.get("TRACKSUIT_BIN")
    if env:
        binary = Path(env).absolute()  # a relative path is taken from the current folder
        if not binary.is_file():
            raise BinaryUnavailable(f"TRACKSUIT_BIN={env} does not exist (looked for {binary})")
        return binary
    # cargo runs in REPO_DIR below, and resolves a relative CARGO_TARGET_DIR from there
    target = REPO_DIR / os.environ.get("CARGO_TARGET_DIR", "target")
    default = target / "release" / "tracksuit"
    cargo = shutil.which("cargo")
    if not build or cargo is None:
        if default.is_file():
            return default
        raise BinaryUnavailable(f"no tracksuit binary at {default}, TRACKSUIT_BIN unset, and cargo is not available")
    print(f"cargo build --release -p tracksuit-cli ({default}; minutes the first time)", file=sys.stderr)
    subprocess.run([cargo, "build", "--release", "-p", "tracksuit-cli"], cwd=REPO_DIR, check=True)
    if not default.is_file():
        raise BinaryUnavailable(f"cargo build finished but {default} is missing")
    return default


def dataset_command(cfg: dict, out: str | Path, binary: str | Path) -> list[str]:
    d = cfg["data"]
    if not d["body"] and not d["hands"]:
        raise ValueError(f"config {cfg['name']}: data.body and data.hands are both empty")
    cmd = [str(binary), "dataset"]
    for folder in d["body"]:
        cmd += ["--body", folder]
    for folder in d["hands"]:
        cmd += ["--hands", folder]
    cmd += ["-o", str(out), "--fps", str(d["fps"]), "--stride", str(d["stride"]), "--copies", str(d["copies"])]
    cmd += ["--noise-mm", str(d["noise_mm"]), "--noise-deg", str(d["noise_deg"])]
    cmd += ["--offset-mm", str(d["offset_mm"]), "--offset-deg", str(d["offset_deg"]), "--seed", str(d["seed"])]
    if d.get("exact_copy", False):
        cmd += ["--exact-copy"]
    if d["height_sigma"] > 0 or d["limb_sigma"] > 0:
        cmd += ["--height-sigma", str(d["height_sigma"]), "--limb-sigma", str(d["limb_sigma"])]
    if d.get("calibrated_body_mm") is not None:
        cmd += ["--calibrated-body-mm", str(d["calibrated_body_mm"])]
    return cmd


def build_dataset(cfg: dict, out: str | Path | None = None, binary: str | Path | None = None) -> Path:
    """Run ``tracksuit dataset`` for the config's data section; returns the output folder."""
    out = Path(out or cfg["data"]["dataset"])
    if not str(out):
        raise ValueError("no output folder: set data.dataset or pass --out")
    binary = binary or tracksuit_binary()
    cmd = dataset_command(cfg, out, binary)
    with tqdm(total=1, desc=f"dataset {out.name}", unit="build") as bar:
        proc = subprocess.run(cmd, capture_output=True, text=True)
        bar.update(1)
    if proc.stderr:
        print(proc.stderr.strip(), file=sys.stderr)
    if proc.returncode not in (0,):
        # 2 = some files skipped (listed in manifest.json); anything else is a failure
        if proc.returncode == 2 and (out / "manifest.json").exists():
            print("warning: some files were skipped, see manifest.json", file=sys.stderr)
        else:
            raise RuntimeError(f"`{' '.join(cmd)}` failed with status {proc.returncode}")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", help="override data.dataset")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    print(build_dataset(cfg, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
