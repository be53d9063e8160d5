"""Run inside Blender: a character whose chest twists 20 degrees and whose
armature object walks, baked by the gazebake add-on.

    blender -b --factory-startup --python test_body_motion.py -- ADDON_DIR BAKER WORK_DIR

The add-on samples the evaluated neck base (the chest bone) per frame and the
baker aims from where the head really is: at fixation frames each eye's
evaluated axis is within 0.5 degrees of the fixated face region. Prints PASS
and exits 0 when all holds.
"""
import json
import math
import os
import sys

import bpy
import mathutils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import (LAYOUT, ROOT, arguments, check, finish, fixation_frames, head_bones,  # noqa: E402
                                 new_rig, new_scene, walking_viewer)

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402


def build_scene():
    scene = new_scene(120)
    rig = new_rig(scene, [ROOT, ("Chest", (0, 0, 1.1), (0, 0, 1.45), "Root")] + head_bones("Chest"),
                  name="Walker", data_name="WalkerData")
    # The user's animation: the chest twists 20 degrees about its own axis
    # (the bone's Y, pointing up), and the whole armature walks along +X.
    chest = rig.pose.bones["Chest"]
    chest.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (60, math.radians(20.0)), (120, math.radians(-10.0))):
        chest.rotation_euler = (0.0, angle, 0.0)
        chest.keyframe_insert("rotation_euler", frame=frame)
    for frame, x in ((1, 0.0), (120, 0.6)):
        rig.location = (x, 0.0, 0.0)
        rig.keyframe_insert("location", frame=frame)
    camera = walking_viewer(scene, ((1, (0, -1.2, 1.65)), (40, (0.9, -0.9, 1.7)), (80, (-0.4, -1.1, 1.6)),
                                    (120, (0.6, -1.3, 1.65))), look_at=(0.3, 0, 1.6))
    return scene, rig, camera


def worst_aim(scene, rig, camera, track):
    fps = scene.render.fps
    worst, checked = 0.0, 0
    for k, region in fixation_frames(track, fps):
        scene.frame_set(scene.frame_start + k)
        target = camera.matrix_world @ mathutils.Vector(LAYOUT[region])
        head = (rig.matrix_world @ rig.pose.bones["Head"].matrix).to_quaternion()
        head_forward = head @ rig.data.bones["Head"].matrix_local.to_quaternion().inverted() @ \
            (rig.matrix_world.to_quaternion() @ mathutils.Vector((0, -1, 0)))
        between = 0.5 * ((rig.matrix_world @ rig.pose.bones["Eye.L"].matrix).translation +
                         (rig.matrix_world @ rig.pose.bones["Eye.R"].matrix).translation)
        if math.degrees(head_forward.angle(target - between)) > 19.5:
            continue
        for eye in ("Eye.L", "Eye.R"):
            m = rig.matrix_world @ rig.pose.bones[eye].matrix
            wanted = (target - m.translation).normalized()
            if math.degrees(head_forward.angle(wanted)) > 19.5:
                continue
            direction = m.to_3x3() @ mathutils.Vector((0, 1, 0))  # eye bones point forward
            worst = max(worst, math.degrees(direction.angle(wanted)))
            checked += 1
    return worst, checked


def main():
    gazebake_blender.register()
    scene, rig, camera = build_scene()
    scene.frame_set(1)
    s = scene.gazebake
    s.armature = rig
    check((s.left_eye, s.right_eye, s.head, s.neck) == ("Eye.L", "Eye.R", "Head", "Neck"),
          "guessed bones: %s" % [s.left_eye, s.right_eye, s.head, s.neck])
    s.viewer = camera
    s.seed = 3
    # paper: its gaze holds the fixated point exactly (no microsaccades or
    # pursuit lag), which these checks measure to a fraction of a degree.
    s.model = "paper"
    kept = os.path.join(WORK, "kept")
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "bake returned %s" % result)
    with open(os.path.join(kept, "track.json")) as f:
        track = json.load(f)
    motion_path = os.path.join(kept, "motion.json")
    if os.path.exists(motion_path):
        with open(motion_path) as f:
            keyframes = json.load(f)["keyframes"]
        check(len(keyframes) == 120, "motion: %d keyframes" % len(keyframes))
    else:
        check(False, "the add-on gave the baker no motion")
    worst, checked = worst_aim(scene, rig, camera, track)
    print("aim on a moving body: %d eye frames, worst %.4f degrees" % (checked, worst))
    check(checked > 100, "too few fixation frames checked: %d" % checked)
    check(worst < 0.5, "eyes miss the fixated region by up to %.4f degrees" % worst)


main()
finish()
