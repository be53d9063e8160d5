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


def fcurves(action):
    """All F-curves of an action (its first slot's on slotted actions)."""
    if hasattr(action, "fcurves") and not has_slotted_actions():
        return list(action.fcurves)
    curves = []
    for layer in getattr(action, "layers", []):
        for strip in layer.strips:
            for bag in strip.channelbags:
                curves.extend(bag.fcurves)
    if not curves and hasattr(action, "fcurves"):
        curves = list(action.fcurves)
    return curves
