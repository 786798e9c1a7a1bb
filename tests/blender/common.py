# Pieces the Blender scripts of this folder share. Each script puts this folder on sys.path
# (Blender runs a --python file without adding its folder) and imports it before using bpy's
# importers:
#
#   sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
#   import common
#
# Importing it applies the workaround below.

import sys

try:
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool  # Debian's numpy breaks Blender's bundled add-ons (glTF) without it
except ImportError:
    pass

import bpy


def script_args(count):
    """The `count` arguments after `--` on Blender's command line."""
    argv = sys.argv[sys.argv.index("--") + 1:]
    if len(argv) != count:
        raise SystemExit("expected %d arguments after --, got %d: %r" % (count, len(argv), argv))
    return argv


def csv_list(text, kind=str):
    """`a,b,c` as a list (empty items dropped)."""
    return [kind(item) for item in text.split(",") if item]


def clear_scene():
    """Remove every object (factory startup has a cube, a camera and a light)."""
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)


def report(*fields):
    """One line for the Rust tests: `TRACKSUIT field field ...` (floats as repr)."""
    print("TRACKSUIT " + " ".join(repr(f) if isinstance(f, float) else str(f) for f in fields))


def the_armature(scene):
    """Report how many armatures the scene holds and their bone count; the one, or None."""
    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    report("armatures", len(armatures))
    if len(armatures) != 1:
        return None
    report("bones", len(armatures[0].data.bones))
    return armatures[0]


def report_heads(arm, frame, bone_names):
    """`head FRAME NAME X Y Z` (world space, metres, Blender axes) of each bone at the scene's
    current frame, or `missing NAME`."""
    for name in bone_names:
        pbone = arm.pose.bones.get(name)
        if pbone is None:
            report("missing", name)
            continue
        head = arm.matrix_world @ pbone.head
        report("head", frame, name, head.x, head.y, head.z)
