"""The Bake Gaze operator: samples the scene, runs the baker, writes Actions."""
import os
import shutil
import time

import bpy
import mathutils

from . import compat, core, fcurves, keying, sampling
from .plan import Plan


def _executable(path):
    """True when `path` can be run; Blender's Install... unpacks zips without
    the executable bit, so the bundled baker gets it back here when it can."""
    if not os.path.isfile(path):
        return False
    if not os.access(path, os.X_OK):
        try:
            os.chmod(path, os.stat(path).st_mode | 0o755)
        except OSError:
            return False
    return os.access(path, os.X_OK)


def baker_path(context):
    prefs = context.preferences.addons.get(__package__)
    configured = prefs.preferences.baker_path if prefs else ""
    if configured:
        return bpy.path.abspath(configured)
    beside = os.path.join(os.path.dirname(__file__), "bin", "gazebake")
    if _executable(beside):
        return beside
    return shutil.which("gazebake") or ""


class GAZEBAKE_OT_capture_lids(bpy.types.Operator):
    """Store the selected pose bones' current pose as the closed lids (pose the lids closed first)"""

    bl_idname = "gazebake.capture_lids"
    bl_label = "Capture Closed Lids"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.gazebake
        if s.armature is None:
            self.report({"ERROR"}, "Capture Closed Lids: choose the armature first")
            return {"CANCELLED"}
        selected = [pb for pb in s.armature.pose.bones if compat.is_selected(pb)]
        if not selected:
            self.report({"ERROR"}, "Capture Closed Lids: select the lid bones of %s (posed closed)" % s.armature.name)
            return {"CANCELLED"}
        s.lid_bones.clear()
        for pose_bone in selected:
            location, rotation, scale = pose_bone.matrix_basis.decompose()
            item = s.lid_bones.add()
            item.name = pose_bone.name
            item.location, item.rotation, item.scale = location, rotation, scale
        s.use_lid_bones = True
        self.report({"INFO"}, "Capture Closed Lids: %d bones" % len(selected))
        return {"FINISHED"}


def _pose_from_action(action, armature, name, frame):
    """A bone's basis (location, rotation quaternion, scale) as `action` keys
    it at `frame`, or None when the action does not animate the bone."""
    prefix = fcurves.bone_path(name) + "."
    values = {}
    for curve in compat.fcurves(action, armature):
        if curve.data_path.startswith(prefix):
            values[(curve.data_path[len(prefix):], curve.array_index)] = curve.evaluate(frame)
    if not values:
        return None

    def channel(prop, defaults):
        return [values.get((prop, i), d) for i, d in enumerate(defaults)]

    location = channel("location", (0.0, 0.0, 0.0))
    scale = channel("scale", (1.0, 1.0, 1.0))
    if any(key[0] == "rotation_quaternion" for key in values):
        rotation = mathutils.Quaternion(channel("rotation_quaternion", (1.0, 0.0, 0.0, 0.0))).normalized()
    elif any(key[0] == "rotation_euler" for key in values):
        mode = armature.pose.bones[name].rotation_mode
        order = mode if mode in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX") else "XYZ"
        rotation = mathutils.Euler(channel("rotation_euler", (0.0, 0.0, 0.0)), order).to_quaternion()
    else:
        rotation = mathutils.Quaternion()
    return location, rotation, scale


class GAZEBAKE_OT_capture_lids_from_action(bpy.types.Operator):
    """Take the closed lids from an action at a frame (a pose library pose, say): the selected lid bones it animates"""

    bl_idname = "gazebake.capture_lids_from_action"
    bl_label = "Capture Closed Lids From Action"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.gazebake
        if s.armature is None or s.lid_action is None:
            self.report({"ERROR"}, "Capture Closed Lids: choose the armature and the action with the closed lids")
            return {"CANCELLED"}
        selected = [pb.name for pb in s.armature.pose.bones if compat.is_selected(pb)]
        poses = [(name, _pose_from_action(s.lid_action, s.armature, name, s.lid_frame)) for name in selected]
        poses = [(name, pose) for name, pose in poses if pose is not None]
        if not poses:
            self.report({"ERROR"}, "Capture Closed Lids: %s animates none of the selected bones" % s.lid_action.name)
            return {"CANCELLED"}
        s.lid_bones.clear()
        for name, (location, rotation, scale) in poses:
            item = s.lid_bones.add()
            item.name = name
            item.location, item.rotation, item.scale = location, rotation, scale
        s.use_lid_bones = True
        self.report({"INFO"}, "Capture Closed Lids: %d bones from %s, frame %d" % (len(poses), s.lid_action.name, s.lid_frame))
        return {"FINISHED"}


class GAZEBAKE_OT_clear_lids(bpy.types.Operator):
    """Forget the captured closed lids"""

    bl_idname = "gazebake.clear_lids"
    bl_label = "Clear"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        context.scene.gazebake.lid_bones.clear()
        return {"FINISHED"}


class GAZEBAKE_OT_add_target(bpy.types.Operator):
    """Add a person or object for the character to look at (the active object, if it is not listed)"""

    bl_idname = "gazebake.add_target"
    bl_label = "Add Target"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.gazebake
        item = s.targets.add()
        active = context.active_object
        if active is not None and active not in (s.viewer, s.armature) and \
                all(t.target != active for t in s.targets if t != item):
            item.target = active
        s.targets_index = len(s.targets) - 1
        return {"FINISHED"}


class GAZEBAKE_OT_remove_target(bpy.types.Operator):
    """Remove the chosen target"""

    bl_idname = "gazebake.remove_target"
    bl_label = "Remove Target"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.gazebake
        if 0 <= s.targets_index < len(s.targets):
            s.targets.remove(s.targets_index)
            s.targets_index = min(s.targets_index, len(s.targets) - 1)
        return {"FINISHED"}


