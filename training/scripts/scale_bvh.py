"""Scale every BVH of a folder uniformly: a shorter or taller performer doing the same motion.

    python scripts/scale_bvh.py SRC_DIR DST_DIR FACTOR

Every OFFSET and every position channel (of any joint: Bandai Namco files have them on all
joints) is multiplied by FACTOR; rotations are kept. Used to build the resized validation and test
sets of models/README.md ("Other bodies"). Write the output outside the repository: it is
derived from the licensed motion data.
"""

from __future__ import annotations

import sys
from pathlib import Path


def scale_bvh(text: str, factor: float) -> str:
    """The BVH ``text`` with its offsets and position channels times ``factor``."""
    out: list[str] = []
    is_position: list[bool] = []
    in_motion = False
    for number, line in enumerate(text.splitlines(), start=1):
        words = line.split()
        if not in_motion and words[:1] == ["OFFSET"]:
            values = [float(v) * factor for v in words[1:]]
            line = line[: line.index("OFFSET")] + "OFFSET " + " ".join(f"{v:.6f}" for v in values)
        elif not in_motion and words[:1] == ["CHANNELS"]:
            is_position.extend(c.endswith("position") for c in words[2:])
        elif words[:2] == ["Frame", "Time:"]:
            in_motion = True
        elif in_motion and words:
            if len(words) != len(is_position):
                raise ValueError(f"line {number}: {len(words)} values, the hierarchy has {len(is_position)} channels")
            line = " ".join(f"{float(v) * factor:.6f}" if pos else v for v, pos in zip(words, is_position))
        out.append(line)
    return "\n".join(out) + "\n"


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    src, dst, factor = Path(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3])
    dst.mkdir(parents=True, exist_ok=True)
    files = sorted(src.glob("*.bvh"))
    for f in files:
        try:
            (dst / f.name).write_text(scale_bvh(f.read_text(), factor))
        except ValueError as e:
            print(f"{f}: {e}", file=sys.stderr)
            return 1
    print(f"{len(files)} files scaled by {factor} into {dst}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
