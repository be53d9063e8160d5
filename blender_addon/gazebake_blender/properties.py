"""The settings of a bake, stored on the scene."""
import json

import bpy

from . import core


def _is_armature(_self, obj):
    return obj.type == "ARMATURE"


def _is_mesh(_self, obj):
    return obj.type == "MESH" and obj.data.shape_keys is not None


# The fields a rig's detection fills (pivots for aim rigs, and the eyes' mode).
_GUESSED_FIELDS = core.BONE_KEYS + ("left_eye_pivot", "right_eye_pivot", "mode")


def _guess_bones(self, _context):
    """Fills the bone fields from the armature's names. Another armature
    refreshes every field the last guess filled (and clears those it cannot
    fill now); a field the user typed or changed stays as it is."""
    try:
        previous = json.loads(self.guessed) if self.guessed else {}
    except ValueError:
        previous = {}
    found = core.detect_rig([b.name for b in self.armature.data.bones]) if self.armature is not None else None
    guesses = {}
    if found is not None:
        guesses = {key: found[key] for key in core.BONE_KEYS}
        guesses["mode"] = "AIM" if found["mode"] == "aim" else "ROTATION"
        pivots = found["eye_bones"] if found["mode"] == "aim" and len(found["eye_bones"]) == 2 else ("", "")
        guesses["left_eye_pivot"], guesses["right_eye_pivot"] = pivots
    defaults = {"mode": "ROTATION"}
    filled = {}
    for key in _GUESSED_FIELDS:
        now = getattr(self, key)
        untouched = now == defaults.get(key, "") or (key in previous and now == previous[key])
        wanted = guesses.get(key, defaults.get(key, ""))
        if untouched:
            if now != wanted:
                setattr(self, key, wanted)
            if wanted != defaults.get(key, ""):
                filled[key] = wanted
    self.guessed = json.dumps(filled, sort_keys=True)
    if found is None:
        self.detected_rig, self.detected_note = "", ""
        return
    self.detected_rig = found["rig"] or ("bone names" if any(found[k] for k in ("left_eye", "head")) else "")
    self.detected_note = found["note"]


def _guess_shape(self, _context):
    if self.blink_mesh is None or self.blink_mesh.data.shape_keys is None:
        return
    if not self.blink_shape:
        self.blink_shape = core.guess_blink_shape([k.name for k in self.blink_mesh.data.shape_keys.key_blocks])


class GazebakeLidBone(bpy.types.PropertyGroup):
    """A lid bone and its closed pose (its basis when the lids were posed closed)."""
    location: bpy.props.FloatVectorProperty(size=3)
    rotation: bpy.props.FloatVectorProperty(size=4, default=(1.0, 0.0, 0.0, 0.0))
    scale: bpy.props.FloatVectorProperty(size=3, default=(1.0, 1.0, 1.0))


class GazebakeTarget(bpy.types.PropertyGroup):
    """Another person or thing the character may look at (a scene, with the viewer first)."""
    target: bpy.props.PointerProperty(name="Object", type=bpy.types.Object,
                                      description="A person's head (a camera, an empty) or an object")
    kind: bpy.props.EnumProperty(
        name="Kind", default="PERSON",
        items=(("PERSON", "Person", "A face the character looks at, with its regions, like the viewer's"),
               ("OBJECT", "Object", "A point that draws glances by its salience, and when it starts to move")))
    salience: bpy.props.FloatProperty(name="Salience", default=1.0, min=0.0, max=100.0,
                                      description="How strongly an object draws glances")


