"""Run inside Blender: install the packaged add-on as a user does, then bake.

    blender -b --factory-startup --python test_install.py -- ZIP KIND WORK_DIR

KIND is "addon" (the legacy zip, Preferences > Add-ons > Install..., through
bpy.ops.preferences.addon_install) or "extension" (Blender 4.2+, Install from
Disk, through bpy.ops.extensions.package_install_files). Run it with
BLENDER_USER_CONFIG, BLENDER_USER_SCRIPTS and BLENDER_USER_EXTENSIONS pointing at
fresh folders, and a PATH without gazebake: the bake must find the baker bundled
in the package (whose executable bit the zip install drops) with no manual step.
Prints PASS and exits 0 when the bake succeeds.
"""
import os
import shutil
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
ZIP, KIND, WORK = args[0], args[1], args[2]


def fail(message):
    print("FAIL: " + message)
    sys.stdout.flush()
    sys.exit(1)


if shutil.which("gazebake"):
    fail("gazebake is on PATH; the test must find the bundled baker")

if KIND == "addon":
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="gazebake_blender")
elif KIND == "extension":
    bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default", enable_on_install=True)
else:
    fail("unknown kind " + KIND)
if not hasattr(bpy.types.Scene, "gazebake"):
    fail("the add-on did not register after installing the %s" % KIND)

scene = bpy.context.scene
scene.frame_start, scene.frame_end = 1, 48
data = bpy.data.armatures.new("RigData")
rig = bpy.data.objects.new("Rig", data)
scene.collection.objects.link(rig)
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="EDIT")
for name, head, tail, parent in (("Neck", (0, 0, 1.45), (0, 0, 1.52), None),
                                 ("Head", (0, 0, 1.52), (0, 0, 1.75), "Neck"),
                                 ("Eye.L", (0.032, -0.07, 1.6), (0.032, -0.09, 1.6), "Head"),
                                 ("Eye.R", (-0.032, -0.07, 1.6), (-0.032, -0.09, 1.6), "Head")):
    bone = data.edit_bones.new(name)
    bone.head, bone.tail = head, tail
    if parent:
        bone.parent = data.edit_bones[parent]
bpy.ops.object.mode_set(mode="OBJECT")
camera = bpy.data.objects.new("ViewerCam", bpy.data.cameras.new("ViewerCamData"))
scene.collection.objects.link(camera)
camera.location = (0, -1.2, 1.65)
camera.rotation_euler = (1.5708, 0, 0)
s = scene.gazebake
s.armature = rig
s.viewer = camera
result = bpy.ops.gazebake.bake_gaze()
if result != {"FINISHED"}:
    fail("bake returned %s" % result)
if "gaze" not in bpy.data.actions:
    fail("no gaze action")
print("PASS")
sys.stdout.flush()
sys.exit(0)
