"""scripts/scale_bvh.py: offsets and position channels scale, rotations do not, bad files fail."""

import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "scale_bvh.py"
spec = importlib.util.spec_from_file_location("scale_bvh", SCRIPT)
scale_bvh = importlib.util.module_from_spec(spec)
spec.loader.exec_module(scale_bvh)

BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 1 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 0.5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 0.25 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.033333
1 2 3 10 20 30 40 50 60
"""


def test_offsets_and_positions_scale_rotations_stay():
    lines = scale_bvh.scale_bvh(BVH, 2.0).splitlines()
    assert lines[3].split() == ["OFFSET", "0.000000", "2.000000", "0.000000"]
    assert lines[11].split()[2] == "0.500000"
    assert lines[-1].split() == ["2.000000", "4.000000", "6.000000", "10", "20", "30", "40", "50", "60"]


def test_a_frame_with_missing_values_names_its_line():
    with pytest.raises(ValueError, match="line 19"):
        scale_bvh.scale_bvh(BVH.replace("40 50 60", "40 50"), 2.0)
