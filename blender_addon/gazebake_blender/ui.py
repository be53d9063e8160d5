"""The sidebar panel (3D View > Sidebar > Gaze) and the add-on preferences."""
import bpy


class GazebakePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    baker_path: bpy.props.StringProperty(
        name="Baker", subtype="FILE_PATH",
        description="The gazebake program (default: bin/gazebake beside the add-on, or on PATH)")

    def draw(self, _context):
        self.layout.prop(self, "baker_path")


class GAZEBAKE_UL_targets(bpy.types.UIList):
    def draw_item(self, _context, layout, _data, item, _icon, _active_data, _active_property, _index=0):
        row = layout.row(align=True)
        row.prop(item, "target", text="")
        row.prop(item, "kind", text="")
        if item.kind == "OBJECT":
            row.prop(item, "salience", text="")


class GAZEBAKE_PT_panel(bpy.types.Panel):
    bl_label = "Gaze Bake"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Gaze"

    def draw(self, context):
        s = context.scene.gazebake
        layout = self.layout
        layout.prop(s, "armature")
        if s.armature is not None:
            bones = s.armature.data
            if s.detected_rig:
                layout.label(text="Found: %s" % s.detected_rig, icon="ARMATURE_DATA")
            if s.detected_note:
                layout.label(text=s.detected_note)
            layout.prop(s, "mode")
            # Short labels: in the default sidebar width longer ones all read "Left ..."
            for key, label in (("left_eye", "Eye L"), ("right_eye", "Eye R")):
                layout.prop_search(s, key, bones, "bones", text=label)
            if s.mode == "AIM":
                layout.label(text="Aim: the targets get location keys at the gaze point;")
                layout.label(text="the pivots are the eye bones the targets turn.")
                for key, label in (("left_eye_pivot", "Pivot L"), ("right_eye_pivot", "Pivot R")):
                    layout.prop_search(s, key, bones, "bones", text=label)
            else:
                layout.label(text="Rotate: the eye bones get rotation keys.")
            for key in ("head", "neck", "torso"):
                layout.prop_search(s, key, bones, "bones")
            layout.prop(s, "head_motion", text="Head")
            if s.neck:
                layout.prop(s, "neck_share")
        if s.armature is not None:
            layout.prop(s, "use_lid_bones")
            if s.use_lid_bones:
                if len(s.lid_bones):
                    layout.label(text="Closed pose of %d lid bones: %s" % (
                        len(s.lid_bones), ", ".join(b.name for b in s.lid_bones)[:60]))
                else:
                    layout.label(text="Pose the lids closed, select their bones, then:")
                row = layout.row(align=True)
                row.operator("gazebake.capture_lids")
                row.operator("gazebake.clear_lids")
                row = layout.row(align=True)
                row.prop(s, "lid_action", text="")
                row.prop(s, "lid_frame")
                row.operator("gazebake.capture_lids_from_action", text="From Action")
        layout.prop(s, "blink_mesh")
        if s.blink_mesh is not None and s.blink_mesh.data.shape_keys is not None:
            layout.prop_search(s, "blink_shape", s.blink_mesh.data.shape_keys, "key_blocks")
            layout.label(text="Lids that follow the eyes (natural), optional:")
            for key in ("lid_up_shape", "lid_down_shape"):
                layout.prop_search(s, key, s.blink_mesh.data.shape_keys, "key_blocks")
            if s.lid_up_shape or s.lid_down_shape:
                layout.prop(s, "lid_range_deg")
        layout.prop(s, "viewer")
        if s.viewer is not None and s.viewer.type == "ARMATURE":
            layout.prop_search(s, "viewer_bone", s.viewer.data, "bones")
        layout.label(text="Others to look at (a scene, the viewer first):")
        row = layout.row()
        row.template_list("GAZEBAKE_UL_targets", "", s, "targets", s, "targets_index", rows=2)
        column = row.column(align=True)
        column.operator("gazebake.add_target", icon="ADD", text="")
        column.operator("gazebake.remove_target", icon="REMOVE", text="")
        if len(s.targets):
            layout.prop(s, "conversation")
            if s.conversation == "FILE":
                layout.prop(s, "conversation_file")
            layout.label(text="Scenes need a scene model: attentive (empty), shy, confident, distracted, tired.")
        layout.prop(s, "model")
        layout.prop(s, "seed")
        layout.prop(s, "use_scene_range")
        if not s.use_scene_range:
            row = layout.row(align=True)
            row.prop(s, "frame_start")
            row.prop(s, "frame_end")
        layout.prop(s, "sample_every_frame")
        layout.prop(s, "key_into")
        layout.prop(s, "reduce_keys")
        if s.reduce_keys:
            column = layout.column(align=True)
            column.prop(s, "max_error_deg")
            column.prop(s, "max_weight_error")
        if s.key_into == "TRACK":
            row = layout.row()
            row.prop(s, "action_name")
            row.prop(s, "overwrite")
        layout.operator("gazebake.bake_gaze")
