"""The models' input/output fixtures in ``models/fixtures`` (``docs``: models/README.md, "Fixtures
and parity"), written by the export and by the int8 quantisation."""

from __future__ import annotations

from pathlib import Path

import numpy as np

FIXTURE_DIR = Path(__file__).resolve().parents[2] / "models" / "fixtures"


def save_fixtures(name: str, x: np.ndarray, outputs: list[np.ndarray]) -> list[Path]:
    """``<name>_input.npy`` (``x``), ``<name>_output.npy`` (the first output) and, for a model
    with a second output (the body model's root), ``<name>_root_output.npy``; a root fixture left
    by an earlier model with that output is removed. Returns the files written."""
    FIXTURE_DIR.mkdir(parents=True, exist_ok=True)
    paths = [FIXTURE_DIR / f"{name}_input.npy", FIXTURE_DIR / f"{name}_output.npy"]
    np.save(paths[0], x)
    np.save(paths[1], outputs[0])
    root = FIXTURE_DIR / f"{name}_root_output.npy"
    if len(outputs) > 1:
        np.save(root, outputs[1])
        paths.append(root)
    elif root.exists():
        root.unlink()
    return paths
