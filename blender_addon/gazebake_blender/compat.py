"""Differences between Blender versions, kept in one place.

Blender 4.4 introduced slotted actions; Blender 5.0 removed `Action.fcurves`.
On those versions F-curves are made through `Action.fcurve_ensure_for_datablock`
once the action is assigned to the datablock; before, through `Action.fcurves`.
"""
import bpy


def has_slotted_actions():
    return bpy.app.version >= (4, 4, 0)


def assign_action(datablock, action):
    if datablock.animation_data is None:
        datablock.animation_data_create()
    datablock.animation_data.action = action
    if has_slotted_actions() and getattr(datablock.animation_data, "action_slot", None) is None:
        slots = getattr(action, "slots", None)
        if slots is not None and len(slots) == 0:
            slots.new(id_type=datablock.id_type, name=datablock.name)
        if slots is not None and len(slots) > 0:
            datablock.animation_data.action_slot = slots[0]


def new_fcurve(action, datablock, data_path, index):
    if has_slotted_actions():
        return action.fcurve_ensure_for_datablock(datablock, data_path, index=index)
    return action.fcurves.new(data_path, index=index)


def is_selected(pose_bone):
    """Blender 5.0 keeps a bone's selection on its pose bone; before, on the bone."""
    if "select" in pose_bone.bl_rna.properties:
        return pose_bone.select
    return pose_bone.bone.select


def set_selected(pose_bone, selected):
    if "select" in pose_bone.bl_rna.properties:
        pose_bone.select = selected
    else:
        pose_bone.bone.select = selected


def ensure_fcurve(action, datablock, data_path, index):
    """The action's F-curve for (data_path, index), made if it has none.
    The action must be the datablock's active one on slotted actions."""
    if has_slotted_actions():
        return action.fcurve_ensure_for_datablock(datablock, data_path, index=index)
    return action.fcurves.find(data_path, index=index) or action.fcurves.new(data_path, index=index)


def fcurves(action, datablock=None):
    """The F-curves of an action: on slotted actions those of the slot
    `datablock` uses (or of every slot without one)."""
    if hasattr(action, "fcurves") and not has_slotted_actions():
        return list(action.fcurves)
    slot = None
    if datablock is not None and datablock.animation_data is not None:
        if datablock.animation_data.action == action:
            slot = datablock.animation_data.action_slot
    curves = []
    for layer in getattr(action, "layers", []):
        for strip in layer.strips:
            for bag in strip.channelbags:
                if slot is None or bag.slot == slot:
                    curves.extend(bag.fcurves)
    if not curves and hasattr(action, "fcurves"):
        curves = list(action.fcurves)
    return curves


def active_slot(datablock):
    """The slot of the datablock's active action (None before Blender 4.4)."""
    if not has_slotted_actions() or datablock.animation_data is None:
        return None
    return datablock.animation_data.action_slot


def slot_for(action, datablock):
    """The action's slot for this kind of datablock (None before Blender 4.4)."""
    if not has_slotted_actions():
        return None
    for slot in action.slots:
        if slot.target_id_type in (datablock.id_type, "UNSPECIFIED"):
            return slot
    return None


def set_strip_slot(strip, slot):
    if slot is not None and hasattr(strip, "action_slot"):
        strip.action_slot = slot


class keying:
    """Makes `action` the datablock's active action while F-curves are made
    (slotted actions make curves for the datablock using them), then gives the
    datablock back the action and slot it had."""

    def __init__(self, datablock, action):
        self.datablock, self.action = datablock, action

    def __enter__(self):
        if self.datablock.animation_data is None:
            self.datablock.animation_data_create()
        self.previous = self.datablock.animation_data.action
        self.previous_slot = active_slot(self.datablock)
        assign_action(self.datablock, self.action)
        return self

    def __exit__(self, *exception):
        data = self.datablock.animation_data
        data.action = self.previous
        if self.previous is not None and self.previous_slot is not None:
            data.action_slot = self.previous_slot
        return False


def sound_strips(scene):
    """The sequencer's sound strips that play (every meta strip's too):
    Blender 4.4 renamed sequences to strips, and 5.0 dropped the old names."""
    editor = scene.sequence_editor
    if editor is None:
        return []
    strips = editor.strips_all if hasattr(editor, "strips_all") else editor.sequences_all
    return [strip for strip in strips if strip.type == "SOUND" and not strip.mute]
