# Imports one glTF file (.glb or .gltf) into Blender and prints what the Rust test checks.
#
# Run by crates/tracksuit-export/tests/blender_import.rs:
#   blender -b --factory-startup --python-exit-code 3 --python tests/blender/check_gltf_import.py \
#       -- FILE.glb FPS FRAMES BONES
# FPS: the animation's rate (set as the scene rate before the import, so one key lands on each
# frame); FRAMES: comma-separated 0-based animation frames; BONES: comma-separated bone names.
#
# Output lines (parsed by the test), all prefixed `TRACKSUIT `:
#   armatures N
#   bones N
#   bone NAME                    (every bone, in armature order)
#   meshes N
#   skinned_vertices N           (vertices of mesh objects deformed by the armature)
#   frame_range START END        (the imported action's keyframe range)
#   head FRAME NAME X Y Z        (world-space bone head, metres, Blender axes: Z up)
#   mesh_bounds FRAME MINX MINY MINZ MAXX MAXY MAXZ   (the deformed mesh, world space)
#
# Blender's glTF importer turns glTF's +Y up into +Z up: a glTF point (x, y, z) lands at
# Blender (x, -z, y). Any exception makes Blender exit with code 3 (--python-exit-code 3).

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402  (numpy workaround, shared helpers)

import bpy  # noqa: E402


def report_mesh_bounds(scene, frame, meshes):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    lo = [float("inf")] * 3
    hi = [float("-inf")] * 3
    for obj in meshes:
        evaluated = obj.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        for v in mesh.vertices:
            p = evaluated.matrix_world @ v.co
            for k in range(3):
                lo[k] = min(lo[k], p[k])
                hi[k] = max(hi[k], p[k])
        evaluated.to_mesh_clear()
    common.report("mesh_bounds", frame, *lo, *hi)


def main():
    path, fps_arg, frames_arg, bones_arg = common.script_args(4)
    frames = common.csv_list(frames_arg, int)
    bone_names = common.csv_list(bones_arg)
    common.clear_scene()
    scene = bpy.context.scene
    scene.render.fps = int(round(float(fps_arg)))
    scene.render.fps_base = scene.render.fps / float(fps_arg)

    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        raise RuntimeError("glTF import returned %r" % (result,))

    arm = common.the_armature(scene)
    if arm is None:
        return
    for bone in arm.data.bones:
        common.report("bone", bone.name)
    meshes = [o for o in scene.objects if o.type == "MESH"]
    common.report("meshes", len(meshes))
    skinned = sum(
        len(o.data.vertices)
        for o in meshes
        if any(m.type == "ARMATURE" and m.object == arm for m in o.modifiers) or o.parent == arm
    )
    common.report("skinned_vertices", skinned)
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        return
    start, end = action.frame_range
    common.report("frame_range", float(start), float(end))
    for frame in frames:
        scene.frame_set(int(round(start)) + frame)
        common.report_heads(arm, frame, bone_names)
        report_mesh_bounds(scene, frame, meshes)


main()
