"""The settings of a bake, stored on the scene."""
import bpy

from . import core


def _is_armature(_self, obj):
    return obj.type == "ARMATURE"


def _is_mesh(_self, obj):
    return obj.type == "MESH" and obj.data.shape_keys is not None


def _guess_bones(self, _context):
    if self.armature is None:
        return
    guess = core.guess_bones([b.name for b in self.armature.data.bones])
    for key, name in guess.items():
        if name and not getattr(self, key):
            setattr(self, key, name)


def _guess_shape(self, _context):
    if self.blink_mesh is None or self.blink_mesh.data.shape_keys is None:
        return
    if not self.blink_shape:
        self.blink_shape = core.guess_blink_shape([k.name for k in self.blink_mesh.data.shape_keys.key_blocks])


class GazebakeSettings(bpy.types.PropertyGroup):
    armature: bpy.props.PointerProperty(name="Armature", type=bpy.types.Object, poll=_is_armature,
                                        update=_guess_bones)
    left_eye: bpy.props.StringProperty(name="Left Eye")
    right_eye: bpy.props.StringProperty(name="Right Eye")
    head: bpy.props.StringProperty(name="Head")
    neck: bpy.props.StringProperty(name="Neck", description="Optional")
    neck_share: bpy.props.FloatProperty(name="Neck Share", default=0.3, min=0.0, max=1.0,
                                        description="Part of the head's rotation the neck takes")
    blink_mesh: bpy.props.PointerProperty(name="Blink Mesh", type=bpy.types.Object, poll=_is_mesh,
                                          update=_guess_shape)
    blink_shape: bpy.props.StringProperty(name="Blink Shape Key")
    viewer: bpy.props.PointerProperty(name="Viewer", type=bpy.types.Object,
                                      description="The viewer's head: a camera, an empty or an armature")
    viewer_bone: bpy.props.StringProperty(name="Viewer Bone", description="When the viewer is an armature")
    model: bpy.props.StringProperty(name="Model", default="paper",
                                    description="A preset (paper, simple, face-tracking, random) or a model file")
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    use_scene_range: bpy.props.BoolProperty(name="Scene Frame Range", default=True)
    frame_start: bpy.props.IntProperty(name="Start", default=1)
    frame_end: bpy.props.IntProperty(name="End", default=250)
    action_name: bpy.props.StringProperty(name="Action", default="gaze")
    overwrite: bpy.props.BoolProperty(name="Overwrite", default=False,
                                      description="Replace an existing action of that name")
