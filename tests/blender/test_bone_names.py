"""Run inside Blender: bones and shape keys whose names hold a quote or a
backslash are driven like any others.

    blender -b --factory-startup --python test_bone_names.py -- ADDON_DIR BAKER WORK_DIR

A rig whose neck is `Ne"ck`, head `He\\ad`, eyes `Eye"L` and `Eye"R`, and a
face whose blink shape key is `Bl"ink`: after the bake the eyes, the head and
the blink play their keys (an unescaped data path drives nothing: before the
add-on escaped names, every one of them stood still). Prints PASS and exits
0 when all holds.
"""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import ROOT, arguments, check, finish, new_rig, new_scene, walking_viewer  # noqa: E402

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402

NECK, HEAD, LEFT, RIGHT, BLINK = 'Ne"ck', 'He\\ad', 'Eye"L', 'Eye"R', 'Bl"ink'


def main():
    gazebake_blender.register()
    scene = new_scene(240)
    rig = new_rig(scene, [ROOT, (NECK, (0, 0, 1.45), (0, 0, 1.52), "Root"),
                          (HEAD, (0, 0, 1.52), (0, 0, 1.75), NECK),
                          (LEFT, (0.032, -0.07, 1.60), (0.032, -0.09, 1.60), HEAD),
                          (RIGHT, (-0.032, -0.07, 1.60), (-0.032, -0.09, 1.60), HEAD)])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.1, location=(0, -0.02, 1.62))
    face = bpy.context.active_object
    face.shape_key_add(name="Basis")
    face.shape_key_add(name=BLINK)
    camera = walking_viewer(scene, ((1, (0, -1.2, 1.65)), (120, (0.9, -0.8, 1.7)), (240, (-0.8, -1.0, 1.6))))
    s = scene.gazebake
    s.armature, s.viewer, s.model, s.seed = rig, camera, "paper", 4
    s.left_eye, s.right_eye, s.head, s.neck = LEFT, RIGHT, HEAD, NECK
    s.blink_mesh, s.blink_shape = face, BLINK
    result = bpy.ops.gazebake.bake_gaze()
    check(result == {"FINISHED"}, "bake returned %s" % result)
    turned = {name: 0.0 for name in (NECK, HEAD, LEFT, RIGHT)}
    blinked = 0.0
    for frame in range(1, 241):
        scene.frame_set(frame)
        for name in turned:
            turned[name] = max(turned[name], rig.pose.bones[name].matrix_basis.to_quaternion().angle)
        blinked = max(blinked, face.data.shape_keys.key_blocks[BLINK].value)
    print("turned (radians): %s; blink up to %.3f" % (turned, blinked))
    for name, angle in turned.items():
        check(angle > 1e-3, "%s never turns (%g rad)" % (name, angle))
    check(blinked > 0.9, "the %s shape key never closes the lids (%.3f)" % (BLINK, blinked))


main()
finish()