class GazebakeSettings(bpy.types.PropertyGroup):
    armature: bpy.props.PointerProperty(name="Armature", type=bpy.types.Object, poll=_is_armature,
                                        update=_guess_bones)
    mode: bpy.props.EnumProperty(
        name="Eyes", default="ROTATION",
        items=(("ROTATION", "Rotate Eye Bones", "Rotation keys on the eye bones"),
               ("AIM", "Place Aim Targets", "Location keys on the eye targets the rig's eyes aim at "
                "(Rigify's eye.L/eye.R, Auto-Rig Pro's c_eye_target), placed at the gaze point")))
    left_eye: bpy.props.StringProperty(name="Left Eye", description="The left eye bone, or its aim target")
    right_eye: bpy.props.StringProperty(name="Right Eye", description="The right eye bone, or its aim target")
    left_eye_pivot: bpy.props.StringProperty(
        name="Left Eye Pivot", description="Aim targets: the bone the left target turns (its head is the eye centre)")
    right_eye_pivot: bpy.props.StringProperty(
        name="Right Eye Pivot", description="Aim targets: the bone the right target turns (its head is the eye centre)")
    # What the last guess filled (JSON: field -> value): those fields follow
    # the next armature; the others are the user's.
    guessed: bpy.props.StringProperty(name="Guessed Fields", default="", options={"HIDDEN"})
    detected_rig: bpy.props.StringProperty(name="Detected Rig", default="")
    detected_note: bpy.props.StringProperty(name="Detected Note", default="")
    head: bpy.props.StringProperty(name="Head")
    neck: bpy.props.StringProperty(name="Neck", description="Optional")
    torso: bpy.props.StringProperty(
        name="Torso", description="Optional: the chest bone, turned by models whose torso turns (natural)")
    head_motion: bpy.props.EnumProperty(
        name="Head Motion", default="OVER",
        items=(("OVER", "Over Your Animation",
                "Where you (or mocap) animate the head, neck or torso, keep that motion and add only the head "
                "turn the gaze needs, on the head bone (the eyes on top); otherwise as Replace"),
               ("REPLACE", "Replace", "The gaze drives the head, neck and torso, replacing their animation "
                "over the baked range")))
    neck_share: bpy.props.FloatProperty(name="Neck Share", default=0.3, min=0.0, max=1.0,
                                        description="Part of the head's rotation the neck takes")
    blink_mesh: bpy.props.PointerProperty(name="Blink Mesh", type=bpy.types.Object, poll=_is_mesh,
                                          update=_guess_shape)
    blink_shape: bpy.props.StringProperty(name="Blink Shape Key")
    lid_up_shape: bpy.props.StringProperty(
        name="Lids Up Shape Key", description="Optional: raises the upper lids, for models whose lids follow the eyes")
    lid_down_shape: bpy.props.StringProperty(
        name="Lids Down Shape Key", description="Optional: lowers the upper lids, for models whose lids follow the eyes")
    lid_range_deg: bpy.props.FloatProperty(
        name="Lid Range", default=20.0, min=1.0, max=90.0,
        description="The lids' offset (degrees) at which those shape keys are full")
    use_lid_bones: bpy.props.BoolProperty(
        name="Blink With Lid Bones", default=False,
        description="Blink by blending the lid bones from their rest pose to the closed pose captured for them")
    lid_bones: bpy.props.CollectionProperty(type=GazebakeLidBone)
    lid_action: bpy.props.PointerProperty(
        name="Closed Lids Action", type=bpy.types.Action,
        description="An action (a pose library pose, say) that holds the closed lids")
    lid_frame: bpy.props.IntProperty(name="Frame", default=1, description="The frame of that action")
    viewer: bpy.props.PointerProperty(name="Viewer", type=bpy.types.Object,
                                      description="The viewer's head: a camera, an empty or an armature")
    viewer_bone: bpy.props.StringProperty(name="Viewer Bone", description="When the viewer is an armature")
    targets: bpy.props.CollectionProperty(type=GazebakeTarget)
    targets_index: bpy.props.IntProperty(name="Target", default=0)
    conversation: bpy.props.EnumProperty(
        name="Speaking", default="MARKERS",
        items=(("MARKERS", "Timeline Markers", "A marker named after the viewer, a target or 'self' starts "
                "their utterance, until the next such marker or one named '-'"),
               ("FILE", "Text File", "A CSV file: speaker,t0,t1 (seconds from the first frame)"),
               ("SOUND", "Sound Strips", "The sequencer's sound strips named after the viewer, a target or "
                "'self': who speaks when is detected from each recording"),
               ("NONE", "Nobody Speaks", "No conversation")))
    conversation_file: bpy.props.StringProperty(name="Speaking File", subtype="FILE_PATH")
    model: bpy.props.StringProperty(name="Model", default="",
                                    description="A preset (natural, paper, simple, face-tracking, random; "
                                    "for scenes attentive, shy, confident, distracted, tired) or a model file; "
                                    "empty: natural, or attentive with other targets (a scene)")
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    use_scene_range: bpy.props.BoolProperty(name="Scene Frame Range", default=True)
    frame_start: bpy.props.IntProperty(name="Start", default=1)
    frame_end: bpy.props.IntProperty(name="End", default=250)
    sample_every_frame: bpy.props.BoolProperty(
        name="Sample Every Frame", default=False,
        description="Evaluate the scene on every frame, for rigs whose pose depends on the order frames "
        "play in (physics, simulations, frame handlers). Off: the scene is evaluated at some frames and "
        "the rest interpolated, where checks show it is within half the Max Rotation Error (0.01 degrees "
        "without Reduce Keys)")
    key_into: bpy.props.EnumProperty(
        name="Keys", default="TRACK",
        items=(("TRACK", "Own NLA Track", "A new action on the 'gazebake' NLA track, above your animation"),
               ("ACTION", "Your Action", "Into the active action, over the frame range only (keys outside "
                "it, and every other channel, are kept)")))
    reduce_keys: bpy.props.BoolProperty(
        name="Reduce Keys", default=True,
        description="Only the keys needed to play within the errors below of a key on every frame "
        "(off: a key on every frame)")
    max_error_deg: bpy.props.FloatProperty(
        name="Max Rotation Error", default=0.05, min=0.001, max=10.0, precision=3,
        description="Largest difference of any baked bone's world rotation from a key on every "
        "frame, at any instant (degrees)")
    max_weight_error: bpy.props.FloatProperty(
        name="Max Weight Error", default=0.005, min=0.0001, max=0.5, precision=4,
        description="Largest difference of a blink or lid value from a key on every frame")
    action_name: bpy.props.StringProperty(name="Action", default="gaze")
    overwrite: bpy.props.BoolProperty(name="Overwrite", default=False,
                                      description="Replace an existing action of that name")
