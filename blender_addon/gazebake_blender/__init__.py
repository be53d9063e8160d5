"""gazebake for Blender: bake natural, reproducible eye contact into an Action.

All gaze logic is in the gazebake baker (C++); this add-on samples the scene,
hands the baker a request, and writes its answer as keyframes.
"""
bl_info = {
    "name": "gazebake",
    "author": "gazebake",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > Gaze",
    "description": "Bake natural, reproducible eye contact (eyes, head, blinks) into an Action",
    "category": "Animation",
}

import bpy  # noqa: E402

from . import operators, properties, ui  # noqa: E402

_classes = (properties.GazebakeLidBone, properties.GazebakeTarget, properties.GazebakeSettings,
            ui.GazebakePreferences, operators.GAZEBAKE_OT_bake_gaze, operators.GAZEBAKE_OT_capture_lids,
            operators.GAZEBAKE_OT_capture_lids_from_action, operators.GAZEBAKE_OT_clear_lids,
            operators.GAZEBAKE_OT_add_target, operators.GAZEBAKE_OT_remove_target,
            ui.GAZEBAKE_UL_targets, ui.GAZEBAKE_PT_panel)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.gazebake = bpy.props.PointerProperty(type=properties.GazebakeSettings)


def unregister():
    del bpy.types.Scene.gazebake
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
