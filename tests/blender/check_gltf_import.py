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

import sys

try:
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool  # Debian's numpy breaks the bundled glTF add-on without it
except ImportError:
    pass

import bpy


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
    print("TRACKSUIT mesh_bounds %d %r %r %r %r %r %r" % (frame, *lo, *hi))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    path, fps_arg, frames_arg, bones_arg = argv
    frames = [int(f) for f in frames_arg.split(",") if f]
    bone_names = [b for b in bones_arg.split(",") if b]

    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    scene = bpy.context.scene
    scene.render.fps = int(round(float(fps_arg)))
    scene.render.fps_base = scene.render.fps / float(fps_arg)

    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        raise RuntimeError("glTF import returned %r" % (result,))

    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    print("TRACKSUIT armatures %d" % len(armatures))
    if len(armatures) != 1:
        return
    arm = armatures[0]
    print("TRACKSUIT bones %d" % len(arm.data.bones))
    for bone in arm.data.bones:
        print("TRACKSUIT bone %s" % bone.name)
    meshes = [o for o in scene.objects if o.type == "MESH"]
    print("TRACKSUIT meshes %d" % len(meshes))
    skinned = sum(
        len(o.data.vertices)
        for o in meshes
        if any(m.type == "ARMATURE" and m.object == arm for m in o.modifiers) or o.parent == arm
    )
    print("TRACKSUIT skinned_vertices %d" % skinned)
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        return
    start, end = action.frame_range
    print("TRACKSUIT frame_range %r %r" % (start, end))
    for frame in frames:
        scene.frame_set(int(round(start)) + frame)
        for name in bone_names:
            pbone = arm.pose.bones.get(name)
            if pbone is None:
                print("TRACKSUIT missing %s" % name)
                continue
            head = arm.matrix_world @ pbone.head
            print("TRACKSUIT head %d %s %r %r %r" % (frame, name, head.x, head.y, head.z))
        report_mesh_bounds(scene, frame, meshes)


main()
