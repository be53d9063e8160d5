"""Run inside Blender: a scene of two people and a ball, baked by the add-on.

    blender -b --factory-startup --python test_scene.py -- ADDON_DIR BAKER WORK_DIR

The viewer (camera Ann) and another person (camera Ben) stand before a rig;
a ball lies to the front right. Timeline markers say who speaks: Ann from
frame 1, Ben from frame 121, the character ("self") from 241, nobody from 361
(24 fps). Baked with the `attentive` personality, the eyes (evaluated through
the rig) look mostly at Ann while she speaks and at Ben while he does; the
baker got a scene of three targets and the three utterances. A speaking file
gives the same conversation as the markers. A target listed twice, and a paper
model with several targets, are refused and change nothing. Prints PASS and
exits 0 when all holds.
"""
import json
import os
import sys

import bpy
import mathutils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import ROOT, arguments, check, finish, head_bones, new_rig, new_scene  # noqa: E402

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402


def build_scene():
    scene = new_scene(480)
    rig = new_rig(scene, [ROOT] + head_bones())
    look = bpy.data.objects.new("LookTarget", None)
    look.location = (0, 0, 1.6)
    scene.collection.objects.link(look)
    people = {}
    for name, x in (("Ann", 0.55), ("Ben", -0.55)):  # Ann on the character's left (+X)
        camera = bpy.data.objects.new(name, bpy.data.cameras.new(name + "Data"))
        camera.location = (x, -1.4, 1.65)
        scene.collection.objects.link(camera)
        constraint = camera.constraints.new("TRACK_TO")
        constraint.target = look
        constraint.track_axis = "TRACK_NEGATIVE_Z"
        constraint.up_axis = "UP_Y"
        people[name] = camera
    ball = bpy.data.objects.new("Ball", None)
    scene.collection.objects.link(ball)
    for frame, x in ((1, -0.35), (200, -0.35), (230, -0.55), (480, -0.55)):
        ball.location = (x, -0.7, 1.0)
        ball.keyframe_insert("location", frame=frame)
    for frame, name in ((1, "Ann"), (121, "Ben"), (241, "self"), (361, "-"), (300, "CameraCut")):
        scene.timeline_markers.new(name, frame=frame)
    return scene, rig, people, ball


def refused(message_part):
    """Whether a bake is refused with an error that says `message_part`."""
    try:
        bpy.ops.gazebake.bake_gaze()
    except RuntimeError as error:
        if message_part in str(error):
            return True
        print("refused with: %s" % error)
    return False


def eye_axis(rig):
    pose_bone = rig.pose.bones["Eye.L"]
    return ((rig.matrix_world @ pose_bone.matrix).to_3x3() @ mathutils.Vector((0.0, 1.0, 0.0))).normalized()


def closer_share(scene, rig, people, frames, wanted, other):
    """Of these frames, the share in which the left eye points closer to `wanted` than to `other`."""
    closer = 0
    for frame in frames:
        scene.frame_set(frame)
        eye = rig.matrix_world @ rig.pose.bones["Eye.L"].head
        axis = eye_axis(rig)
        to = {n: (people[n].matrix_world.translation - eye).normalized() for n in (wanted, other)}
        closer += axis.angle(to[wanted]) < axis.angle(to[other])
    return closer / len(frames)


def main():
    gazebake_blender.register()
    scene, rig, people, ball = build_scene()
    s = scene.gazebake
    s.armature = rig
    s.viewer = people["Ann"]
    s.model = "attentive"
    s.seed = 4
    for obj, kind in ((people["Ben"], "PERSON"), (ball, "OBJECT")):
        item = s.targets.add()
        item.target, item.kind = obj, kind
    kept = os.path.join(WORK, "scene")
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
    check(result == {"FINISHED"}, "the scene bake returned %s" % result)
    with open(os.path.join(kept, "scene.json")) as f:
        request = json.load(f)
    check([t["id"] for t in request["targets"]] == ["Ann", "Ben", "Ball"], "targets %s" % request["targets"])
    check([t["kind"] for t in request["targets"]] == ["person", "person", "object"], "kinds")
    said = [(u["speaker"], u["t0"], u["t1"]) for u in request["conversation"]]
    check(said == [("Ann", 0.0, 5.0), ("Ben", 5.0, 10.0), ("self", 10.0, 15.0)], "conversation %s" % said)
    with open(os.path.join(kept, "track.json")) as f:
        track = json.load(f)
    check(track["version"] == 2 and "gaze_target" in track["frames"], "the track says not what the gaze is on")
    on_ann = closer_share(scene, rig, people, range(13, 121, 3), "Ann", "Ben")
    on_ben = closer_share(scene, rig, people, range(133, 241, 3), "Ben", "Ann")
    print("scene: the eyes nearer Ann %.2f of Ann's utterance, nearer Ben %.2f of Ben's" % (on_ann, on_ben))
    check(on_ann > 0.6, "while Ann speaks the eyes are nearer her only %.2f of the time" % on_ann)
    check(on_ben > 0.6, "while Ben speaks the eyes are nearer him only %.2f of the time" % on_ben)

    # The same conversation from a speaking file.
    path = os.path.join(WORK, "speaking.csv")
    with open(path, "w") as f:
        f.write("speaker,t0,t1\nAnn,0,5\nBen,5,10\nself,10,15\n")
    s.conversation, s.conversation_file = "FILE", path
    s.overwrite = True
    kept_file = os.path.join(WORK, "scene_file")
    result = bpy.ops.gazebake.bake_gaze(keep_files=kept_file)
    check(result == {"FINISHED"}, "the bake from a speaking file returned %s" % result)
    with open(os.path.join(kept_file, "scene.json")) as f:
        check(json.load(f)["conversation"] == request["conversation"], "the file's conversation differs")

    # Refused, changing nothing.
    actions = sorted(a.name for a in bpy.data.actions)
    twice = s.targets.add()
    twice.target = people["Ben"]
    check(refused("'Ben' is listed twice"), "a target listed twice was baked")
    s.targets.remove(len(s.targets) - 1)
    s.model = "paper"
    check(refused("looks at one viewer only"), "a paper model baked a scene")
    check(sorted(a.name for a in bpy.data.actions) == actions, "a refused bake changed the actions")

    finish()


main()
