"""Run inside Blender: the gazebake add-on, headless, end to end.

    blender -b --factory-startup --python test_addon.py -- ADDON_DIR BAKER WORK_DIR

Builds a scene (an armature with neck, head and eye bones, a mesh with a Blink
shape key, a camera flying around the character), bakes, and checks: the
Action and its curves, that the evaluated eyes point at the camera's face region
at fixation frames, the blink keys, that other actions are untouched, that the
CLI given a viewer file made here from the camera bakes the add-on's track, and
that each error path reports and changes nothing. Prints PASS and exits 0 when all holds.
"""
import json
import math
import os
import subprocess
import sys

import bpy
import mathutils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import (ROOT, arguments, check, finish, fixation_frames, head_bones, new_rig,  # noqa: E402
                                 walking_viewer)

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402
from gazebake_blender import compat  # noqa: E402


def build_scene():
    # Inline, not new_scene(): test_addon_cancel.py and test_addon_undo.py run
    # this file in a UI session with this line replaced.
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 120
    scene.render.fps = 24
    rig = new_rig(scene, [ROOT] + head_bones() + [("Arm.L", (0.2, 0, 1.4), (0.5, 0, 1.4), "Root")])
    # The rig's own animation: an arm that waves (off the head's chain).
    arm = rig.pose.bones["Arm.L"]
    arm.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (30, 0.8), (60, -0.4), (120, 0.3)):
        arm.rotation_euler = (0.0, angle, 0.0)
        arm.keyframe_insert("rotation_euler", frame=frame)
    rig.animation_data.action.name = "RigAction"
    mesh = bpy.data.meshes.new("FaceMesh")
    mesh.from_pydata([(-0.1, -0.05, 1.5), (0.1, -0.05, 1.5), (0.1, -0.05, 1.7), (-0.1, -0.05, 1.7)], [],
                     [(0, 1, 2, 3)])
    face = bpy.data.objects.new("Face", mesh)
    scene.collection.objects.link(face)
    face.shape_key_add(name="Basis")
    face.shape_key_add(name="Blink")
    camera = walking_viewer(scene, ((1, (0, -1.2, 1.65)), (40, (0.9, -0.8, 1.7)), (80, (-0.7, -1.0, 1.6)),
                                    (120, (0, -1.3, 1.65))))
    prop = bpy.data.objects.new("Prop", None)
    scene.collection.objects.link(prop)
    prop.location = (1, 2, 3)
    prop.keyframe_insert("location", frame=1)
    prop.animation_data.action.name = "UserAction"
    return scene, rig, face, camera


