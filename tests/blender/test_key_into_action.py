"""Run inside Blender: the add-on keying into the user's own action.

    blender -b --factory-startup --python test_key_into_action.py -- ADDON_DIR BAKER WORK_DIR

The rig's action keys the head (frames 1 and 200) and an arm; the bake covers
frames 30-90 with Keys = Your Action. Checks that no new action or NLA track
appears, the action stays active, the head's keys outside 30-90 are kept (with
a key one frame either side holding what the curve played there) and the range
has the baker's keys, the arm's curve is untouched, the evaluated
eyes point at the camera's face region, and all of it survives save and
reopen. Prints PASS and exits 0 when all holds.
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
from gazebake_blender import compat  # noqa: E402


def build_scene():
    scene = new_scene(200)
    rig = new_rig(scene, [ROOT] + head_bones() + [("Arm.L", (0.2, 0, 1.4), (0.5, 0, 1.4), "Root")])
    head = rig.pose.bones["Head"]
    head.rotation_mode = "QUATERNION"
    for frame in (1, 200):
        head.keyframe_insert("rotation_quaternion", frame=frame)
    arm = rig.pose.bones["Arm.L"]
    arm.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (60, 0.8), (120, 0.3)):
        arm.rotation_euler = (0.0, angle, 0.0)
        arm.keyframe_insert("rotation_euler", frame=frame)
    rig.animation_data.action.name = "RigAction"
    camera = walking_viewer(scene, ((1, (0, -1.2, 1.65)), (60, (0.7, -0.9, 1.7)), (120, (-0.6, -1.0, 1.6))))
    return scene, rig, camera


def keys(action, rig, path):
    return [[tuple(k.co) for k in c.keyframe_points] for c in compat.fcurves(action, rig) if c.data_path == path]


def main():
    gazebake_blender.register()
    scene, rig, camera = build_scene()
    s = scene.gazebake
    s.armature = rig
    s.viewer = camera
    s.seed = 2
    # paper: its gaze holds the fixated point exactly (no microsaccades or
    # pursuit lag), which these checks measure to a fraction of a degree.
    s.model = "paper"
    s.use_scene_range = False
    s.frame_start, s.frame_end = 30, 90
    s.key_into = "ACTION"
    # Replace: the head's keys are the baker's (reduced), which this test counts.
    s.head_motion = "REPLACE"
    action = rig.animation_data.action
    arm_before = keys(action, rig, 'pose.bones["Arm.L"].rotation_euler')
    actions_before = sorted(a.name for a in bpy.data.actions)
    kept = os.path.join(WORK, "kept")
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "bake returned %s" % result)
    check(sorted(a.name for a in bpy.data.actions) == actions_before, "actions changed: %s" %
          sorted(a.name for a in bpy.data.actions))
    check(rig.animation_data.action == action, "the rig's action is no longer active")
    check(len(rig.animation_data.nla_tracks) == 0, "an NLA track appeared")
    check(keys(action, rig, 'pose.bones["Arm.L"].rotation_euler') == arm_before, "the arm's keys changed")
    # Inside the range, the keys the baker kept (reduced: fewer than the 61
    # frames, the range's ends always); one frame either side, a key holding
    # the curve's own value (so it plays as before outside); the user's beyond.
    with open(os.path.join(kept, "track.json")) as f:
        kept_keys = {bone["name"]: bone["keys"] for bone in json.load(f)["bones"]}
    for curve_keys in keys(action, rig, 'pose.bones["Head"].rotation_quaternion'):
        frames = [round(f) for f, _ in curve_keys]
        check(frames == [1, 29] + [30 + k for k in kept_keys["Head"]] + [91, 200], "head keys at %s" % frames)
    eye_curves = keys(action, rig, 'pose.bones["Eye.L"].rotation_quaternion')
    check(len(eye_curves) == 4 and all(len(c) == len(kept_keys["Eye.L"]) + 2 < 63 for c in eye_curves),
          "eye keys: %s, kept %d" % ([len(c) for c in eye_curves], len(kept_keys["Eye.L"])))

    with open(os.path.join(kept, "track.json")) as f:
        track = json.load(f)
    worst, checked = 0.0, 0
    fps = scene.render.fps
    for k, region in fixation_frames(track, fps):
        scene.frame_set(30 + k)
        target = camera.matrix_world @ mathutils.Vector(LAYOUT[region])
        head = (rig.matrix_world @ rig.pose.bones["Head"].matrix).to_quaternion()
        forward = head @ rig.data.bones["Head"].matrix_local.to_quaternion().inverted() @ mathutils.Vector((0, -1, 0))
        between = 0.5 * ((rig.matrix_world @ rig.pose.bones["Eye.L"].matrix).translation +
                         (rig.matrix_world @ rig.pose.bones["Eye.R"].matrix).translation)
        if math.degrees(forward.angle(target - between)) > 19.0:
            continue  # near the eye range's edge the eyes stop short, by the model
        for eye in ("Eye.L", "Eye.R"):
            m = rig.matrix_world @ rig.pose.bones[eye].matrix
            wanted = (target - m.translation).normalized()
            if math.degrees(forward.angle(wanted)) > 19.0:
                continue
            worst = max(worst, math.degrees((m.to_3x3() @ mathutils.Vector((0, 1, 0))).angle(wanted)))
            checked += 1
    print("aim: %d eye frames, worst %.4f degrees" % (checked, worst))
    check(checked > 40, "too few fixation frames: %d" % checked)
    check(worst < 0.2, "eyes miss by %.4f degrees" % worst)

    path = os.path.join(WORK, "keyed.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    rig = bpy.data.objects["Rig"]
    check(rig.animation_data.action is not None and rig.animation_data.action.name == "RigAction",
          "after reopening, the rig's action is gone")
    check(len(keys(rig.animation_data.action, rig, 'pose.bones["Eye.L"].rotation_quaternion')) == 4,
          "after reopening, the eye keys are gone")


main()
finish()
