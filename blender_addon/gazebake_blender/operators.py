"""The Bake Gaze operator: samples the scene, runs the baker, writes Actions."""
import math
import os
import shutil
import time

import bpy
import mathutils

from . import compat, core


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


def _wxyz(q):
    return (q.w, q.x, q.y, q.z)


class Plan:
    """Everything a bake needs, checked before the scene is touched."""

    def __init__(self, context, s):
        scene = context.scene
        self.scene = scene
        if s.armature is None or s.armature.type != "ARMATURE":
            raise core.BakeError("choose the character's armature")
        # Each part in turn, in the order its errors are reported.
        self._plan_bones(s)
        self._plan_eyes(s)
        self._plan_shapes(s)
        self._plan_lid_bones(s)
        self._plan_viewer(s)
        self._plan_range(scene, s)
        self._plan_scene(scene, s)
        self._plan_keys(s)
        self._plan_action(s)
        self._plan_model(s)

    def _plan_bones(self, s):
        """The bones the gaze turns, each named once."""
        self.armature = s.armature
        bones = self.armature.data.bones
        self.bones = {}
        for key, label in (("left_eye", "left eye"), ("right_eye", "right eye"), ("head", "head")):
            name = getattr(s, key)
            if not name or name not in bones:
                raise core.BakeError("the armature %s has no %s bone '%s'" % (self.armature.name, label, name))
            self.bones[key] = name
        for key in ("neck", "torso"):
            name = getattr(s, key)
            if name:
                if name not in bones:
                    raise core.BakeError("the armature %s has no %s bone '%s'" % (self.armature.name, key, name))
                self.bones[key] = name
        labels = {"left_eye": "left eye", "right_eye": "right eye", "head": "head", "neck": "neck",
                  "torso": "torso"}
        seen = {}
        for key, name in self.bones.items():
            if name in seen:
                raise core.BakeError("the %s and the %s are the same bone '%s': each needs its own"
                                     % (labels[seen[name]], labels[key], name))
            seen[name] = key

    def _plan_eyes(self, s):
        """The neck's share, and an aim rig's eye pivots."""
        bones = self.armature.data.bones
        self.neck_share = s.neck_share if s.neck else 0.0
        self.aim = s.mode == "AIM"
        self.pivots = {}
        if self.aim:
            for key, label in (("left_eye", "left eye pivot"), ("right_eye", "right eye pivot")):
                name = getattr(s, key + "_pivot")
                if not name or name not in bones:
                    raise core.BakeError("aim targets need the %s: the armature %s has no bone '%s'"
                                         % (label, self.armature.name, name))
                if name == self.bones[key]:
                    raise core.BakeError("the %s is the target itself: choose the eye bone it turns" % label)
                self.pivots[key] = name

    def _plan_shapes(self, s):
        """The blink shape key and the lid-follow shape keys."""
        self.shape = None
        self.lid_shapes = {}
        self.lid_range_deg = s.lid_range_deg
        if s.blink_mesh is not None:
            keys = s.blink_mesh.data.shape_keys
            if keys is None or s.blink_shape not in keys.key_blocks:
                raise core.BakeError("the mesh %s has no shape key '%s'" % (s.blink_mesh.name, s.blink_shape))
            self.shape = (keys, s.blink_shape)
            # Lid follow: shape keys keyed only when the model's lids follow the eyes.
            self.lid_shapes = {}
            for key, name in (("up", s.lid_up_shape), ("down", s.lid_down_shape)):
                if name:
                    if name not in keys.key_blocks:
                        raise core.BakeError("the mesh %s has no shape key '%s'" % (s.blink_mesh.name, name))
                    self.lid_shapes[key] = name

    def _plan_lid_bones(self, s):
        """Lid bones and their captured closed pose."""
        bones = self.armature.data.bones
        self.lids = []
        if s.use_lid_bones:
            if len(s.lid_bones) == 0:
                raise core.BakeError("no closed lid pose captured (pose the lids closed, select them, "
                                     "press Capture Closed Lids)")
            for lid in s.lid_bones:
                if lid.name not in bones:
                    raise core.BakeError("the armature %s has no lid bone '%s'" % (self.armature.name, lid.name))
                self.lids.append((lid.name, tuple(lid.location), tuple(lid.rotation), tuple(lid.scale)))

    def _plan_viewer(self, s):
        """The viewer: an object, or a bone of another armature."""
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

    def _plan_range(self, scene, s):
        """The frames to bake and their rate."""
        self.start, self.end = (scene.frame_start, scene.frame_end) if s.use_scene_range else (s.frame_start, s.frame_end)
        if self.end <= self.start:
            raise core.BakeError("the frame range %d-%d is empty" % (self.start, self.end))
        self.fps = scene.render.fps / scene.render.fps_base

    def _plan_keys(self, s):
        """Where the keys go and the errors they may have."""
        self.into_action = s.key_into == "ACTION"
        # None: a key on every frame; else (rotation degrees, weight).
        self.key_errors = (s.max_error_deg, s.max_weight_error) if s.reduce_keys else None
        # Aim targets: an eye's error is its target's plus the head's under
        # it, so each gets half the rotation error (the baker the head's).
        self.baker_key_errors = self.key_errors
        self.target_error_deg = None  # the targets' half; None: a key on every frame
        if self.aim and self.key_errors is not None:
            self.target_error_deg = self.key_errors[0] / 2.0
            self.baker_key_errors = (self.target_error_deg, self.key_errors[1])

    def _plan_action(self, s):
        """The action written (not replacing one unless asked)."""
        if not s.action_name:
            raise core.BakeError("name the action to write")
        self.action_name = s.action_name
        existing = bpy.data.actions.get(s.action_name)
        if not self.into_action:
            if existing is not None and not s.overwrite:
                raise core.BakeError("an action named '%s' exists (tick Overwrite to replace it)" % s.action_name)
            if self.shape and bpy.data.actions.get(s.action_name + "_blink") is not None and not s.overwrite:
                raise core.BakeError("an action named '%s_blink' exists (tick Overwrite to replace it)"
                                     % s.action_name)

    def _plan_model(self, s):
        """The model and seed, the torso only for models that turn it, the neck base."""
        bones = self.armature.data.bones
        # As the baker's own default: natural, or attentive for a scene.
        self.model = s.model or ("attentive" if self.targets else "natural")
        self.seed = s.seed
        # The torso bone only for models that turn the torso: otherwise it is
        # the user's to animate, and part of the body's motion.
        if "torso" in self.bones and not core.model_turns_torso(bpy.path.abspath(self.model)):
            del self.bones["torso"]
        # The neck base: the bone the head's chain hangs from (None: the
        # armature object itself). Its evaluated motion is the body's.
        top = bones[self.bones.get("torso", self.bones.get("neck", self.bones["head"]))]
        self.base_bone = top.parent.name if top.parent is not None else None
        self.rest_world = self.armature.matrix_world.copy()


    def _plan_scene(self, scene, s):
        """Other targets make a scene: the viewer is its first person, each
        target named by its object's name; who speaks when from the markers
        or a text file."""
        self.targets = []  # (object, id, kind, salience) after the viewer
        self.conversation = []
        if len(s.targets) == 0:
            return
        used = {self.viewer.name}
        for index, item in enumerate(s.targets):
            obj = item.target
            if obj is None:
                raise core.BakeError("target %d has no object" % (index + 1))
            if obj == self.armature:
                raise core.BakeError("the character's own armature cannot be a target")
            if obj.name in used:
                raise core.BakeError("'%s' is listed twice (the viewer is the first target)" % obj.name)
            if obj.name == "self":
                raise core.BakeError("an object named 'self' cannot be a target: 'self' is the character")
            used.add(obj.name)
            self.targets.append((obj, obj.name, "person" if item.kind == "PERSON" else "object", item.salience))
        speakers = {self.viewer.name, "self"} | {t[1] for t in self.targets if t[2] == "person"}
        if s.conversation == "MARKERS":
            markers = [(m.frame, m.name) for m in scene.timeline_markers]
            self.conversation = core.conversation_from_markers(markers, self.fps, self.start, self.end, speakers)
        elif s.conversation == "FILE":
            path = bpy.path.abspath(s.conversation_file)
            try:
                with open(path) as f:
                    text = f.read()
            except OSError as error:
                raise core.BakeError("cannot read the speaking file '%s': %s" % (path, error.strerror))
            self.conversation = core.conversation_from_text(text, path, speakers)

    def head_request(self):
        world = self.armature.matrix_world
        bones = self.armature.data.bones

        def position(key):
            # With aim targets, the eye centres are the pivots' heads, not the targets'.
            name = self.pivots.get(key, self.bones[key])
            return tuple(world @ bones[name].head_local)

        forward = world.to_quaternion() @ mathutils.Vector((0.0, -1.0, 0.0))
        self.forward = tuple(forward)
        return core.head_request(position("head"), position("left_eye"), position("right_eye"), self.forward,
                                 position("neck") if "neck" in self.bones else None, self.neck_share,
                                 bones=self.driven_bones(),
                                 torso=position("torso") if "torso" in self.bones else None)

    def driven_bones(self):
        """The bones the baker retargets to (the head file's "bones"): the
        rotated ones (neck, head, and the eyes unless they are aim targets),
        parents first; with aim targets also the eye pivots, and the world
        orientations of those and of the head, which the targets are placed from."""
        bones = self.armature.data.bones
        armature = self.armature.matrix_world.to_quaternion()
        listed, out = [], []
        rotated = [key for key in ("torso", "neck", "head", "left_eye", "right_eye")
                   if key in self.bones and not (self.aim and key in ("left_eye", "right_eye"))]
        entries = [(key, self.bones[key], self.aim and key == "head") for key in rotated]
        entries += [(key, self.pivots[key], True) for key in ("left_eye", "right_eye") if self.aim]
        for key, name, world in entries:
            bone = bones[name]
            parent = bone.parent
            entry = {"name": name, "drives": key,
                     "rest_rotation": core.orientation_request(_wxyz(armature @ bone.matrix_local.to_quaternion())),
                     "parent_rest_rotation": core.orientation_request(_wxyz(
                         armature @ parent.matrix_local.to_quaternion() if parent is not None else armature))}
            while parent is not None and parent.name not in listed:
                parent = parent.parent
            if parent is not None:
                entry["driven_parent"] = parent.name
            if world:
                entry["world_rotation"] = True
            listed.append(name)
            out.append(entry)
        return out

    def _base_world(self):
        """The neck base's evaluated world matrix at the current frame."""
        if self.base_bone is None:
            return self.armature.matrix_world.copy()
        return self.armature.matrix_world @ self.armature.pose.bones[self.base_bone].matrix

    def _viewer_from_keys(self):
        """A function of the frame giving the viewer's world matrix from its
        F-curves, when keys alone move it (no parent, constraints, drivers,
        NLA or delta transforms); else None (then the scene is evaluated)."""
        viewer = self.viewer
        data = viewer.animation_data
        if self.viewer_bone or viewer.parent is not None or len(viewer.constraints) > 0:
            return None
        if any(tuple(v) != d for v, d in ((viewer.delta_location, (0.0, 0.0, 0.0)),
                                           (viewer.delta_scale, (1.0, 1.0, 1.0)))):
            return None
        if tuple(viewer.delta_rotation_euler) != (0.0, 0.0, 0.0) or \
                tuple(viewer.delta_rotation_quaternion) != (1.0, 0.0, 0.0, 0.0):
            return None
        mode = viewer.rotation_mode
        rotation_path = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}.get(
            mode, "rotation_euler")
        static = {"location": tuple(viewer.location), "scale": tuple(viewer.scale),
                  rotation_path: tuple(getattr(viewer, rotation_path))}
        curves = {}
        if data is not None:
            if len(data.nla_tracks) > 0 or len(data.drivers) > 0:
                return None
            if data.action is not None:
                for curve in compat.fcurves(data.action, viewer):
                    if curve.data_path in static and not curve.mute:
                        curves[(curve.data_path, curve.array_index)] = curve

        def channel(path, frame):
            return [curves[(path, i)].evaluate(frame) if (path, i) in curves else value
                    for i, value in enumerate(static[path])]

        def matrix(frame):
            rotation = channel(rotation_path, frame)
            if mode == "QUATERNION":
                turn = mathutils.Quaternion(rotation).normalized().to_matrix().to_4x4()
            elif mode == "AXIS_ANGLE":
                turn = mathutils.Matrix.Rotation(rotation[0], 4, mathutils.Vector(rotation[1:]))
            else:
                turn = mathutils.Euler(rotation, mode).to_matrix().to_4x4()
            scale = channel("scale", frame)
            return (mathutils.Matrix.Translation(channel("location", frame)) @ turn @
                    mathutils.Matrix.Diagonal((scale[0], scale[1], scale[2], 1.0)))

        return matrix

    def _body_is_still(self):
        """Nothing moves the armature's body: no action or NLA track of the
        user's (a previous gaze track moves only what the gaze drives), no
        parent or object constraints, and drivers (Rigify has many) that do
        not read the frame."""
        armature = self.armature
        data = armature.animation_data
        if armature.parent is not None or len(armature.constraints) > 0:
            return False
        if data is None:
            return True
        if data.action is not None or any(track.name != GAZE_TRACK for track in data.nla_tracks):
            return False
        return not any("frame" in driver.driver.expression for driver in data.drivers)

    def sampling(self, evaluate_everything=False):
        """Samples frame by frame (a generator, so a modal bake can stop
        between frames): per frame the viewer's world pose, and the body's
        motion (the neck base's world transform relative to its rest pose at
        bake time), appended to self.viewer_samples and self.body_samples.
        Yields the fraction done; the caller restores the current frame.

        The scene is evaluated (frame_set) only when it must be: a viewer moved
        by keys alone is read from its F-curves, and a still body is sampled once."""
        scene = self.scene
        if self.base_bone is None:
            rest = self.rest_world
        else:
            rest = self.rest_world @ self.armature.data.bones[self.base_bone].matrix_local
        rest_inverse = rest.inverted()
        # Other targets are read from the evaluated scene.
        from_keys = None if evaluate_everything or self.targets else self._viewer_from_keys()
        still = not evaluate_everything and self._body_is_still()
        still_body = self._base_world() @ rest_inverse if still else None
        self.viewer_samples, self.body_samples = [], []
        self.target_samples = [[] for _ in self.targets]
        for frame in range(self.start, self.end + 1):
            if from_keys is None or not still:
                scene.frame_set(frame)
            t = (frame - self.start) / self.fps
            if from_keys is not None:
                matrix = from_keys(frame)
            else:
                matrix = self.viewer.matrix_world
                if self.viewer_bone:
                    matrix = matrix @ self.viewer.pose.bones[self.viewer_bone].matrix
            location, rotation, _ = matrix.decompose()
            self.viewer_samples.append((t, tuple(location), _wxyz(rotation)))
            for samples, (obj, _id, _kind, _salience) in zip(self.target_samples, self.targets):
                location, rotation, _ = obj.matrix_world.decompose()
                samples.append((t, tuple(location), _wxyz(rotation)))
            moved = still_body if still else self._base_world() @ rest_inverse
            location, rotation, _ = moved.decompose()
            self.body_samples.append((t, tuple(location), _wxyz(rotation)))
            yield (frame - self.start + 1) / (self.end - self.start + 1)

    def baker_run(self, baker, folder):
        scene = None
        if self.targets:
            scene = core.scene_request([(self.viewer.name, "person", 1.0)] +
                                       [(t[1], t[2], t[3]) for t in self.targets], self.conversation)
        return core.BakerRun(baker, folder, self.head_request(), core.viewer_request(self.viewer_samples),
                             self.model, self.seed, self.fps, (self.end - self.start) / self.fps,
                             motion=core.motion_request(self.body_samples), key_errors=self.baker_key_errors,
                             scene=scene, targets=[core.viewer_request(s) for s in self.target_samples])


