"""Run inside Blender: gaze laid over the user's (or mocap's) animation.

    blender -b --factory-startup --python test_gaze_over_animation.py -- ADDON_DIR BAKER WORK_DIR

The rig's own action sways the chest (+-12 degrees, Euler), leans the neck
and turns the head +-30 degrees (quaternions) over 240 frames; a camera
walks an arc in front as the viewer. Baked with Head: Over Your Animation
(the default, as the head is animated):
- the chest and neck play exactly the user's animation (within 1e-5);
- the head departs from the user's head by no more than the head law allows
  (its yaw limit, 76.4 degrees, plus its pitch limit, 30);
- the eyes rest on the fixated region of the viewer's face: p95 within 0.5
  degrees over the fixation frames within the eye range;
- the user's head turn still shows: the baked head's yaw follows the user's.
With natural, which turns the torso, the chest sway is kept as well. The
same scene with Head: Replace is the control: there the user's head turn
is gone (the head departs from it by more than 20 degrees somewhere).
Prints PASS and exits 0 when all holds.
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

FRAMES = 240
# The head law's limits (docs/model.md, "Head"): yaw 76.4 and pitch 30 degrees.
# Its turn is Ry(yaw) Rx(-pitch), whose angle is at most their sum: the most
# the gaze may add to the user's head.
YAW_LIMIT_DEG, PITCH_LIMIT_DEG = 76.4, 30.0


def build_scene():
    scene = new_scene(FRAMES)
    rig = new_rig(scene, [ROOT, ("Chest", (0, 0, 1.1), (0, 0, 1.45), "Root")] + head_bones("Chest"))
    chest, neck, head = (rig.pose.bones[n] for n in ("Chest", "Neck", "Head"))
    chest.rotation_mode, neck.rotation_mode, head.rotation_mode = "XYZ", "XYZ", "QUATERNION"
    for frame, sway, yaw in ((1, 0.0, 0.0), (60, 12.0, 30.0), (120, -12.0, -30.0), (180, 8.0, 20.0),
                             (240, 0.0, 0.0)):
        chest.rotation_euler = (0.0, math.radians(sway), 0.0)  # about the bone's own (upward) axis
        chest.keyframe_insert("rotation_euler", frame=frame)
        neck.rotation_euler = (math.radians(sway / 3), 0.0, 0.0)
        neck.keyframe_insert("rotation_euler", frame=frame)
        head.rotation_quaternion = mathutils.Quaternion((0, 1, 0), math.radians(yaw))
        head.keyframe_insert("rotation_quaternion", frame=frame)
    rig.animation_data.action.name = "Mocap"
    arc = [(frame, (1.3 * math.sin(math.radians(a)), -1.3 * math.cos(math.radians(a)), 1.65))
           for frame, a in ((1, -40.0), (120, 40.0), (240, -20.0))]
    camera = walking_viewer(scene, arc)
    return scene, rig, camera


def world_rotations(scene, rig, names):
    out = {}
    for frame in range(1, FRAMES + 1):
        scene.frame_set(frame)
        out[frame] = {n: (rig.matrix_world @ rig.pose.bones[n].matrix).to_quaternion() for n in names}
    return out


def head_yaw(rotation, rest):
    """The head's turn about the world's up axis from its rest forward (degrees)."""
    forward = rotation @ rest.inverted() @ mathutils.Vector((0, -1, 0))
    return math.degrees(math.atan2(forward.x, -forward.y))


def bake(scene, rig, camera, head_motion, name, model="paper"):
    s = scene.gazebake
    s.armature, s.viewer = rig, camera
    s.model, s.seed = model, 3
    s.head_motion = head_motion
    s.action_name, s.overwrite = name, True
    kept = os.path.join(WORK, name)
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "%s: bake returned %s" % (name, result))
    with open(os.path.join(kept, "track.json")) as f:
        return json.load(f)


def eye_errors(scene, rig, camera, track):
    errors = []
    fps = scene.render.fps
    rest = rig.data.bones["Head"].matrix_local.to_quaternion()
    for k, region in fixation_frames(track, fps):
        scene.frame_set(1 + k)
        target = camera.matrix_world @ mathutils.Vector(LAYOUT[region])
        head = (rig.matrix_world @ rig.pose.bones["Head"].matrix).to_quaternion()
        forward = head @ rest.inverted() @ mathutils.Vector((0, -1, 0))
        for eye in ("Eye.L", "Eye.R"):
            m = rig.matrix_world @ rig.pose.bones[eye].matrix
            wanted = (target - m.translation).normalized()
            if math.degrees(forward.angle(wanted)) > 19.0:
                continue  # near the eye range's edge the eyes stop short, by the model
            errors.append(math.degrees((m.to_3x3() @ mathutils.Vector((0, 1, 0))).angle(wanted)))
    return sorted(errors)


def main():
    gazebake_blender.register()
    scene, rig, camera = build_scene()
    unbaked = world_rotations(scene, rig, ("Chest", "Neck", "Head"))
    rest = rig.data.bones["Head"].matrix_local.to_quaternion()

    track = bake(scene, rig, camera, "OVER", "gaze_over")
    plan = gazebake_blender.plan.Plan(bpy.context, scene.gazebake)
    # paper does not turn the torso: the chest is the body's, not the gaze's.
    check(plan.layered and sorted(plan.animated) == ["Head", "Neck"],
          "over: layered %s, animated %s" % (plan.layered, plan.animated))
    baked = world_rotations(scene, rig, ("Chest", "Neck", "Head"))
    body = max(unbaked[f][n].rotation_difference(baked[f][n]).angle for f in baked for n in ("Chest", "Neck"))
    print("over: chest and neck within %.2g rad of the user's" % body)
    check(body <= 1e-5, "over: the chest or neck moved off the user's animation by %g rad" % body)
    departures = [math.degrees(unbaked[f]["Head"].rotation_difference(baked[f]["Head"]).angle) for f in baked]
    print("over: the head departs from the user's by at most %.2f degrees (frame %d)"
          % (max(departures), 1 + departures.index(max(departures))))
    check(max(departures) <= YAW_LIMIT_DEG + PITCH_LIMIT_DEG,
          "over: the head departs by %.2f degrees" % max(departures))
    user_yaw = [head_yaw(unbaked[f]["Head"], rest) for f in range(1, FRAMES + 1)]
    baked_yaw = [head_yaw(baked[f]["Head"], rest) for f in range(1, FRAMES + 1)]
    swing = max(baked_yaw) - min(baked_yaw)
    print("over: the head's yaw swings %.1f degrees (the user's %.1f)" % (swing, max(user_yaw) - min(user_yaw)))
    check(swing > 30.0, "over: the user's head turn is gone (yaw swings %.1f degrees)" % swing)
    errors = eye_errors(scene, rig, camera, track)
    p95 = errors[int(0.95 * (len(errors) - 1))] if errors else float("inf")
    print("over: %d eye frames, p95 %.4f degrees, worst %.4f" % (len(errors), p95, errors[-1] if errors else 0))
    check(len(errors) > 150, "over: too few fixation frames: %d" % len(errors))
    check(p95 <= 0.5, "over: the eyes miss the fixated region, p95 %.4f degrees" % p95)

    # natural turns the torso: over the user's animation the chest sway is
    # kept too (before: replaced, up to 40 degrees off).
    bake(scene, rig, camera, "OVER", "gaze_natural", model="natural")
    plan = gazebake_blender.plan.Plan(bpy.context, scene.gazebake)
    check(sorted(plan.animated) == ["Chest", "Head", "Neck"], "natural: animated %s" % plan.animated)
    natural = world_rotations(scene, rig, ("Chest", "Neck", "Head"))
    body = max(unbaked[f][n].rotation_difference(natural[f][n]).angle for f in natural for n in ("Chest", "Neck"))
    check(body <= 1e-5, "natural: the chest or neck moved off the user's animation by %g rad" % body)
    departure = max(math.degrees(unbaked[f]["Head"].rotation_difference(natural[f]["Head"]).angle) for f in natural)
    print("natural: chest and neck within %.2g rad; the head departs by at most %.2f degrees" % (body, departure))
    check(departure <= YAW_LIMIT_DEG + PITCH_LIMIT_DEG, "natural: the head departs by %.2f degrees" % departure)

    # The control: Replace drives the head alone, and the user's turn is lost.
    bake(scene, rig, camera, "REPLACE", "gaze_replace")
    replaced = world_rotations(scene, rig, ("Head",))
    lost = max(math.degrees(unbaked[f]["Head"].rotation_difference(replaced[f]["Head"]).angle) for f in replaced)
    print("replace: the head departs from the user's by up to %.2f degrees" % lost)
    check(lost > 20.0, "replace: the head still follows the user's (%.2f degrees at most)" % lost)


main()
finish()
