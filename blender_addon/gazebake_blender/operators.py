"""The Bake Gaze operator: samples the scene, runs the baker, writes Actions."""
import os
import shutil

import bpy
import mathutils

from . import compat, core


def baker_path(context):
    prefs = context.preferences.addons.get(__package__)
    configured = prefs.preferences.baker_path if prefs else ""
    if configured:
        return bpy.path.abspath(configured)
    beside = os.path.join(os.path.dirname(__file__), "bin", "gazebake")
    if os.path.isfile(beside):
        return beside
    return shutil.which("gazebake") or ""


def _wxyz(q):
    return (q.w, q.x, q.y, q.z)


class Plan:
    """Everything a bake needs, checked before the scene is touched."""

    def __init__(self, context, s):
        scene = context.scene
        self.scene = scene
        if s.armature is None or s.armature.type != "ARMATURE":
            raise core.BakeError("choose the character's armature")
        self.armature = s.armature
        bones = self.armature.data.bones
        self.bones = {}
        for key, label in (("left_eye", "left eye"), ("right_eye", "right eye"), ("head", "head")):
            name = getattr(s, key)
            if not name or name not in bones:
                raise core.BakeError("the armature %s has no %s bone '%s'" % (self.armature.name, label, name))
            self.bones[key] = name
        if s.neck:
            if s.neck not in bones:
                raise core.BakeError("the armature %s has no neck bone '%s'" % (self.armature.name, s.neck))
            self.bones["neck"] = s.neck
        self.neck_share = s.neck_share if s.neck else 0.0
        self.shape = None
        if s.blink_mesh is not None:
            keys = s.blink_mesh.data.shape_keys
            if keys is None or s.blink_shape not in keys.key_blocks:
                raise core.BakeError("the mesh %s has no shape key '%s'" % (s.blink_mesh.name, s.blink_shape))
            self.shape = (keys, s.blink_shape)
        if s.viewer is None:
            raise core.BakeError("choose the viewer (a camera, an empty or a bone)")
        if s.viewer == self.armature:
            raise core.BakeError("the viewer cannot be the character's own armature")
        self.viewer = s.viewer
        self.viewer_bone = None
        if s.viewer.type == "ARMATURE" and s.viewer_bone:
            if s.viewer_bone not in s.viewer.pose.bones:
                raise core.BakeError("the viewer armature has no bone '%s'" % s.viewer_bone)
            self.viewer_bone = s.viewer_bone
        self.start, self.end = (scene.frame_start, scene.frame_end) if s.use_scene_range else (s.frame_start, s.frame_end)
        if self.end <= self.start:
            raise core.BakeError("the frame range %d-%d is empty" % (self.start, self.end))
        self.fps = scene.render.fps / scene.render.fps_base
        if not s.action_name:
            raise core.BakeError("name the action to write")
        self.action_name = s.action_name
        existing = bpy.data.actions.get(s.action_name)
        if existing is not None and not s.overwrite:
            raise core.BakeError("an action named '%s' exists (tick Overwrite to replace it)" % s.action_name)
        if self.shape and bpy.data.actions.get(s.action_name + "_blink") is not None and not s.overwrite:
            raise core.BakeError("an action named '%s_blink' exists (tick Overwrite to replace it)" % s.action_name)
        self.model = s.model or "paper"
        self.seed = s.seed

    def head_request(self):
        world = self.armature.matrix_world
        bones = self.armature.data.bones

        def position(key):
            return tuple(world @ bones[self.bones[key]].head_local)

        forward = world.to_quaternion() @ mathutils.Vector((0.0, -1.0, 0.0))
        self.forward = tuple(forward)
        return core.head_request(position("head"), position("left_eye"), position("right_eye"), self.forward,
                                 position("neck") if "neck" in self.bones else None, self.neck_share)

    def viewer_samples(self, progress):
        scene = self.scene
        original = scene.frame_current
        samples = []
        try:
            for frame in range(self.start, self.end + 1):
                scene.frame_set(frame)
                matrix = self.viewer.matrix_world
                if self.viewer_bone:
                    matrix = matrix @ self.viewer.pose.bones[self.viewer_bone].matrix
                location, rotation, _ = matrix.decompose()
                samples.append(((frame - self.start) / self.fps, tuple(location), _wxyz(rotation)))
                progress(0.5 * (frame - self.start) / (self.end - self.start))
        finally:
            scene.frame_set(original)
        return samples