def matrix_to_xyzw(r):
    """A rotation matrix (rows) as a unit quaternion [x, y, z, w], in doubles."""
    trace = r[0][0] + r[1][1] + r[2][2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s, 0.25 * s)
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        q = (0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s, (r[2][1] - r[1][2]) / s)
    elif r[1][1] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2])
        q = ((r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s, (r[0][2] - r[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1])
        q = ((r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s, (r[1][0] - r[0][1]) / s)
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def action_state(name):
    action = bpy.data.actions[name]
    return [(c.data_path, c.array_index, [tuple(k.co) for k in c.keyframe_points])
            for c in compat.fcurves(action)]


def user_action_state():
    return action_state("UserAction") + action_state("RigAction")


SAMPLED_FRAMES = (1, 17, 45, 77, 120)


def undriven_pose(scene, rig):
    """World matrices of the bones the bake does not drive, at sampled frames."""
    pose = []
    for frame in SAMPLED_FRAMES:
        scene.frame_set(frame)
        for name in ("Root", "Arm.L"):
            m = rig.matrix_world @ rig.pose.bones[name].matrix
            pose.append([m[i][j] for i in range(4) for j in range(4)])
    return pose


def same_pose(a, b):
    return len(a) == len(b) and all(abs(x - y) < 1e-6 for p, q in zip(a, b) for x, y in zip(p, q))


def main():
    gazebake_blender.register()
    scene, rig, face, camera = build_scene()
    s = scene.gazebake
    s.armature = rig
    check((s.left_eye, s.right_eye, s.head, s.neck) == ("Eye.L", "Eye.R", "Head", "Neck"),
          "guessed bones: %s" % [s.left_eye, s.right_eye, s.head, s.neck])
    s.blink_mesh = face
    check(s.blink_shape == "Blink", "guessed shape key: %s" % s.blink_shape)
    s.viewer = camera
    s.seed = 5
    # paper: its gaze holds the fixated point exactly (no microsaccades or
    # pursuit lag), which these checks measure to a fraction of a degree.
    s.model = "paper"
    before = user_action_state()
    pose_before = undriven_pose(scene, rig)

    # A viewer moved by keys alone is read from its F-curves: the same samples
    # as evaluating the scene frame by frame.
    keyed = bpy.data.objects.new("KeyedViewer", None)
    scene.collection.objects.link(keyed)
    for frame, location, rotation in ((1, (0, -1.2, 1.6), (1.5, 0, 0)), (50, (0.8, -1.0, 1.7), (1.4, 0.1, 0.6)),
                                      (120, (-0.5, -1.1, 1.6), (1.6, -0.1, -0.4))):
        keyed.location, keyed.rotation_euler = location, rotation
        keyed.keyframe_insert("location", frame=frame)
        keyed.keyframe_insert("rotation_euler", frame=frame)
    s.viewer = keyed
    plan = gazebake_blender.plan.Plan(bpy.context, s)
    list(gazebake_blender.sampling.sample(plan))
    fast = plan.viewer_samples
    list(gazebake_blender.sampling.sample(plan, evaluate_everything=True))
    slow = plan.viewer_samples
    scene.frame_set(1)
    difference = max(abs(a - b) for p, q in zip(fast, slow) for u, v in zip(p[1:], q[1:]) for a, b in zip(u, v))
    check(len(fast) == len(slow) == 120 and difference < 1e-6,
          "keyed viewer: F-curve samples differ from the evaluated scene by %g" % difference)
    s.viewer = camera

    # Every frame evaluated, so the request is the scene's own, frame by frame,
    # which the checks below compare with the camera and with the CLI's bake
    # (interpolated samples are tested in test_sampling.py).
    s.sample_every_frame = True
    kept = os.path.join(WORK, "kept")
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "bake returned %s" % result)
    action = bpy.data.actions.get("gaze")
    check(action is not None, "no action 'gaze'")
    frames = scene.frame_end - scene.frame_start + 1
    for bone in ("Eye.L", "Eye.R", "Head", "Neck"):
        curves = [c for c in compat.fcurves(action)
                  if c.data_path == 'pose.bones["%s"].rotation_quaternion' % bone]
        check(len(curves) == 4, "%s: %d rotation curves" % (bone, len(curves)))
    # Reduced keys: each bone's curves carry the frames the baker kept (fewer
    # than one per frame) and play within the rotation error of the track's
    # rotation on every frame and half frame (Blender blends the components).
    with open(os.path.join(kept, "track.json")) as f:
        bones = {b["name"]: b for b in json.load(f)["bones"]}
    worst_key_error = 0.0
    for bone in ("Eye.L", "Eye.R", "Head", "Neck"):
        curves = sorted((c for c in compat.fcurves(action)
                         if c.data_path == 'pose.bones["%s"].rotation_quaternion' % bone),
                        key=lambda c: c.array_index)
        kept_frames = bones[bone]["keys"]
        check(all(len(c.keyframe_points) == len(kept_frames) < frames for c in curves),
              "%s: %s keys, the baker kept %d of %d frames" %
              (bone, [len(c.keyframe_points) for c in curves], len(kept_frames), frames))
        dense = [mathutils.Quaternion((q[3], q[0], q[1], q[2])) for q in bones[bone]["rotation"]]
        for half in range(2 * (frames - 1) + 1):
            k, odd = divmod(half, 2)
            wanted = dense[k] if not odd else mathutils.Quaternion(
                [(a + b) / 2 for a, b in zip(dense[k], dense[k + 1])]).normalized()
            # Curve time: the strip starts at the scene's first frame.
            played = mathutils.Quaternion([c.evaluate(1 + k + 0.5 * odd) for c in curves]).normalized()
            angle = math.degrees(wanted.rotation_difference(played).angle)
            worst_key_error = max(worst_key_error, min(angle, 360.0 - angle))
    print("reduced keys: worst %.4f degrees off the track" % worst_key_error)
    check(worst_key_error <= s.max_error_deg + 1e-4,
          "reduced keys are %.4f degrees off the track" % worst_key_error)
    blink = bpy.data.actions.get("gaze_blink")
    check(blink is not None and compat.fcurves(blink)[0].data_path == 'key_blocks["Blink"].value',
          "no blink curve")
    keys_data = face.data.shape_keys.animation_data
    check(keys_data is not None and "gazebake" in keys_data.nla_tracks and
          keys_data.nla_tracks["gazebake"].strips[0].action == blink, "blink action not on the shape keys' gaze track")
    check(user_action_state() == before, "the user's other actions changed")
    # Nothing is lost: the rig's own action is still its active action, and the
    # gaze plays from its own NLA track above it.
    check(rig.animation_data.action == bpy.data.actions["RigAction"], "the rig's own action is no longer active")
    check("gazebake" in rig.animation_data.nla_tracks and
          rig.animation_data.nla_tracks["gazebake"].strips[0].action == action, "no gaze NLA track on the rig")
    check(same_pose(undriven_pose(scene, rig), pose_before), "bones the bake does not drive moved")

    # The evaluated eyes point at the camera's face region at fixation frames.
    with open(os.path.join(kept, "track.json")) as f:
        track = json.load(f)
    layout = {"PUP": (0, 0.06, 0.01), "PLE": (-0.032, 0, 0), "PRE": (0.032, 0, 0), "PN": (0, -0.04, -0.02),
              "PM": (0, -0.075, 0), "PDN": (0, -0.115, 0.01), "PFL": (-0.06, -0.04, 0.02), "PFR": (0.06, -0.04, 0.02)}
    fps = scene.render.fps
    worst, checked = 0.0, 0
    for k, region in fixation_frames(track, fps):
        scene.frame_set(scene.frame_start + k)
        cam = camera.matrix_world
        target = cam @ mathutils.Vector(layout[region])
        head = (rig.matrix_world @ rig.pose.bones["Head"].matrix).to_quaternion()
        # The head's forward now: its rest forward (-Y) turned by the head's delta.
        head_forward = head @ rig.data.bones["Head"].matrix_local.to_quaternion().inverted() @ mathutils.Vector((0, -1, 0))
        # Targets near or past the eye range (from between the eyes, or from
        # either eye) are not reachable by the eyes alone.
        between = 0.5 * ((rig.matrix_world @ rig.pose.bones["Eye.L"].matrix).translation +
                         (rig.matrix_world @ rig.pose.bones["Eye.R"].matrix).translation)
        if math.degrees(head_forward.angle(target - between)) > 19.5:
            continue
        for eye in ("Eye.L", "Eye.R"):
            m = rig.matrix_world @ rig.pose.bones[eye].matrix
            centre = m.translation
            wanted = (target - centre).normalized()
            if math.degrees(head_forward.angle(wanted)) > 19.5:
                continue
            direction = m.to_3x3() @ mathutils.Vector((0, 1, 0))  # eye bones point forward
            error = math.degrees(direction.angle(wanted))
            worst = max(worst, error)
            checked += 1
    print("aim: %d eye frames checked, worst %.4f degrees" % (checked, worst))
    check(checked > 100, "too few fixation frames checked: %d" % checked)
    check(worst < 0.2, "eyes miss the fixated region by up to %.4f degrees" % worst)

    # The CLI, given a viewer file made here from the camera (not the add-on's
    # request), bakes the add-on's track. The rule, written out: Blender's
    # (x, y, z) is gazebake's (x, z, -y), and an orientation R becomes C R,
    # C the 3x3 matrix of that change; times from the scene's first frame.
    C = ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0))
    keyframes = []
    for k in range(frames):
        scene.frame_set(scene.frame_start + k)
        m = camera.matrix_world
        r = [[sum(C[i][j] * m[j][c] for j in range(3)) for c in range(3)] for i in range(3)]
        for c in range(3):  # (no scale: the columns are unit length)
            n = math.sqrt(sum(r[i][c] ** 2 for i in range(3)))
            for i in range(3):
                r[i][c] /= n
        keyframes.append({"t": k / 24.0, "position": [m[0][3], m[2][3], -m[1][3]],
                          "rotation": matrix_to_xyzw(r)})
    scene.frame_set(scene.frame_start)
    own_viewer = os.path.join(WORK, "own_viewer.json")
    with open(own_viewer, "w") as f:
        json.dump({"keyframes": keyframes}, f)
    # The add-on's request says the same, to float32 (the scene's precision).
    with open(os.path.join(kept, "viewer.json")) as f:
        requested = json.load(f)["keyframes"]
    check(len(requested) == len(keyframes), "the add-on sampled %d frames of %d" % (len(requested), len(keyframes)))
    worst_pose = 0.0
    for a, b in zip(requested, keyframes):
        dot = abs(sum(x * y for x, y in zip(a["rotation"], b["rotation"])))
        worst_pose = max(worst_pose, abs(a["t"] - b["t"]), max(abs(x - y) for x, y in zip(a["position"], b["position"])),
                         math.degrees(2.0 * math.acos(min(1.0, dot))))
    print("viewer request: within %.2e of the camera sampled here" % worst_pose)
    check(worst_pose < 1e-4, "the add-on's viewer is %.2e off the camera" % worst_pose)
    cli_track = os.path.join(WORK, "cli_track.json")
    subprocess.run([BAKER, "bake", "--viewer", own_viewer, "--head",
                    os.path.join(kept, "head.json"), "--character-motion", os.path.join(kept, "motion.json"),
                    "--seed", "5", "--model", "paper", "--fps", "24.0", "--start", "0",
                    "--duration", repr((frames - 1) / 24.0), "--out", cli_track], check=True,
                   capture_output=True)
    with open(cli_track) as a, open(os.path.join(kept, "track.json")) as b:
        ours, theirs = json.load(a), json.load(b)
    # The same events (a pose a float32 apart moves no decision) and frames
    # within what that moves: 1e-4 degrees, 1e-6 of a blink.
    check([(e["type"], e.get("region")) for e in ours["events"]] ==
          [(e["type"], e.get("region")) for e in theirs["events"]], "the CLI's events differ from the add-on's")
    worst_time = max(abs(x["t0"] - y["t0"]) + abs(x["t1"] - y["t1"]) for x, y in zip(ours["events"], theirs["events"]))
    worst_angle = max(abs(x - y) for key in ("eye_yaw_deg", "eye_pitch_deg", "head_yaw_deg", "head_pitch_deg")
                      for x, y in zip(ours["frames"][key], theirs["frames"][key]))
    worst_blink = max(abs(x - y) for x, y in zip(ours["frames"]["blink"], theirs["frames"]["blink"]))
    print("CLI from the camera: events within %.2e s, angles %.2e deg, blink %.2e of the add-on's"
          % (worst_time, worst_angle, worst_blink))
    check(worst_time < 1e-4 and worst_angle < 1e-4 and worst_blink < 1e-6,
          "the CLI's track from the camera differs from the add-on's")

    # Error paths: each reports and changes nothing.
    def unchanged_after(setup, undo, label):
        names = sorted(a.name for a in bpy.data.actions)
        curves = len(compat.fcurves(bpy.data.actions["gaze"]))
        setup()
        try:
            outcome = bpy.ops.gazebake.bake_gaze()
        except RuntimeError as error:  # reports of type ERROR raise in background mode
            outcome = {"CANCELLED"}
            print("reported: %s" % error)
        undo()
        check(outcome == {"CANCELLED"}, "%s: bake returned %s" % (label, outcome))
        check(sorted(a.name for a in bpy.data.actions) == names, "%s: actions changed" % label)
        check(len(compat.fcurves(bpy.data.actions["gaze"])) == curves, "%s: the action changed" % label)

    unchanged_after(lambda: None, lambda: None, "existing action without overwrite")
    s.action_name = "gaze_two"
    unchanged_after(lambda: setattr(s, "left_eye", "Nope"), lambda: setattr(s, "left_eye", "Eye.L"), "missing bone")
    unchanged_after(lambda: setattr(s, "viewer", None), lambda: setattr(s, "viewer", camera), "no viewer")
    path = os.environ["PATH"]
    unchanged_after(lambda: os.environ.__setitem__("PATH", WORK), lambda: os.environ.__setitem__("PATH", path),
                    "no baker")
    s.model = "no-such-model"
    unchanged_after(lambda: None, lambda: None, "the baker's own error")
    s.model = "paper"
    s.use_scene_range, s.frame_start, s.frame_end = False, 50, 20
    unchanged_after(lambda: None, lambda: None, "a frame range outside what can be baked")
    s.use_scene_range = True
    unchanged_after(lambda: setattr(s, "viewer", rig), lambda: setattr(s, "viewer", camera),
                    "the character's own armature as the viewer")

    # Rebaking replaces only the previous gaze: one gaze track, the rig's action kept.
    s.action_name, s.overwrite = "gaze", True
    check(bpy.ops.gazebake.bake_gaze() == {"FINISHED"}, "the rebake failed")
    tracks = [t.name for t in rig.animation_data.nla_tracks]
    check(tracks == ["gazebake"], "NLA tracks after a rebake: %s" % tracks)
    check(rig.animation_data.action == bpy.data.actions["RigAction"], "a rebake lost the rig's action")
    check(same_pose(undriven_pose(scene, rig), pose_before), "a rebake moved bones it does not drive")

    # A user action that animates a driven bone is pushed down, not lost.
    head = rig.pose.bones["Head"]
    head.rotation_mode = "XYZ"
    head.keyframe_insert("rotation_euler", frame=1)  # into RigAction
    check(bpy.ops.gazebake.bake_gaze() == {"FINISHED"}, "the bake over a head action failed")
    tracks = [(t.name, [st.action.name for st in t.strips]) for t in rig.animation_data.nla_tracks]
    check(tracks == [("RigAction", ["RigAction"]), ("gazebake", ["gaze"])], "NLA tracks: %s" % tracks)
    check(rig.animation_data.action is None, "the pushed-down action is still active")
    check(same_pose(undriven_pose(scene, rig), pose_before), "the push-down moved bones the bake does not drive")

    # Save and reopen: every action is still there, with its users.
    saved = os.path.join(WORK, "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=saved)
    bpy.ops.wm.open_mainfile(filepath=saved)
    for name in ("RigAction", "UserAction", "gaze", "gaze_blink"):
        reopened = bpy.data.actions.get(name)
        check(reopened is not None and reopened.users >= 1, "after save and reopen: action %s lost" % name)
    check(same_pose(undriven_pose(bpy.context.scene, bpy.data.objects["Rig"]), pose_before),
          "after save and reopen the undriven bones moved")

    gazebake_blender.unregister()
    check(not hasattr(bpy.types.Scene, "gazebake"), "unregister left the settings")
    gazebake_blender.register()
    gazebake_blender.unregister()
    finish()


main()
