"""Run inside Blender: the add-on on Blender's own Rigify human, the metarig
and a rig generated from it, with no field filled by hand but the viewer.

    blender -b --factory-startup --python test_rigify.py -- ADDON_DIR BAKER WORK_DIR

Checks that the add-on finds every field (metarig: spine.006/spine.005 and the
eye bones, rotated; generated rig: the eye.L/eye.R aim targets, the ORG-eye
pivots, the head and neck controls), that at fixation frames each eye, as the
rig's own constraints evaluate it, points within 0.5 degrees of the fixated
face region, and that the head turns toward a viewer who walks behind.
Prints PASS and exits 0 when all holds.
"""
import json
import math
import os
import sys

import addon_utils
import bpy
import mathutils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import LAYOUT, arguments, check, finish, fixation_frames  # noqa: E402

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402
from gazebake_blender import compat  # noqa: E402


def build_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("rigify", default_set=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 240
    scene.render.fps = 24
    bpy.ops.object.armature_human_metarig_add()
    metarig = bpy.context.active_object
    bpy.ops.pose.rigify_generate()
    rig = next(o for o in bpy.data.objects if o.type == "ARMATURE" and o != metarig)
    bpy.ops.object.mode_set(mode="OBJECT")
    head_height = metarig.data.bones["spine.006"].head_local.z + 0.1
    target = bpy.data.objects.new("LookTarget", None)
    target.location = (0, 0, head_height)
    scene.collection.objects.link(target)
    camera = bpy.data.objects.new("ViewerCam", bpy.data.cameras.new("ViewerCamData"))
    scene.collection.objects.link(camera)
    # In front, to the side, behind (frames 130-170), and back to the front.
    for frame, angle in ((1, 0), (60, 0), (100, 70), (130, 160), (170, 200), (210, 300), (240, 360)):
        a = math.radians(angle)
        camera.location = (1.3 * math.sin(a), -1.3 * math.cos(a), head_height)
        camera.keyframe_insert("location", frame=frame)
    constraint = camera.constraints.new("TRACK_TO")
    constraint.target = target
    constraint.track_axis = "TRACK_NEGATIVE_Z"
    constraint.up_axis = "UP_Y"
    return scene, metarig, rig, camera


def aim_and_turn(scene, rig, camera, track, head_bone, eye_bones):
    """Worst eye error at fixation frames, eye frames checked, and the most the
    head turned while the viewer was behind."""
    fps = scene.render.fps
    worst, checked = 0.0, 0
    forward_rest = rig.matrix_world.to_quaternion() @ mathutils.Vector((0, -1, 0))
    head_rest = rig.data.bones[head_bone].matrix_local.to_quaternion()
    for k, region in fixation_frames(track, fps):
        scene.frame_set(scene.frame_start + k)
        target = camera.matrix_world @ mathutils.Vector(LAYOUT[region])
        head = rig.matrix_world.to_quaternion() @ rig.pose.bones[head_bone].matrix.to_quaternion()
        head_forward = head @ head_rest.inverted() @ rig.matrix_world.to_quaternion().inverted() @ forward_rest
        centres = [(rig.matrix_world @ rig.pose.bones[b].matrix).translation for b in eye_bones]
        between = 0.5 * (centres[0] + centres[1])
        if math.degrees(head_forward.angle(target - between)) > 19.0:
            continue
        for name, centre in zip(eye_bones, centres):
            wanted = (target - centre).normalized()
            if math.degrees(head_forward.angle(wanted)) > 19.0:
                continue
            m = rig.matrix_world @ rig.pose.bones[name].matrix
            direction = m.to_3x3() @ mathutils.Vector((0, 1, 0))
            worst = max(worst, math.degrees(direction.angle(wanted)))
            checked += 1
    turned = 0.0
    for frame in range(140, 161):
        scene.frame_set(frame)
        head = rig.pose.bones[head_bone].matrix.to_quaternion() @ head_rest.inverted()
        turned = max(turned, math.degrees(head.angle))
    return worst, checked, turned


def bake(scene, rig, camera, name):
    s = scene.gazebake
    if s.armature != rig:
        s.armature = rig
    s.viewer = camera
    s.seed = 4
    # paper: its gaze holds the fixated point exactly (no microsaccades or
    # pursuit lag), which these checks measure to a fraction of a degree.
    s.model = "paper"
    s.action_name = name
    kept = os.path.join(WORK, name)
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "%s: bake returned %s" % (name, result))
    with open(os.path.join(kept, "track.json")) as f:
        return json.load(f)