def _set_keys(curve, frames, values):
    curve.keyframe_points.add(len(frames))
    coordinates = [0.0] * (2 * len(frames))
    coordinates[0::2] = frames
    coordinates[1::2] = values
    curve.keyframe_points.foreach_set("co", coordinates)
    linear = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value
    curve.keyframe_points.foreach_set("interpolation", [linear] * len(frames))
    curve.update()


def _replace_keys(curve, frames, values):
    """New values for the keys at `frames` (which the curve has)."""
    by_frame = dict(zip(frames, values))
    points = curve.keyframe_points
    # Whole arrays through foreach_get/set: per-point RNA access costs more than the bake.
    arrays = {}
    for prop in ("co", "handle_left", "handle_right"):
        arrays[prop] = [0.0] * (2 * len(points))
        points.foreach_get(prop, arrays[prop])
    co = arrays["co"]
    for i in range(len(points)):
        frame = int(round(co[2 * i]))
        if frame in by_frame and abs(co[2 * i] - frame) < 1e-6:
            for values_of in arrays.values():
                values_of[2 * i + 1] = by_frame[frame]
    for prop, array in arrays.items():
        points.foreach_set(prop, array)
    curve.update()


def _rest_to_pose(bones, name):
    """A bone's rest offset from its parent (armature space): parent_rest^-1 @ rest."""
    bone = bones[name]
    if bone.parent is None:
        return bone.matrix_local.copy()
    return bone.parent.matrix_local.inverted() @ bone.matrix_local


