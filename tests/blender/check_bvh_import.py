# Imports one BVH file into Blender and prints what the Rust test checks.
#
# Run by crates/tracksuit-mocap/tests/blender_import.rs:
#   blender -b --factory-startup --python-exit-code 3 --python tests/blender/check_bvh_import.py \
#       -- FILE.bvh FRAMES BONES
# FRAMES: comma-separated 0-based clip frame indices; BONES: comma-separated bone names.
#
# Output lines (parsed by the test), all prefixed `TRACKSUIT `:
#   armatures N
#   bones N
#   frame_range START END        (the imported action's keyframe range)
#   fps FPS                      (scene fps after update_scene_fps)
#   head FRAME NAME X Y Z        (world-space bone head, metres, Blender axes: Z up)
#
# The import uses the default axes (axis_forward='-Z', axis_up='Y'), so a BVH point (x, y, z)
# lands at Blender (x, -z, y); global_scale=0.01 turns the file's centimetres into metres.
# Any exception makes Blender exit with code 3 (--python-exit-code 3).

import builtins
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402  (numpy workaround, shared helpers)

import bpy  # noqa: E402

# Debian 12's Blender 3.4.1 runs on Python 3.11, where open(..., 'rU') raises
# "ValueError: invalid mode: 'rU'"; the bundled BVH importer opens every file that way.
# Text mode already uses universal newlines, so dropping the 'U' changes nothing else.
import io_anim_bvh.import_bvh as import_bvh  # noqa: E402


def _open_without_u(file, mode="r", *args, **kwargs):
    return builtins.open(file, mode.replace("U", ""), *args, **kwargs)


import_bvh.open = _open_without_u


def main():
    path, frames_arg, bones_arg = common.script_args(3)
    frames = common.csv_list(frames_arg, int)
    bone_names = common.csv_list(bones_arg)
    common.clear_scene()

    frame_start = 1
    result = bpy.ops.import_anim.bvh(
        filepath=path,
        global_scale=0.01,
        frame_start=frame_start,
        update_scene_fps=True,
        update_scene_duration=True,
        axis_forward="-Z",
        axis_up="Y",
    )
    if "FINISHED" not in result:
        raise RuntimeError("BVH import returned %r" % (result,))

    scene = bpy.context.scene
    arm = common.the_armature(scene)
    if arm is None:
        return
    action = arm.animation_data.action if arm.animation_data else None
    if action is not None:
        start, end = action.frame_range
        common.report("frame_range", float(start), float(end))
    common.report("fps", float(scene.render.fps / scene.render.fps_base))
    for frame in frames:
        scene.frame_set(frame_start + frame)
        common.report_heads(arm, frame, bone_names)


main()
