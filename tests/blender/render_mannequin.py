# Renders a glTF file (by default the committed mannequin) to a PNG for the docs.
#
#   blender -b --factory-startup --python-exit-code 3 --python tests/blender/render_mannequin.py \
#       -- assets/mannequin/mannequin.glb docs/img/mannequin.png [VIEW] [FRAME]
#
# Imports the file, frames the character from the front-left (it faces +Z in glTF, -Y in
# Blender), lights it with a sun and a soft world, and renders with Cycles on the CPU (works
# headless, with no display or GPU). VIEW is `body` (default: the whole character) or `hand`
# (a close-up of the left hand); FRAME (default 1) is the animation frame shown.

VIEWS = {
    # camera location, look-at target, lens (mm), resolution
    "body": ((2.0, -3.9, 1.35), (0.0, 0.0, 0.9), 40, (960, 800)),
    "hand": ((1.0, -0.42, 1.62), (0.82, 0.0, 1.40), 50, (640, 500)),
}

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402  (numpy workaround, shared helpers)

import bpy  # noqa: E402
from mathutils import Vector  # noqa: E402


def look_at(obj, target):
    direction = Vector(target) - obj.location
    obj.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def setup_camera_and_light(scene, view):
    location, target, lens, _ = VIEWS[view]
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = lens
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = location
    look_at(cam, target)
    scene.camera = cam
    sun_data = bpy.data.lights.new("sun", type="SUN")
    sun_data.energy = 3.0
    sun_data.angle = math.radians(8)
    sun = bpy.data.objects.new("sun", sun_data)
    sun.rotation_euler = (math.radians(50), math.radians(10), math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    background.inputs[0].default_value = (0.62, 0.68, 0.78, 1.0)
    background.inputs[1].default_value = 0.6
    scene.world = world


def add_floor(scene):
    bpy.ops.mesh.primitive_plane_add(size=8, location=(0, 0, 0))
    floor = bpy.context.active_object
    mat = bpy.data.materials.new("floor")
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.22, 0.25, 0.30, 1.0)
    floor.data.materials.append(mat)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    src, out = argv[0], argv[1]
    view = argv[2] if len(argv) > 2 else "body"
    frame = int(argv[3]) if len(argv) > 3 else 1
    common.clear_scene()
    result = bpy.ops.import_scene.gltf(filepath=src)
    if "FINISHED" not in result:
        raise RuntimeError("glTF import returned %r" % (result,))
    scene = bpy.context.scene
    scene.frame_set(frame)
    setup_camera_and_light(scene, view)
    add_floor(scene)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 48
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y = VIEWS[view][3]
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    print("TRACKSUIT rendered %s" % out)


main()