def _parent_pose(armature, name):
    """The bone's parent's evaluated pose matrix (armature space), or identity."""
    parent = armature.data.bones[name].parent
    return armature.pose.bones[parent.name].matrix.copy() if parent is not None else mathutils.Matrix.Identity(4)


def write_actions(plan, track, viewer_samples=None):
    """Writes the bake into the scene: the only step that changes it. The
    baker did the retargeting (the track's "bones"); this keys its answer."""
    frames = [plan.start + k for k in range(len(track["frames"]["t"]))]
    baked = {bone["name"]: bone for bone in track["bones"]}
    # Rotation keys: every chosen bone, but aim targets, which get locations.
    rotated = {key: name for key, name in plan.bones.items()
               if not (plan.aim and key in ("left_eye", "right_eye"))}
    into = plan.into_action
    action = _user_action(plan.armature, plan.action_name) if into else _fresh_action(plan.action_name)
    new_curve = compat.ensure_fcurve if into else compat.new_fcurve
    set_keys = _merge_keys if into else _set_keys
    bone_paths = ['pose.bones["%s"]' % name for name in list(plan.bones.values()) + [l[0] for l in plan.lids]]
    curves = {}
    keyed = {}
    with compat.keying(plan.armature, action):
        for key, name in rotated.items():
            rotations = [(q[3], q[0], q[1], q[2]) for q in baked[name]["rotation"]]
            plan.armature.pose.bones[name].rotation_mode = "QUATERNION"
            path = 'pose.bones["%s"].rotation_quaternion' % name
            keyed[key] = rotations
            curves[key] = []
            # The frames the baker kept for this bone (reduced keys), or all.
            kept = baked[name].get("keys", range(len(frames)))
            for index in range(4):
                curve = new_curve(action, plan.armature, path, index)
                set_keys(curve, [frames[k] for k in kept], [rotations[k][index] for k in kept])
                curves[key].append(curve)
        if plan.aim:
            # Keyed once placed (below); made here, with the other curves.
            for key in ("left_eye", "right_eye"):
                path = 'pose.bones["%s"].location' % plan.bones[key]
                curves[key] = [new_curve(action, plan.armature, path, index) for index in range(3)]
        _key_lids(plan, action, frames, track["frames"]["blink"], new_curve, set_keys)
    if not into:
        place_on_gaze_track(plan.armature, action, frames[0], bone_paths)
    if plan.aim:
        to_armature = plan.rest_world.to_quaternion().inverted()  # the armature when the bake began
        oriented = {key: [to_armature @ mathutils.Quaternion(core.orientation_from_track(q))
                          for q in baked[name]["world_rotation"]]
                    for key, name in (("head", plan.bones["head"]), ("left_eye", plan.pivots["left_eye"]),
                                      ("right_eye", plan.pivots["right_eye"]))}
        located = _aim(plan, frames, oriented, curves, viewer_samples, keyed)
        for key in ("left_eye", "right_eye"):
            values, tolerance = located[key]
            for index in range(3):
                set_keys(curves[key][index], *_kept_keys(frames, values[index], tolerance))
    if plan.shape:
        keys, shape = plan.shape
        name = plan.action_name + "_blink"
        blink_action = _user_action(keys, name) if into else _fresh_action(name)
        path = 'key_blocks["%s"].value' % shape
        paths = [path]
        with compat.keying(keys, blink_action):
            curve = new_curve(blink_action, keys, path, 0)
            set_keys(*_weight_keys(plan, curve, frames, track["frames"]["blink"]))
            lid_pitch = track["frames"].get("lid_pitch_deg")
            if lid_pitch and plan.lid_shapes:
                up, down = core.lid_weights(lid_pitch, plan.lid_range_deg)
                for key, values in (("up", up), ("down", down)):
                    if key in plan.lid_shapes:
                        lid_path = 'key_blocks["%s"].value' % plan.lid_shapes[key]
                        set_keys(*_weight_keys(plan, new_curve(blink_action, keys, lid_path, 0), frames, values))
                        paths.append(lid_path)
        if not into:
            place_on_gaze_track(keys, blink_action, frames[0], paths)
    return action


