"""Run inside Blender: a bake over part of the user's animation changes nothing
the user animated outside it, whatever the bones' rotation modes.

    blender -b --factory-startup --python test_rotation_modes.py -- ADDON_DIR BAKER WORK_DIR

For the head keyed in XYZ Euler, in quaternions and in axis-angle (the neck in
ZXY Euler, an arm in XYZ Euler throughout), each with the user's action over
frames 1-240 and a bake of frames 61-150, as its own NLA track and into the
user's action, the head replaced and over the user's animation: the bones
keep their rotation modes; outside the baked range
every bone's evaluated pose equals the unbaked scene's within 1e-5; with the
gaze track muted, and with it deleted, on every frame; inside the range the
replaced head plays the baked rotation (the track's, within 1e-5). Prints PASS and
exits 0 when all holds.
"""
import json
import math
import os
import sys

import bpy
import mathutils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import (ROOT, arguments, check, finish, head_bones, new_rig, new_scene,  # noqa: E402
                                 walking_viewer)

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402

FRAMES, FIRST, LAST = 240, 61, 150
TOLERANCE = 1e-5


def key_rotation(pose_bone, frame, turn):
    """Keys `turn` (a quaternion) in the bone's own rotation mode."""
    mode = pose_bone.rotation_mode
    if mode == "QUATERNION":
        pose_bone.rotation_quaternion = turn
        pose_bone.keyframe_insert("rotation_quaternion", frame=frame)
    elif mode == "AXIS_ANGLE":
        axis, angle = turn.to_axis_angle()
        pose_bone.rotation_axis_angle = (angle, axis[0], axis[1], axis[2])
        pose_bone.keyframe_insert("rotation_axis_angle", frame=frame)
    else:
        pose_bone.rotation_euler = turn.to_euler(mode)
        pose_bone.keyframe_insert("rotation_euler", frame=frame)


def build_scene(head_mode):
    scene = new_scene(FRAMES)
    rig = new_rig(scene, [ROOT] + head_bones() + [("Arm.L", (0.2, 0, 1.4), (0.5, 0, 1.4), "Root")])
    modes = {"Head": head_mode, "Neck": "ZXY", "Arm.L": "XYZ"}
    for name, mode in modes.items():
        rig.pose.bones[name].rotation_mode = mode
    # The user's animation: the head turns +-30 degrees about its own axis
    # (the bone's Y points up) and nods; the neck leans; the arm swings.
    for frame, yaw, nod in ((1, 0.0, 0.0), (80, 30.0, 8.0), (160, -30.0, -5.0), (240, 10.0, 0.0)):
        turn = mathutils.Quaternion((0, 1, 0), math.radians(yaw)) @ mathutils.Quaternion((1, 0, 0), math.radians(nod))
        key_rotation(rig.pose.bones["Head"], frame, turn)
        key_rotation(rig.pose.bones["Neck"], frame, mathutils.Quaternion((1, 0, 0), math.radians(nod / 2)))
        key_rotation(rig.pose.bones["Arm.L"], frame, mathutils.Quaternion((0, 1, 0), math.radians(yaw)))
    rig.animation_data.action.name = "UserAction"
    camera = walking_viewer(scene, ((1, (0, -1.2, 1.65)), (120, (0.9, -0.8, 1.7)), (240, (-0.8, -1.0, 1.6))))
    return scene, rig, camera, modes


def poses(scene, rig):
    """Every bone's evaluated pose (armature space) on every frame."""
    out = {}
    for frame in range(1, FRAMES + 1):
        scene.frame_set(frame)
        out[frame] = {pb.name: pb.matrix.copy() for pb in rig.pose.bones}
    return out


def worst_difference(now, before, frames):
    """The largest matrix element difference over `frames`, and where."""
    worst, where = 0.0, None
    for frame in frames:
        for name, matrix in before[frame].items():
            difference = max(abs(now[frame][name][i][j] - matrix[i][j]) for i in range(4) for j in range(4))
            if difference > worst:
                worst, where = difference, (frame, name)
    return worst, where


def bake_and_check(head_mode, key_into, head_motion):
    label = "%s head, keys %s, head %s" % (head_mode, key_into, head_motion)
    scene, rig, camera, modes = build_scene(head_mode)
    unbaked = poses(scene, rig)
    s = scene.gazebake
    s.armature, s.viewer = rig, camera
    s.model, s.seed = "paper", 5
    s.use_scene_range, s.frame_start, s.frame_end = False, FIRST, LAST
    s.key_into, s.head_motion = key_into, head_motion
    kept = os.path.join(WORK, "%s-%s-%s" % (head_mode, key_into, head_motion))
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "%s: bake returned %s" % (label, result))
    if result != {"FINISHED"}:
        return
    now_modes = {name: rig.pose.bones[name].rotation_mode for name in modes}
    check(now_modes == modes, "%s: rotation modes changed to %s" % (label, now_modes))
    outside = [f for f in range(1, FRAMES + 1) if not FIRST <= f <= LAST]
    worst, where = worst_difference(poses(scene, rig), unbaked, outside)
    print("%s: outside the bake the pose differs by %.2g (at %s)" % (label, worst, where))
    check(worst <= TOLERANCE, "%s: outside the bake the pose moved by %g at %s" % (label, worst, where))

    # Inside the range the head plays the baked rotation, in its own mode
    # (replaced; over the user's animation it is the user's turned, which
    # test_gaze_over_animation.py measures).
    with open(os.path.join(kept, "track.json")) as f:
        track = json.load(f)
    head_track = next(b for b in track["bones"] if b["name"] == "Head")
    worst_head = 0.0
    for k, q in enumerate(head_track["rotation"]):
        scene.frame_set(FIRST + k)
        wanted = mathutils.Quaternion((q[3], q[0], q[1], q[2]))
        worst_head = max(worst_head, rig.pose.bones["Head"].matrix_basis.to_quaternion().rotation_difference(
            wanted).angle)
    if head_motion == "REPLACE":
        print("%s: the head plays the track within %.2g rad" % (label, worst_head))
        check(worst_head <= TOLERANCE, "%s: the head is %g rad off the track" % (label, worst_head))
    check(worst_difference(poses(scene, rig), unbaked, range(FIRST, LAST + 1))[0] > 1e-3,
          "%s: the bake did not move the head" % label)

    if key_into != "TRACK":
        return
    gaze = rig.animation_data.nla_tracks["gazebake"]
    gaze.mute = True
    worst, where = worst_difference(poses(scene, rig), unbaked, range(1, FRAMES + 1))
    check(worst <= TOLERANCE, "%s: with the gaze muted the pose moved by %g at %s" % (label, worst, where))
    gaze.mute = False
    rig.animation_data.nla_tracks.remove(gaze)
    worst, where = worst_difference(poses(scene, rig), unbaked, range(1, FRAMES + 1))
    check(worst <= TOLERANCE, "%s: with the gaze deleted the pose moved by %g at %s" % (label, worst, where))


def main():
    gazebake_blender.register()
    for head_mode in ("XYZ", "QUATERNION", "AXIS_ANGLE"):
        for key_into in ("TRACK", "ACTION"):
            for head_motion in ("REPLACE", "OVER"):
                bake_and_check(head_mode, key_into, head_motion)


main()
finish()
