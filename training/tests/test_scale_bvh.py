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


LEGGED = """HIERARCHY
ROOT mixamorig:Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT mixamorig:LeftUpLeg
  {
    OFFSET 10 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT mixamorig:LeftLeg
    {
      OFFSET 0 -40 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT mixamorig:LeftFoot
      {
        OFFSET 0 -40 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 -8 10
        }
      }
    }
  }
  JOINT mixamorig:LeftForeArm
  {
    OFFSET 25 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT mixamorig:LeftHand
    {
      OFFSET 25 0 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT mixamorig:LeftHandIndex1
      {
        OFFSET 8 0 0
        CHANNELS 3 Zrotation Xrotation Yrotation
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.033333
0 93 0 1 2 3 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
0 50 0 1 2 3 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
"""


def _offsets(text: str) -> list[list[float]]:
    return [[float(v) for v in line.split()[1:]] for line in text.splitlines() if line.split()[:1] == ["OFFSET"]]


def test_legs_scale_thigh_and_shin_only_and_the_root_follows():
    scaled = scale_bvh.scale_bvh(LEGGED, 1.0, legs=1.1)
    offsets = _offsets(scaled)
    assert offsets[1] == [10.0, -5.0, 0.0]  # hip: not a leg bone
    assert offsets[2] == pytest.approx([0.0, -44.0, 0.0])  # thigh
    assert offsets[3] == pytest.approx([0.0, -44.0, 0.0])  # shin
    assert offsets[4] == [0.0, -8.0, 10.0]  # the foot keeps its size
    frames = [line.split() for line in scaled.splitlines()[-2:]]
    # Standing (the 90th percentile root height, 93): raised by the 8 units the legs grew.
    assert float(frames[0][1]) == pytest.approx(101.0)
    assert float(frames[1][1]) == pytest.approx(50.0 * 101.0 / 93.0)
    assert frames[0][3:6] == ["1", "2", "3"]  # rotations kept


def test_arms_scale_forearm_hand_and_fingers_and_factors_combine():
    offsets = _offsets(scale_bvh.scale_bvh(LEGGED, 2.0, arms=0.9))
    assert offsets[5] == pytest.approx([45.0, 0.0, 0.0])  # 25 * 2 * 0.9
    assert offsets[6] == pytest.approx([45.0, 0.0, 0.0])
    assert offsets[7] == pytest.approx([14.4, 0.0, 0.0])  # finger under the hand
    assert offsets[2] == pytest.approx([0.0, -80.0, 0.0])  # legs: the uniform factor only


def test_spine_scales_spine_bones():
    offsets = _offsets(scale_bvh.scale_bvh(BVH, 1.0, spine=0.8))
    assert offsets[0] == [0.0, 1.0, 0.0]
    assert offsets[1] == pytest.approx([0.0, 0.4, 0.0])