def _kept_keys(frames, values, max_error):
    """(frames, values) of the keys a LINEAR channel keeps within `max_error`
    (holds exact); every frame where max_error is None (no reduction)."""
    if max_error is None:
        return frames, values
    kept = core.reduce_linear_keys(values, max_error)
    return [frames[k] for k in kept], [values[k] for k in kept]


def _weight_error(plan):
    return plan.key_errors[1] if plan.key_errors is not None else None


def _weight_keys(plan, curve, frames, values):
    """(curve, frames, values) of a weight channel: the keys within the weight
    error (holds exact), or every frame."""
    return (curve,) + _kept_keys(frames, values, _weight_error(plan))


def _key_lids(plan, action, frames, blink, new_curve, set_keys):
    """Lid bones blend from their rest pose to the captured closed pose by the
    blink curve: location and scale linearly, rotation by slerp; keyed where the
    blink keeps keys (its weight error bounds the blend's)."""
    if plan.lids:
        frames, blink = _kept_keys(frames, blink, _weight_error(plan))
    for name, location, rotation, scale in plan.lids:
        pose_bone = plan.armature.pose.bones[name]
        pose_bone.rotation_mode = "QUATERNION"
        closed = mathutils.Quaternion(rotation)
        rotations = [mathutils.Quaternion().slerp(closed, w) for w in blink]
        channels = (("location", [[w * location[i] for w in blink] for i in range(3)]),
                    ("rotation_quaternion", [[q[i] for q in rotations] for i in range(4)]),
                    ("scale", [[1.0 + w * (scale[i] - 1.0) for w in blink] for i in range(3)]))
        for prop, per_index in channels:
            path = 'pose.bones["%s"].%s' % (name, prop)
            for index, values in enumerate(per_index):
                set_keys(new_curve(action, plan.armature, path, index), frames, values)


