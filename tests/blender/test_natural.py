"""Run inside Blender: the natural preset's torso and lid channels, headless.

    blender -b --factory-startup --python test_natural.py -- ADDON_DIR BAKER WORK_DIR

A rig with a chest (Root > Chest > Neck > Head > eyes) and a face mesh with
Blink, LidsUp and LidsDown shape keys; a camera that walks from in front of the
character to 130 degrees around it. Baked with `natural`, the chest turns by
the track's torso yaw, the evaluated head faces where the track says (the
chest, neck and head keys together), and the lid shape keys follow the track's
lid offsets. Baked with `paper`, the chest is left alone. Prints PASS and exits
0 when all holds.
"""
import json
import math
import os
import sys

import bpy
import mathutils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import ROOT, arguments, check, finish, head_bones, new_rig, new_scene  # noqa: E402

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402
from gazebake_blender import compat  # noqa: E402


def build_scene():
    scene = new_scene(240)
    rig = new_rig(scene, [ROOT, ("Chest", (0, 0, 1.2), (0, 0, 1.45), "Root")] + head_bones("Chest"))
    mesh = bpy.data.meshes.new("FaceMesh")
    mesh.from_pydata([(-0.1, -0.05, 1.5), (0.1, -0.05, 1.5), (0.1, -0.05, 1.7), (-0.1, -0.05, 1.7)], [],
                     [(0, 1, 2, 3)])
    face = bpy.data.objects.new("Face", mesh)
    scene.collection.objects.link(face)
    for name in ("Basis", "Blink", "LidsUp", "LidsDown"):
        face.shape_key_add(name=name)
    target = bpy.data.objects.new("LookTarget", None)
    target.location = (0, 0, 1.6)
    scene.collection.objects.link(target)
    camera = bpy.data.objects.new("ViewerCam", bpy.data.cameras.new("ViewerCamData"))
    scene.collection.objects.link(camera)
    # From in front (-Y) round to the character's left (+X) and behind it.
    for frame, degrees, height in ((1, 0, 1.65), (60, 40, 1.9), (120, 90, 1.4), (180, 130, 1.65), (240, 130, 1.65)):
        a = math.radians(degrees)
        camera.location = (1.2 * math.sin(a), -1.2 * math.cos(a), height)
        camera.keyframe_insert("location", frame=frame)
    constraint = camera.constraints.new("TRACK_TO")
    constraint.target = target
    constraint.track_axis = "TRACK_NEGATIVE_Z"
    constraint.up_axis = "UP_Y"
    return scene, rig, face, camera


def head_yaw_deg(rig):
    """The evaluated head's yaw from the character's forward (-Y), + toward its left (+X)."""
    pose_bone = rig.pose.bones["Head"]
    forward_local = pose_bone.bone.matrix_local.to_3x3().inverted() @ mathutils.Vector((0.0, -1.0, 0.0))
    forward = (rig.matrix_world @ pose_bone.matrix).to_3x3() @ forward_local
    return math.degrees(math.atan2(forward.x, -forward.y))


def chest_yaw_deg(rig):
    matrix = (rig.matrix_world @ rig.pose.bones["Chest"].matrix).to_3x3()
    rest = rig.pose.bones["Chest"].bone.matrix_local.to_3x3()
    forward = (matrix @ rest.inverted()) @ mathutils.Vector((0.0, -1.0, 0.0))
    return math.degrees(math.atan2(forward.x, -forward.y))


def curves_on(action, prefix):
    return [c for c in compat.fcurves(action) if c.data_path.startswith(prefix)]


def main():
    gazebake_blender.register()
    scene, rig, face, camera = build_scene()
    s = scene.gazebake
    s.armature = rig
    s.torso = "Chest"
    s.blink_mesh = face
    s.lid_up_shape, s.lid_down_shape = "LidsUp", "LidsDown"
    s.viewer = camera
    s.model = "natural"
    s.seed = 2
    kept = os.path.join(WORK, "natural")
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "natural bake returned %s" % result)
    with open(os.path.join(kept, "track.json")) as f:
        frames = json.load(f)["frames"]
    check("torso_yaw_deg" in frames and "lid_pitch_deg" in frames, "the track has no torso or lid channel")
    action = bpy.data.actions["gaze"]
    check(len(curves_on(action, 'pose.bones["Chest"].rotation_quaternion')) == 4, "the chest is not keyed")
    worst_chest, worst_head, widest = 0.0, 0.0, 0.0
    for k in range(0, len(frames["t"]), 5):
        scene.frame_set(scene.frame_start + k)
        worst_chest = max(worst_chest, abs(chest_yaw_deg(rig) - frames["torso_yaw_deg"][k]))
        worst_head = max(worst_head, abs(head_yaw_deg(rig) - frames["head_yaw_deg"][k]))
        widest = max(widest, abs(frames["torso_yaw_deg"][k]))
    print("natural: chest within %.4f deg of the torso channel, head within %.4f deg, torso up to %.1f deg"
          % (worst_chest, worst_head, widest))
    check(widest > 20.0, "the torso never turned (%.1f deg)" % widest)
    check(worst_chest < 0.05, "the chest is %.3f deg off the track's torso yaw" % worst_chest)
    check(worst_head < 0.05, "the head is %.3f deg off the track's head yaw" % worst_head)
    blink = bpy.data.actions["gaze_blink"]
    # The rule written out here, not taken from the add-on (docs/characters.md,
    # lid_up / lid_down): the lids' offset up (down) over the range, within [0, 1].
    up = [min(max(v / s.lid_range_deg, 0.0), 1.0) for v in frames["lid_pitch_deg"]]
    down = [min(max(-v / s.lid_range_deg, 0.0), 1.0) for v in frames["lid_pitch_deg"]]
    for name, wanted in (("LidsUp", up), ("LidsDown", down)):
        curves = curves_on(blink, 'key_blocks["%s"].value' % name)
        check(len(curves) == 1, "no %s curve" % name)
        if curves:
            got = [curves[0].evaluate(scene.frame_start + k) for k in range(len(wanted))]
            worst = max(abs(a - b) for a, b in zip(got, wanted))
            # Reduced keys: within the weight error (holds exact).
            check(worst <= s.max_weight_error + 1e-6, "%s is %.5f off the lid offsets" % (name, worst))
            check(max(wanted) - min(wanted) > 0.05, "%s does not move" % name)

    # The paper's torso does not turn: the chest stays the user's.
    s.model = "paper"
    s.overwrite = True
    result = bpy.ops.gazebake.bake_gaze()
    check(result == {"FINISHED"}, "paper bake returned %s" % result)
    action = bpy.data.actions["gaze"]
    check(not curves_on(action, 'pose.bones["Chest"]'), "a paper bake keyed the chest")
    check(len(curves_on(action, 'pose.bones["Head"].rotation_quaternion')) == 4, "a paper bake left the head")
    blink = bpy.data.actions["gaze_blink"]
    check(not curves_on(blink, 'key_blocks["LidsUp"]'), "a paper bake keyed the lids")

    finish()


main()