def _set_keys(curve, frames, values):
    curve.keyframe_points.add(len(frames))
    coordinates = [0.0] * (2 * len(frames))
    coordinates[0::2] = frames
    coordinates[1::2] = values
    curve.keyframe_points.foreach_set("co", coordinates)
    linear = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value
    curve.keyframe_points.foreach_set("interpolation", [linear] * len(frames))
    curve.update()


def write_actions(plan, track):
    """Writes the bake into the scene: the only step that changes it."""
    deltas = core.world_deltas(track, plan.forward, plan.neck_share)
    frames = [plan.start + k for k in range(len(track["frames"]["t"]))]
    armature_rotation = _wxyz(plan.armature.matrix_world.to_quaternion())
    bones = plan.armature.data.bones
    animated = {name: key for key, name in plan.bones.items()}

    def parent_delta(bone, k):
        parent = bone.parent
        while parent is not None and parent.name not in animated:
            parent = parent.parent
        return deltas[animated[parent.name]][k] if parent is not None else (1.0, 0.0, 0.0, 0.0)

    old = bpy.data.actions.get(plan.action_name)
    if old is not None:
        bpy.data.actions.remove(old)
    action = bpy.data.actions.new(plan.action_name)
    compat.assign_action(plan.armature, action)
    for key, name in plan.bones.items():
        bone = bones[name]
        rest = _wxyz(bone.matrix_local.to_quaternion())
        rotations = core.same_hemisphere(
            [core.pose_rotation(rest, deltas[key][k], parent_delta(bone, k), armature_rotation)
             for k in range(len(frames))])
        plan.armature.pose.bones[name].rotation_mode = "QUATERNION"
        path = 'pose.bones["%s"].rotation_quaternion' % name
        for index in range(4):
            curve = compat.new_fcurve(action, plan.armature, path, index)
            _set_keys(curve, frames, [q[index] for q in rotations])
    if plan.shape:
        keys, shape = plan.shape
        old = bpy.data.actions.get(plan.action_name + "_blink")
        if old is not None:
            bpy.data.actions.remove(old)
        blink_action = bpy.data.actions.new(plan.action_name + "_blink")
        compat.assign_action(keys, blink_action)
        curve = compat.new_fcurve(blink_action, keys, 'key_blocks["%s"].value' % shape, 0)
        _set_keys(curve, frames, track["frames"]["blink"])
    return action


class GAZEBAKE_OT_bake_gaze(bpy.types.Operator):
    """Bake natural eye contact with the viewer into an Action (one undo step)"""

    bl_idname = "gazebake.bake_gaze"
    bl_label = "Bake Gaze"
    bl_options = {"REGISTER", "UNDO"}

    keep_files: bpy.props.StringProperty(
        name="Keep Files In", default="", options={"SKIP_SAVE"},
        description="A folder to keep the baker's request and answer in (default: removed)")

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 100)
        folder = self.keep_files or core.new_request_folder()
        try:
            plan = Plan(context, context.scene.gazebake)
            baker = baker_path(context)
            head = plan.head_request()
            viewer = core.viewer_request(plan.viewer_samples(lambda f: wm.progress_update(100 * f)))
            os.makedirs(folder, exist_ok=True)
            track = core.run_baker(baker, folder, head, viewer, plan.model, plan.seed, plan.fps,
                                   (plan.end - plan.start) / plan.fps)
            wm.progress_update(75)
            action = write_actions(plan, track)
        except core.BakeError as error:
            self.report({"ERROR"}, "Bake Gaze: %s" % error)
            return {"CANCELLED"}
        finally:
            wm.progress_end()
            if not self.keep_files:
                shutil.rmtree(folder, ignore_errors=True)
        self.report({"INFO"}, "Bake Gaze: wrote %s (%d frames)" % (action.name, plan.end - plan.start + 1))
        return {"FINISHED"}