def _user_action(datablock, name):
    """The datablock's active action, or a new one called `name` made active."""
    data = datablock.animation_data or datablock.animation_data_create()
    if data.action is None:
        compat.assign_action(datablock, bpy.data.actions.new(name))
    return data.action


def _merge_keys(curve, frames, values):
    """Keys over [frames[0], frames[-1]] replaced by ours (LINEAR); the curve's
    keys outside the range stay as they were."""
    first, last = frames[0] - 0.5, frames[-1] + 0.5
    inside = [point for point in curve.keyframe_points if first <= point.co[0] <= last]
    for point in reversed(inside):
        curve.keyframe_points.remove(point, fast=True)
    for frame, value in zip(frames, values):
        point = curve.keyframe_points.insert(frame, value, options={"FAST"})
        point.interpolation = "LINEAR"
    curve.update()


def _only_the_gaze_animates(armature):
    """Nothing but the gaze track animates the armature (drivers on constant
    inputs, as Rigify's, allowed): its bones' relations are the same on every
    frame, so probing a few frames tells them."""
    data = armature.animation_data
    if data is None or data.action is not None or armature.parent is not None or len(armature.constraints) > 0:
        return False
    return all(track.name == GAZE_TRACK for track in data.nla_tracks)


def _probe_frames(frames):
    count = len(frames)
    return sorted({frames[0], frames[count // 4], frames[count // 2], frames[(3 * count) // 4], frames[-1]})


def _all_close(matrices, tolerance=1e-5):
    first = matrices[0]
    return all(abs(m[i][j] - first[i][j]) <= tolerance for m in matrices[1:] for i in range(4) for j in range(4))


def _rotation_close(matrices, tolerance=1e-5):
    first = matrices[0].to_quaternion()
    return all(first.rotation_difference(m.to_quaternion()).angle <= tolerance for m in matrices[1:])


def _aim(plan, frames, oriented, curves, viewer_samples, keyed):
    """Aim-target rigs (Rigify, Auto-Rig Pro): the head is corrected for the
    parent it really has (Rigify's head follows its own MCH chain, not the
    neck), then each eye target is placed on the eye's gaze line at the
    viewer's distance. Gives per eye target its locations per frame (three
    lists, in its parent's frame) and the largest change of any one that
    keeps the eye within plan.target_error_deg (key_target_tolerance; None
    without key reduction).

    Through the evaluated rig: frame by frame in general; when nothing but the
    gaze animates the armature, the rig is evaluated at five probe frames
    only, and if the head's parent is fixed and the targets' parents and the
    eye centres ride rigidly on the head there, those relations are used for
    every frame (else frame by frame)."""
    aim = _AimRig(plan, frames, oriented, keyed)
    original = plan.scene.frame_current
    try:
        aim.correct_head(curves["head"])
        riding = aim.riding_on_the_head()
        values, reach = aim.eye_targets(viewer_samples, riding)
    finally:
        plan.scene.frame_set(original)
    if plan.target_error_deg is None:
        return {key: (values[key], None) for key in _EYES}
    return {key: (values[key], core.key_target_tolerance(plan.target_error_deg, reach[key])) for key in _EYES}


_EYES = ("left_eye", "right_eye")


class _AimRig:
    """An aim-target rig as _aim evaluates it, one step per method."""

    def __init__(self, plan, frames, oriented, keyed):
        self.plan, self.frames, self.oriented, self.keyed = plan, frames, oriented, keyed
        self.scene, self.armature = plan.scene, plan.armature
        self.bones = self.armature.data.bones
        self.head = plan.bones["head"]
        self.neck = plan.bones.get("neck")
        self.wanted_head = oriented["head"]  # armature space, as the baker retargeted it
        self.probes = (_probe_frames(frames) if len(frames) > 10 and _only_the_gaze_animates(self.armature)
                       else None)

    def target_frame(self, key):
        target_bone = self.plan.bones[key]
        return _parent_pose(self.armature, target_bone) @ _rest_to_pose(self.bones, target_bone)

    def body_turn(self):
        """The body's rotation from its rest pose at the current frame
        (armature space): the baker aimed from the moved body, and the rig's
        head and eyes do not always hang from it (Rigify's head follows the torso)."""
        base = self.plan.base_bone
        if base is None:
            return mathutils.Quaternion()
        return (self.armature.pose.bones[base].matrix.to_quaternion() @
                self.bones[base].matrix_local.to_quaternion().inverted())

    def correct_head(self, head_curves):
        """The head as if it hung from the neck: rotated from its real parent."""
        armature, bones, head, neck = self.armature, self.bones, self.head, self.neck
        if neck is None or bones[head].parent is None or bones[head].parent.name == neck:
            return
        fixed_parent = None
        if self.probes:
            sampled = []
            for frame in self.probes:
                self.scene.frame_set(frame)
                sampled.append(_parent_pose(armature, head) @ _rest_to_pose(bones, head))
            if _rotation_close(sampled):  # only its rotation matters here
                fixed_parent = sampled[0]
        values = [[], [], [], []]
        previous = None
        for k, frame in enumerate(self.frames):
            if fixed_parent is None:
                self.scene.frame_set(frame)
                parent = _parent_pose(armature, head) @ _rest_to_pose(bones, head)
                wanted = self.body_turn() @ self.wanted_head[k]
            else:
                parent, wanted = fixed_parent, self.wanted_head[k]
            basis = (parent.to_quaternion().inverted() @ wanted).normalized()
            if previous is not None and basis.dot(previous) < 0.0:
                basis = -basis
            previous = basis
            for index in range(4):
                values[index].append(basis[index])
        for index in range(4):
            _replace_keys(head_curves[index], self.frames, values[index])

    def riding_on_the_head(self):
        """Rigid on the head? Then the targets' parents and the eye centres
        follow the head as asked, frame by frame, without evaluating the rig:
        (the neck's parent or None, the head's offset, per eye (target
        relation, eye centre)); None when they do not. The head's position
        rides on the neck (as keyed) when there is one."""
        if not self.probes:
            return None
        armature, bones, head, neck = self.armature, self.bones, self.head, self.neck
        neck_parents, head_offsets, relations, ok = [], [], {key: ([], []) for key in _EYES}, True
        for frame in self.probes:
            self.scene.frame_set(frame)
            k = frame - self.frames[0]
            now = armature.pose.bones[head].matrix.copy()
            ok = ok and _rotation_close([now, self.wanted_head[k].to_matrix().to_4x4()])
            if neck is not None:
                neck_parents.append(_parent_pose(armature, neck) @ _rest_to_pose(bones, neck))
                head_offsets.append(mathutils.Matrix.Translation(
                    armature.pose.bones[neck].matrix.inverted() @ now.translation))
            else:
                head_offsets.append(mathutils.Matrix.Translation(now.translation))
            inverse = now.inverted()
            for key in _EYES:
                relations[key][0].append(inverse @ self.target_frame(key))
                relations[key][1].append(mathutils.Matrix.Translation(
                    inverse @ armature.pose.bones[self.plan.pivots[key]].matrix.translation))
        ok = ok and _all_close(head_offsets) and (neck is None or _all_close(neck_parents))
        ok = ok and all(_all_close(r[0]) and _all_close(r[1]) for r in relations.values())
        if not ok:
            return None
        return (neck_parents[0] if neck is not None else None, head_offsets[0].to_translation(),
                {key: (relations[key][0][0], relations[key][1][0].to_translation()) for key in _EYES})

    def eye_targets(self, viewer_samples, riding):
        """The eye targets on the gaze lines: per eye its locations (three
        lists, in its parent's frame) and the least gaze distance per unit
        of location."""
        armature, head = self.armature, self.head

        def head_position(k):
            neck_parent, offset, _ = riding
            if neck_parent is None:
                return offset
            basis = mathutils.Quaternion(self.keyed["neck"][k]).to_matrix().to_4x4()
            return (neck_parent @ basis) @ offset

        values = {key: [[], [], []] for key in _EYES}
        reach = {key: math.inf for key in _EYES}
        world_inverse = armature.matrix_world.inverted()
        for k, frame in enumerate(self.frames):
            if riding is None:
                self.scene.frame_set(frame)
                world_inverse = armature.matrix_world.inverted()  # the armature may walk
                turn = self.body_turn()
                head_now = armature.pose.bones[head].matrix.to_quaternion()
                # The head as evaluated, over what the bake asked of it.
                residual = head_now @ (turn @ self.wanted_head[k]).inverted() @ turn
            else:
                head_now = mathutils.Matrix.Translation(head_position(k)) @ self.wanted_head[k].to_matrix().to_4x4()
                residual = mathutils.Quaternion()
            viewer = world_inverse @ mathutils.Vector(viewer_samples[k][1])
            for key in _EYES:
                pivot = self.plan.pivots[key]
                eye = residual @ self.oriented[key][k]
                forward = (eye @ mathutils.Vector((0.0, 1.0, 0.0))).normalized()
                if riding is None:
                    centre = armature.pose.bones[pivot].matrix.translation
                    frame_of_target = self.target_frame(key)
                else:
                    relation, offset = riding[2][key]
                    centre = head_now @ offset
                    frame_of_target = head_now @ relation
                distance = max(0.05, (viewer - centre).length)
                target = centre + forward * distance
                location = frame_of_target.inverted() @ target
                for index in range(3):
                    values[key][index].append(location[index])
                reach[key] = min(reach[key], distance / _frobenius(frame_of_target.to_3x3()))
        return values, reach


def _frobenius(matrix):
    """At least the most the 3x3 `matrix` lengthens any vector."""
    return math.sqrt(sum(matrix[i][j] ** 2 for i in range(3) for j in range(3)))


GAZE_TRACK = "gazebake"


def _fresh_action(name):
    """A new, empty action called `name`; a previous gaze action of that name
    is removed (the bake replaces it, and only it)."""
    old = bpy.data.actions.get(name)
    if old is not None:
        for datablock in _users_of(old):
            _forget_gaze(datablock, old)
        bpy.data.actions.remove(old)
    return bpy.data.actions.new(name)


def _users_of(action):
    found = []
    for collection in (bpy.data.objects, bpy.data.shape_keys):
        for datablock in collection:
            data = datablock.animation_data
            if data is None:
                continue
            if data.action == action or any(strip.action == action
                                            for track in data.nla_tracks for strip in track.strips):
                found.append(datablock)
    return found


def _forget_gaze(datablock, action):
    data = datablock.animation_data
    if data.action == action:
        data.action = None
    for track in list(data.nla_tracks):
        if track.name == GAZE_TRACK or any(strip.action == action for strip in track.strips):
            data.nla_tracks.remove(track)


def place_on_gaze_track(datablock, action, first_frame, driven_paths):
    """Puts the gaze `action` on its own NLA track, above everything the user
    has. The user's active action stays active unless it animates what the gaze
    drives; then it is pushed down into a strip of its own (as Blender's Push
    Down does), so the rig plays both and the gaze wins where they overlap."""
    data = datablock.animation_data or datablock.animation_data_create()
    user_action = data.action
    for track in list(data.nla_tracks):
        if track.name == GAZE_TRACK:
            data.nla_tracks.remove(track)
    if user_action is not None and user_action != action:
        touched = any(curve.data_path.startswith(tuple(driven_paths))
                      for curve in compat.fcurves(user_action, datablock))
        if touched:
            slot = compat.active_slot(datablock)
            down = data.nla_tracks.new()
            down.name = user_action.name
            strip = down.strips.new(user_action.name, int(user_action.frame_range[0]), user_action)
            compat.set_strip_slot(strip, slot)
            data.action = None
            user_action = None
    track = data.nla_tracks.new()
    track.name = GAZE_TRACK
    strip = track.strips.new(action.name, int(first_frame), action)
    compat.set_strip_slot(strip, compat.slot_for(action, datablock))
    strip.blend_type = "REPLACE"
    strip.extrapolation = "NOTHING"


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
    prefix = 'pose.bones["%s"].' % name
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
        self.folder = self.keep_files or core.new_request_folder()
        os.makedirs(self.folder, exist_ok=True)
        self.original_frame = context.scene.frame_current
        self.run = None

    def _finish(self, context, track):
        """Writes the bake: the only step that changes the scene."""
        action = write_actions(self.plan, track, self.plan.viewer_samples)
        self.report({"INFO"}, "Bake Gaze: wrote %s (%d frames)" % (action.name, self.plan.end - self.plan.start + 1))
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
                for fraction in self.plan.sampling():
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
        self.steps = self.plan.sampling()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self.timer = wm.event_timer_add(0.001, window=context.window)
        wm.modal_handler_add(self)
        self._status(context, "sampling the viewer, 0%")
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
        wm = context.window_manager
        try:
            if self.steps is not None:
                # About a twentieth of a second of sampling per timer event.
                deadline = time.monotonic() + 0.05
                for fraction in self.steps:
                    wm.progress_update(50 * fraction)
                    if time.monotonic() > deadline:
                        self._status(context, "sampling the viewer, %d%%" % (100 * fraction))
                        return {"RUNNING_MODAL"}
                self.steps = None
                context.scene.frame_set(self.original_frame)
                self.run = self.plan.baker_run(self.baker, self.folder)
                self.run.start()
                self._status(context, "baking")
                return {"RUNNING_MODAL"}
            track = self.run.poll()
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
