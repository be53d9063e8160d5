"""The sidebar panel (3D View > Sidebar > Gaze) and the add-on preferences."""
import bpy


class GazebakePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    baker_path: bpy.props.StringProperty(
        name="Baker", subtype="FILE_PATH",
        description="The gazebake program (default: bin/gazebake beside the add-on, or on PATH)")

    def draw(self, _context):
        self.layout.prop(self, "baker_path")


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
            for key in ("left_eye", "right_eye", "head", "neck"):
                layout.prop_search(s, key, bones, "bones")
            if s.neck:
                layout.prop(s, "neck_share")
        layout.prop(s, "blink_mesh")
        if s.blink_mesh is not None and s.blink_mesh.data.shape_keys is not None:
            layout.prop_search(s, "blink_shape", s.blink_mesh.data.shape_keys, "key_blocks")
        layout.prop(s, "viewer")
        if s.viewer is not None and s.viewer.type == "ARMATURE":
            layout.prop_search(s, "viewer_bone", s.viewer.data, "bones")
        layout.prop(s, "model")
        layout.prop(s, "seed")
        layout.prop(s, "use_scene_range")
        if not s.use_scene_range:
            row = layout.row(align=True)
            row.prop(s, "frame_start")
            row.prop(s, "frame_end")
        row = layout.row()
        row.prop(s, "action_name")
        row.prop(s, "overwrite")
        layout.operator("gazebake.bake_gaze")