def eye_directions(scene, rig):
    """Each ORG eye's evaluated world axis at every frame and half frame."""
    directions = []
    for frame in range(scene.frame_start, scene.frame_end + 1):
        for subframe in (0.0, 0.5):
            if frame == scene.frame_end and subframe > 0.0:
                break
            scene.frame_set(frame, subframe=subframe)
            directions.append((frame + subframe, [
                (rig.matrix_world @ rig.pose.bones[b].matrix).to_3x3() @ mathutils.Vector((0, 1, 0))
                for b in ("ORG-eye.L", "ORG-eye.R")]))
    return directions


def location_keys(rig, bone, last_frame):
    """How many keys each location curve of `bone` has, in all and up to `last_frame`."""
    action = rig.animation_data.nla_tracks["gazebake"].strips[0].action
    curves = [c for c in compat.fcurves(action, rig) if c.data_path == 'pose.bones["%s"].location' % bone]
    check(len(curves) == 3, "%s: %d location curves" % (bone, len(curves)))
    return ([len(c.keyframe_points) for c in curves],
            [sum(1 for p in c.keyframe_points if p.co[0] <= last_frame) for c in curves])


def reduced_aim_targets(scene, rig, camera):
    """Reduced keys on the aim targets (and on the head and neck under them):
    the eyes, as the rig's constraints turn them, stay within the rotation
    error of the bake with a key on every frame, at every frame and half frame,
    with far fewer target keys."""
    s = scene.gazebake
    s.overwrite = True
    still_until = 60  # the camera stands still over frames 1-60
    s.reduce_keys = False
    bake(scene, rig, camera, "gaze_rig")
    dense = eye_directions(scene, rig)
    dense_keys, _ = location_keys(rig, "eye.L", still_until)
    s.reduce_keys = True
    bake(scene, rig, camera, "gaze_rig")
    reduced = eye_directions(scene, rig)
    reduced_keys, while_still = location_keys(rig, "eye.L", still_until)
    worst, where = 0.0, None
    for (frame, a), (_, b) in zip(dense, reduced):
        for eye in range(2):
            error = math.degrees(a[eye].angle(b[eye]))
            if error > worst:
                worst, where = error, (frame, ("left", "right")[eye])
    frames = scene.frame_end - scene.frame_start + 1
    print("aim targets, reduced keys: eye.L location keys %s of %s (%s of the %d frames the viewer stands "
          "still); eyes' worst error %.4f degrees at %s" % (reduced_keys, dense_keys, while_still, still_until,
                                                            worst, where))
    check(dense_keys == [frames] * 3, "a key on every frame: %s" % dense_keys)
    # A moving viewer moves the targets on most frames (VOR); a still one
    # leaves them held through each fixation.
    check(max(reduced_keys) < 0.9 * frames, "aim targets keep %s keys of %d frames" % (reduced_keys, frames))
    check(max(while_still) <= still_until / 2, "aim targets keep %s keys of the %d frames the viewer stands "
          "still" % (while_still, still_until))
    check(worst <= s.max_error_deg, "the eyes are %.4f degrees off the dense bake at %s (error %.3f)"
          % (worst, where, s.max_error_deg))


