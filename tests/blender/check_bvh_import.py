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
import sys

import bpy

# Debian 12's Blender 3.4.1 runs on Python 3.11, where open(..., 'rU') raises
# "ValueError: invalid mode: 'rU'"; the bundled BVH importer opens every file that way.
# Text mode already uses universal newlines, so dropping the 'U' changes nothing else.
import io_anim_bvh.import_bvh as import_bvh


def _open_without_u(file, mode="r", *args, **kwargs):
    return builtins.open(file, mode.replace("U", ""), *args, **kwargs)


import_bvh.open = _open_without_u

# Harmless here; Debian's numpy breaks some bundled add-ons without it.
try:
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool
except ImportError:
    pass


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    path, frames_arg, bones_arg = argv
    frames = [int(f) for f in frames_arg.split(",") if f]
    bone_names = [b for b in bones_arg.split(",") if b]

    # Start from an empty scene (factory startup has a cube, a camera and a light).
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)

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
    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    print("TRACKSUIT armatures %d" % len(armatures))
    if len(armatures) != 1:
        return
    arm = armatures[0]
    print("TRACKSUIT bones %d" % len(arm.data.bones))
    action = arm.animation_data.action if arm.animation_data else None
    if action is not None:
        start, end = action.frame_range
        print("TRACKSUIT frame_range %r %r" % (start, end))
    print("TRACKSUIT fps %r" % (scene.render.fps / scene.render.fps_base))

    for frame in frames:
        scene.frame_set(frame_start + frame)
        for name in bone_names:
            pbone = arm.pose.bones.get(name)
            if pbone is None:
                print("TRACKSUIT missing %s" % name)
                continue
            head = arm.matrix_world @ pbone.head
            print("TRACKSUIT head %d %s %r %r %r" % (frame, name, head.x, head.y, head.z))


main()
