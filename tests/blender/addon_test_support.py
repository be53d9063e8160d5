"""What the add-on's test scripts share (imported from their own folder):
their arguments (the add-on made importable, the baker put on PATH), checks
and the ending the C++ tests read, the default face layout, and the small
rigs and the walking viewer they build."""
import math
import os
import sys

import bpy


def arguments():
    """ADDON_DIR, BAKER and WORK_DIR, as given after `--`."""
    args = sys.argv[sys.argv.index("--") + 1:]
    addon_dir, baker, work = args[0], args[1], args[2]
    sys.path.insert(0, addon_dir)
    os.environ["PATH"] = os.path.dirname(baker) + os.pathsep + os.environ.get("PATH", "")
    return addon_dir, baker, work


FAILURES = []


def check(condition, message):
    if not condition:
        FAILURES.append(message)
        print("FAIL: " + message)


def finish():
    """Exits: 0 and PASS on a line of its own when every check held, else 1."""
    if FAILURES:
        print("FAILED: %d" % len(FAILURES))
        sys.stdout.flush()
        sys.exit(1)
    print("\nPASS")
    sys.stdout.flush()
    sys.exit(0)


# gazebake's default face layout (metres, the viewer's head frame: +X right, +Y up, -Z ahead).
LAYOUT = {"PUP": (0, 0.06, 0.01), "PLE": (-0.032, 0, 0), "PRE": (0.032, 0, 0), "PN": (0, -0.04, -0.02),
          "PM": (0, -0.075, 0), "PDN": (0, -0.115, 0.01), "PFL": (-0.06, -0.04, 0.02),
          "PFR": (0.06, -0.04, 0.02)}


def new_scene(frame_end, fps=24):
    """An empty scene of frames 1..frame_end."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, frame_end
    scene.render.fps = fps
    return scene


ROOT = ("Root", (0, 0, 0), (0, 0, 1.0), None)


def head_bones(neck_parent="Root"):
    """Neck, head and eyes of the small test character (it faces -Y)."""
    return [("Neck", (0, 0, 1.45), (0, 0, 1.52), neck_parent),
            ("Head", (0, 0, 1.52), (0, 0, 1.75), "Neck"),
            ("Eye.L", (0.032, -0.07, 1.60), (0.032, -0.09, 1.60), "Head"),
            ("Eye.R", (-0.032, -0.07, 1.60), (-0.032, -0.09, 1.60), "Head")]


def new_rig(scene, bones, name="Rig", data_name="RigData"):
    """An armature of `bones` ((name, head, tail, parent or None), parents
    first), linked to the scene and active; left in object mode."""
    data = bpy.data.armatures.new(data_name)
    rig = bpy.data.objects.new(name, data)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    for bone_name, head, tail, parent in bones:
        bone = data.edit_bones.new(bone_name)
        bone.head, bone.tail = head, tail
        if parent:
            bone.parent = data.edit_bones[parent]
    bpy.ops.object.mode_set(mode="OBJECT")
    return rig


def walking_viewer(scene, keys, look_at=(0, 0, 1.6)):
    """The viewer most tests use: a camera ("ViewerCam") keyed by location at
    `keys` ((frame, location), ...) and aimed by a Track To constraint at an
    empty ("LookTarget") at `look_at`, as a person walking around the character."""
    target = bpy.data.objects.new("LookTarget", None)
    target.location = look_at
    scene.collection.objects.link(target)
    camera = bpy.data.objects.new("ViewerCam", bpy.data.cameras.new("ViewerCamData"))
    scene.collection.objects.link(camera)
    for frame, location in keys:
        camera.location = location
        camera.keyframe_insert("location", frame=frame)
    constraint = camera.constraints.new("TRACK_TO")
    constraint.target = target
    constraint.track_axis = "TRACK_NEGATIVE_Z"
    constraint.up_axis = "UP_Y"
    return camera


def fixation_frames(track, fps):
    """(k, region) for each whole frame k (from the bake's first) inside each
    fixation of the baker's track that is not truncated by the bake's ends."""
    for event in track["events"]:
        if event["type"] != "fixation" or event.get("truncated"):
            continue
        for k in range(math.ceil(event["t0"] * fps - 1e-9), math.floor(event["t1"] * fps + 1e-9) + 1):
            yield k, event["region"]