def main():
    gazebake_blender.register()
    scene, metarig, rig, camera = build_scene()
    s = scene.gazebake

    # The metarig: plain bones, rotated.
    s.armature = metarig
    check(s.detected_rig == "Rigify (metarig)", "metarig detected as '%s'" % s.detected_rig)
    check((s.mode, s.left_eye, s.right_eye, s.head, s.neck) == ("ROTATION", "eye.L", "eye.R", "spine.006", "spine.005"),
          "metarig fields: %s" % [s.mode, s.left_eye, s.right_eye, s.head, s.neck])
    track = bake(scene, metarig, camera, "gaze_metarig")
    worst, checked, turned = aim_and_turn(scene, metarig, camera, track, "spine.006", ("eye.L", "eye.R"))
    print("metarig: %d eye frames, worst %.4f degrees, head turned %.1f degrees behind" % (checked, worst, turned))
    check(checked > 100, "metarig: too few fixation frames checked: %d" % checked)
    check(worst < 0.5, "metarig: eyes miss the fixated region by up to %.4f degrees" % worst)
    check(turned > 30.0, "metarig: the head turned only %.1f degrees toward the viewer behind" % turned)

    # The generated rig: aim targets, through the rig's own constraints.
    # Picked straight after the metarig, as a user does: every guessed field
    # follows the new armature; one the user typed (here the neck) stays as typed.
    check(s.torso == "spine.003", "metarig torso: '%s'" % s.torso)
    s.neck = "spine.004"  # typed by the user
    s.armature = rig
    check(s.detected_rig == "Rigify (generated rig)", "generated rig detected as '%s'" % s.detected_rig)
    check((s.mode, s.left_eye, s.right_eye, s.left_eye_pivot, s.right_eye_pivot, s.head, s.neck) ==
          ("AIM", "eye.L", "eye.R", "ORG-eye.L", "ORG-eye.R", "head", "spine.004"),
          "generated rig fields: %s" % [s.mode, s.left_eye, s.right_eye, s.left_eye_pivot,
                                        s.right_eye_pivot, s.head, s.neck])
    check(s.torso == "chest", "generated rig torso: '%s'" % s.torso)
    # Back to the metarig and again to the rig: the guesses follow each time.
    s.neck = ""
    s.armature = metarig
    check((s.mode, s.left_eye, s.head, s.neck, s.left_eye_pivot) == ("ROTATION", "eye.L", "spine.006", "spine.005", ""),
          "metarig fields again: %s" % [s.mode, s.left_eye, s.head, s.neck, s.left_eye_pivot])
    s.armature = rig
    check((s.mode, s.head, s.neck, s.left_eye_pivot) == ("AIM", "head", "neck", "ORG-eye.L"),
          "generated rig fields again: %s" % [s.mode, s.head, s.neck, s.left_eye_pivot])
    track = bake(scene, rig, camera, "gaze_rig")
    worst, checked, turned = aim_and_turn(scene, rig, camera, track, "head", ("ORG-eye.L", "ORG-eye.R"))
    print("generated rig: %d eye frames, worst %.4f degrees, head turned %.1f degrees behind" % (checked, worst, turned))
    check(checked > 100, "generated rig: too few fixation frames checked: %d" % checked)
    check(worst < 0.5, "generated rig: eyes miss the fixated region by up to %.4f degrees" % worst)
    check(turned > 30.0, "generated rig: the head turned only %.1f degrees toward the viewer behind" % turned)
    reduced_aim_targets(scene, rig, camera)

    # Bone lids on the generated rig: pose the upper lids closed (each upper
    # control onto its lower partner), capture, bake, and watch the deforming
    # lid bone follow the blink through the rig's constraints.
    scene.frame_set(1)
    rig.animation_data.nla_tracks.remove(rig.animation_data.nla_tracks["gazebake"])
    bpy.context.view_layer.update()
    # How open the left eye is: the gap between the middle upper and lower
    # deforming lid bones (both follow the eye's own motion in Rigify).
    def gap():
        return (rig.pose.bones["DEF-lid.T.L.002"].matrix.translation -
                rig.pose.bones["DEF-lid.B.L.002"].matrix.translation).length

    open_gap = gap()
    pairs = []
    for side in ("L", "R"):
        pairs += [("lid.T.%s.001" % side, "lid.B.%s.003" % side), ("lid.T.%s.002" % side, "lid.B.%s.002" % side),
                  ("lid.T.%s.003" % side, "lid.B.%s.001" % side)]
    for pose_bone in rig.pose.bones:
        compat.set_selected(pose_bone, False)
    for upper, lower in pairs:
        matrix = rig.pose.bones[upper].matrix.copy()
        matrix.translation = rig.pose.bones[lower].matrix.translation
        rig.pose.bones[upper].matrix = matrix
        bpy.context.view_layer.update()
        compat.set_selected(rig.pose.bones[upper], True)
    closed_gap = gap()
    check(bpy.ops.gazebake.capture_lids() == {"FINISHED"}, "capturing the closed lids failed")
    check(len(s.lid_bones) == 6 and s.use_lid_bones, "captured %d lid bones" % len(s.lid_bones))
    captured = [(b.name, tuple(b.location), tuple(b.rotation), tuple(b.scale)) for b in s.lid_bones]
    # The same closed pose from an action (a pose library pose, say) at frame 12.
    closed_action = bpy.data.actions.new("LidsClosed")
    with compat.keying(rig, closed_action):
        for upper, _ in pairs:
            pose_bone = rig.pose.bones[upper]
            pose_bone.rotation_mode = "QUATERNION"
            for prop, count in (("location", 3), ("rotation_quaternion", 4), ("scale", 3)):
                for index in range(count):
                    curve = compat.ensure_fcurve(closed_action, rig, 'pose.bones["%s"].%s' % (upper, prop), index)
                    curve.keyframe_points.insert(12, getattr(pose_bone, prop)[index])
    s.lid_bones.clear()
    s.lid_action, s.lid_frame = closed_action, 12
    check(bpy.ops.gazebake.capture_lids_from_action() == {"FINISHED"}, "capturing the lids from an action failed")
    from_action = [(b.name, tuple(b.location), tuple(b.rotation), tuple(b.scale)) for b in s.lid_bones]
    same = len(from_action) == len(captured) and all(
        a[0] == b[0] and all(abs(x - y) < 1e-5 for u, v in zip(a[1:], b[1:]) for x, y in zip(u, v))
        for a, b in zip(sorted(from_action), sorted(captured)))
    check(same, "the closed lids from the action differ from the captured pose")
    for upper, _ in pairs:  # the user opens the lids again
        rig.pose.bones[upper].matrix_basis = mathutils.Matrix.Identity(4)
    s.overwrite = True
    check(s.torso == "chest", "generated rig torso: '%s'" % s.torso)
    track = bake(scene, rig, camera, "gaze_rig")
    blink = track["frames"]["blink"]
    travel = open_gap - closed_gap
    worst = 0.0
    closed_blinks = 0
    for event in track["events"]:
        if event["type"] != "blink" or event.get("truncated"):
            continue
        frames = [k for k in range(len(blink)) if event["t0"] * 24 <= k <= event["t1"] * 24]
        peak = max(frames, key=lambda k: blink[k])
        scene.frame_set(scene.frame_start + peak)
        # The lids close as far as the blink curve does at that frame (at 24 fps a
        # frame may miss the 30 ms closed phase).
        expected = open_gap - blink[peak] * travel
        worst = max(worst, abs(gap() - expected))
        closed_blinks += gap() < open_gap - 0.6 * travel
    for k in range(0, len(blink), 7):
        if blink[k] == 0.0:
            scene.frame_set(scene.frame_start + k)
            worst = max(worst, abs(gap() - open_gap))
    blinks = sum(1 for e in track["events"] if e["type"] == "blink" and not e.get("truncated"))
    print("lids: gap %.1f mm open, %.1f mm closed; %d of %d blinks close them; worst %.2f mm off"
          % (1000 * open_gap, 1000 * closed_gap, closed_blinks, blinks, 1000 * worst))
    check(travel > 0.005, "the closed pose does not close the lids (%.4f m)" % travel)
    check(blinks > 0 and closed_blinks == blinks, "the lids close in %d of %d blinks" % (closed_blinks, blinks))
    check(worst < 0.15 * travel, "the lids are %.2f mm off the blink curve" % (1000 * worst))

    # The generated rig with its own animation: the chest control twists 20
    # degrees and the armature walks, so the body is sampled and the targets
    # placed through the evaluated rig frame by frame (no probed shortcut).
    chest = rig.pose.bones["chest"]
    chest.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (80, 20.0), (160, -10.0), (240, 5.0)):
        chest.rotation_euler = (0.0, math.radians(angle), 0.0)
        chest.keyframe_insert("rotation_euler", frame=frame)
    for frame, x in ((1, 0.0), (240, 0.5)):
        rig.location = (x, 0.0, 0.0)
        rig.keyframe_insert("location", frame=frame)
    check(s.torso == "chest", "generated rig torso: '%s'" % s.torso)
    track = bake(scene, rig, camera, "gaze_rig")
    worst, checked, turned = aim_and_turn(scene, rig, camera, track, "head", ("ORG-eye.L", "ORG-eye.R"))
    print("animated generated rig: %d eye frames, worst %.4f degrees, head turned %.1f degrees behind"
          % (checked, worst, turned))
    check(checked > 100, "animated generated rig: too few fixation frames checked: %d" % checked)
    check(worst < 0.5, "animated generated rig: eyes miss the fixated region by up to %.4f degrees" % worst)
    check(rig.animation_data.action is not None and rig.animation_data.action.users >= 1,
          "the rig's own action is gone after the bake")

    # The user turns the generated rig's head control +-30 degrees too: the
    # gaze goes over that animation (Head: Over Your Animation, the default),
    # the eye targets placed from the head as it then plays.
    head = rig.pose.bones["head"]
    head.rotation_mode = "QUATERNION"
    for frame, yaw in ((1, 0.0), (90, 30.0), (180, -30.0), (240, 0.0)):
        head.rotation_quaternion = mathutils.Quaternion((0, 1, 0), math.radians(yaw))
        head.keyframe_insert("rotation_quaternion", frame=frame)
    rig.animation_data.nla_tracks["gazebake"].mute = True
    users = {}
    for frame in range(1, 241):
        scene.frame_set(frame)
        users[frame] = rig.pose.bones["head"].matrix.to_quaternion()
    track = bake(scene, rig, camera, "gaze_over")
    check(gazebake_blender.plan.Plan(bpy.context, s).animated == ["head"],
          "over the head turn: animated %s" % gazebake_blender.plan.Plan(bpy.context, s).animated)
    worst, checked, _ = aim_and_turn(scene, rig, camera, track, "head", ("ORG-eye.L", "ORG-eye.R"))
    departure = 0.0
    for frame in range(1, 241):
        scene.frame_set(frame)
        departure = max(departure, math.degrees(users[frame].rotation_difference(
            rig.pose.bones["head"].matrix.to_quaternion()).angle))
    print("generated rig over the user's head turn: %d eye frames, worst %.4f degrees; the head departs "
          "from the user's by at most %.2f degrees" % (checked, worst, departure))
    check(checked > 100, "over the head turn: too few fixation frames checked: %d" % checked)
    check(worst < 0.5, "over the head turn: eyes miss the fixated region by up to %.4f degrees" % worst)
    check(departure <= 76.4 + 30.0, "over the head turn: the head departs by %.2f degrees" % departure)


main()
finish()