class GAZEBAKE_OT_bake_gaze(bpy.types.Operator):
    """Bake natural eye contact with the viewer into an Action (one undo step; Esc cancels)"""

    bl_idname = "gazebake.bake_gaze"
    bl_label = "Bake Gaze"
    bl_options = {"REGISTER", "UNDO"}

    keep_files: bpy.props.StringProperty(
        name="Keep Files In", default="", options={"SKIP_SAVE"},
        description="A folder to keep the baker's request and answer in (default: removed)")

    def _begin(self, context):
        self.plan = Plan(context, context.scene.gazebake)
        self.baker = baker_path(context)
        if self.plan.sound_strips is not None:
            self.plan.conversation = core.speech_conversation(self.baker, self.plan.sound_strips, self.plan.fps,
                                                              self.plan.start)
        self.folder = self.keep_files or core.new_request_folder()
        os.makedirs(self.folder, exist_ok=True)
        self.original_frame = context.scene.frame_current
        self.run = None

    def _finish(self, context, track):
        """Writes the bake: the only step that changes the scene."""
        action = keying.write_actions(self.plan, track, self.plan.viewer_samples)
        self.report({"INFO"}, "Bake Gaze: wrote %s (%d frames)" % (action.name, self.plan.end - self.plan.start + 1))
        if self.plan.layered:
            self.report({"INFO"}, "Bake Gaze: kept your animation of %s; the gaze adds the head's turn over it "
                        "(Head: Replace to drive them instead)" % ", ".join(self.plan.animated))
        if self.plan.blink_warning:
            self.report({"WARNING"}, "Bake Gaze: %s" % self.plan.blink_warning)
        return {"FINISHED"}

    def _clean_up(self, context):
        if getattr(self, "run", None) is not None:
            self.run.kill()
        scene = context.scene
        if getattr(self, "original_frame", None) is not None and scene.frame_current != self.original_frame:
            scene.frame_set(self.original_frame)
        if getattr(self, "folder", None) and not self.keep_files:
            shutil.rmtree(self.folder, ignore_errors=True)

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            self._begin(context)
            try:
                for fraction in sampling.sample(self.plan):
                    wm.progress_update(50 * fraction)
            finally:
                context.scene.frame_set(self.original_frame)
            self.run = self.plan.baker_run(self.baker, self.folder)
            self.run.start()
            track = self.run.wait()
            wm.progress_update(75)
            return self._finish(context, track)
        except core.BakeError as error:
            self.report({"ERROR"}, "Bake Gaze: %s" % error)
            return {"CANCELLED"}
        finally:
            wm.progress_end()
            self._clean_up(context)

    # From the panel: a modal bake with progress in the status bar; Esc
    # cancels it and leaves the scene as it was (nothing is written before the end).
    def invoke(self, context, _event):
        try:
            self._begin(context)
        except core.BakeError as error:
            self.report({"ERROR"}, "Bake Gaze: %s" % error)
            return {"CANCELLED"}
        self.steps = sampling.sample(self.plan)
        wm = context.window_manager
        wm.progress_begin(0, 100)
        # Seconds of sampling per step: the first quarter second here, before
        # any redraw; the others as _sample_some sets them.
        self.chunk, self.chunk_end = 0.25, None
        self._sample_some(context)
        self.timer = wm.event_timer_add(0.001, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _status(self, context, text):
        if context.workspace is not None:
            context.workspace.status_text_set("Gaze Bake: %s (Esc to cancel)" % text if text else None)

    def _end_modal(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self.timer)
        wm.progress_end()
        self._status(context, None)
        self._clean_up(context)

    def modal(self, context, event):
        if event.type == "ESC":
            self._end_modal(context)
            self.report({"WARNING"}, "Bake Gaze: cancelled; nothing was changed")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}
        return self._step(context)

    def _step(self, context):
        """One step of the modal bake: some sampling, or the baker's run, or
        writing its answer; RUNNING_MODAL until the end."""
        wm = context.window_manager
        try:
            if self.steps is not None:
                if not self._sample_some(context):
                    return {"RUNNING_MODAL"}
                self.steps = None
                context.scene.frame_set(self.original_frame)
                self.run = self.plan.baker_run(self.baker, self.folder)
                self.run.start()
                self._status(context, "baking")
            # A short wait for the baker here saves the redraw before the next
            # step (the baker of a few thousand frames is done within it).
            track = self.run.poll(within=0.5)
            if track is None:
                return {"RUNNING_MODAL"}
            self.run = None
            wm.progress_update(75)
            result = self._finish(context, track)
        except core.BakeError as error:
            self._end_modal(context)
            self.report({"ERROR"}, "Bake Gaze: %s" % error)
            return {"CANCELLED"}
        self._end_modal(context)
        return result

    def _sample_some(self, context):
        """Samples for one chunk of time; True when every frame is sampled.
        Each frame sampled moves the scene, so Blender redraws it between
        steps, and a heavy rig takes a fifth of a second to draw in software
        GL: each chunk lasts eight times the last redraw (0.05 to 2 s, so Esc
        still answers within 2 s; at most twice the last chunk, as the first
        redraw of a window is slower than the others), and redraws cost at
        most an eighth more."""
        now = time.monotonic()
        if self.chunk_end is not None:
            self.chunk = min(2.0, 2.0 * self.chunk, max(0.05, 8.0 * (now - self.chunk_end)))
        deadline = now + self.chunk
        for fraction in self.steps:
            if time.monotonic() > deadline:
                context.window_manager.progress_update(50 * fraction)
                self._status(context, "sampling the viewer, %d%%" % (100 * fraction))
                self.chunk_end = time.monotonic()
                return False
        return True
