"""Run inside Blender: who speaks when, from the sequencer's sound strips.

    blender -b --factory-startup --python test_speech_strips.py -- ADDON_DIR BAKER WORK_DIR

A scene of the viewer and another person, Ann, with Speaking: Sound Strips.
The sequencer holds a recording named after Ann (a voice-like buzz from 1.0
to 2.5 s of its file), placed to start one second into the bake, one named
"self" (the character, speaking from 2.8 to 4.0 s of its file) from the
first frame, cut by its strip to end at 3.5 s, and strips the bake must
leave alone: one named after nobody and a muted one named after the viewer.
The baker gets Ann's utterance at about 2.0-3.5 s and the character's at
2.8-3.5 s; a strip whose file is missing is refused, naming the file, and
changes nothing. Prints PASS and exits 0 when all holds.
"""
import json
import math
import os
import struct
import sys
import wave

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import ROOT, arguments, check, finish, head_bones, new_rig, new_scene  # noqa: E402

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402

RATE = 16000


def write_voice(path, seconds, spoken):
    """A 16-bit mono WAV of `seconds`, a buzz (150 Hz and its harmonics,
    swelling four times a second, like syllables) over [t0, t1) of `spoken`."""
    frames = bytearray()
    for i in range(int(seconds * RATE)):
        t = i / RATE
        value = 0.0
        if spoken[0] <= t < spoken[1]:
            swell = 0.6 + 0.4 * math.sin(2 * math.pi * 4 * t)
            value = 0.25 * swell * sum(math.sin(2 * math.pi * 150 * k * t) / k for k in range(1, 8))
        frames += struct.pack("<h", int(max(-1.0, min(1.0, value)) * 32767))
    with wave.open(path, "wb") as f:
        f.setnchannels(1)
        f.setsampwidth(2)
        f.setframerate(RATE)
        f.writeframes(bytes(frames))


def new_sound(editor, name, path, frame):
    strips = editor.strips if hasattr(editor, "strips") else editor.sequences
    return strips.new_sound(name, path, 1 + len(strips), frame)


def build_scene():
    scene = new_scene(144)
    rig = new_rig(scene, [ROOT] + head_bones())
    people = []
    for name, x in (("Viewer", 0.3), ("Ann", -0.5)):
        camera = bpy.data.objects.new(name, bpy.data.cameras.new(name + "Data"))
        camera.location = (x, -1.4, 1.65)
        camera.rotation_euler = (math.radians(90), 0, 0)
        scene.collection.objects.link(camera)
        people.append(camera)
    ann, me = os.path.join(WORK, "ann.wav"), os.path.join(WORK, "me.wav")
    write_voice(ann, 4.0, (1.0, 2.5))
    write_voice(me, 5.0, (2.8, 4.0))
    editor = scene.sequence_editor_create()
    new_sound(editor, "Ann", ann, 25)  # its sound starts 1 s (24 frames) into the bake
    mine = new_sound(editor, "self", me, 1)
    mine.frame_final_end = 1 + int(3.5 * 24)  # shown up to 3.5 s
    new_sound(editor, "Music", ann, 1)  # named after nobody
    new_sound(editor, "Viewer", me, 1).mute = True
    s = scene.gazebake
    s.armature, s.viewer, s.model, s.seed = rig, people[0], "attentive", 2
    s.left_eye, s.right_eye, s.head, s.neck = "Eye.L", "Eye.R", "Head", "Neck"
    s.targets.add().target = people[1]
    s.conversation = "SOUND"
    return scene


gazebake_blender.register()
scene = build_scene()
kept = os.path.join(WORK, "kept")
result = bpy.ops.gazebake.bake_gaze(keep_files=kept)
check(result == {"FINISHED"}, "bake returned %s" % result)
with open(os.path.join(kept, "scene.json")) as f:
    conversation = json.load(f)["conversation"]
print("conversation: %s" % conversation)
expected = [("Ann", 2.0, 3.5), ("self", 2.8, 3.5)]
check(len(conversation) == len(expected), "%d utterances, expected %d" % (len(conversation), len(expected)))
for got, (speaker, t0, t1) in zip(conversation, expected):
    check(got["speaker"] == speaker and abs(got["t0"] - t0) <= 0.03 and abs(got["t1"] - t1) <= 0.03,
          "utterance %s, expected %s %.2f-%.2f s" % (got, speaker, t0, t1))

# A strip whose file is missing: refused, naming it, nothing changed.
scene.gazebake.overwrite = True
actions = len(bpy.data.actions)
missing = os.path.join(WORK, "missing.wav")
os.rename(os.path.join(WORK, "ann.wav"), missing)
try:
    bpy.ops.gazebake.bake_gaze()
    check(False, "a missing recording was not refused")
except RuntimeError as error:
    check("ann.wav" in str(error), "the error does not name the recording: %s" % error)
check(len(bpy.data.actions) == actions, "a refused bake made an action")
finish()
