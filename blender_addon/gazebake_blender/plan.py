"""What a bake needs, checked before the scene is touched: the bones, shapes,
viewer, range, scene, keys, action and model (Plan), and the baker's request."""
import bpy
import mathutils

from . import compat, core, fcurves


def wxyz(q):
    """A mathutils quaternion as the (w, x, y, z) tuple core.py takes."""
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
        # Said after the bake: a take without blinks looks dead, and nothing else shows why.
        self.blink_warning = None if self.shape or self.lids else (
            "wrote no blinks: choose a Blink Mesh and its shape key, or capture the closed lid bones")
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
        self.every_frame = s.sample_every_frame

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
        self._plan_layer(s)

    def _plan_layer(self, s):
        """Gaze over the user's animation: where the user (or mocap) animates
        a bone the gaze would drive (head, neck, the torso for models that
        turn it) and Head Motion is Over Your Animation, those keep their motion; the baker aims from the animated head (the body's
        motion is the head's) and the head bone gets only the turn the gaze
        adds (keyed on every frame: it rides on the user's keys)."""
        # The bones the gaze would drive (the torso only for models that turn it).
        chain = [self.bones[key] for key in ("head", "neck", "torso") if key in self.bones]
        self.animated = animated_bones(self.armature, chain) if s.head_motion == "OVER" else []
        self.layered = bool(self.animated)
        if not self.layered:
            return
        self.bones.pop("neck", None)
        self.bones.pop("torso", None)
        self.neck_share = 0.0
        self.base_bone = self.bones["head"]

    def _plan_scene(self, scene, s):
        """Other targets make a scene: the viewer is its first person, each
        target named by its object's name; who speaks when from the markers
        or a text file."""
        self.targets = []  # (object, id, kind, salience) after the viewer
        self.conversation = []
        # With Sound Strips: the recordings, for the conversation the baker detects (speech.py).
        self.sound_strips = None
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
        elif s.conversation == "SOUND":
            self.sound_strips = self._speaking_strips(scene, speakers)
        elif s.conversation == "FILE":
            path = bpy.path.abspath(s.conversation_file)
            try:
                with open(path) as f:
                    text = f.read()
            except OSError as error:
                raise core.BakeError("cannot read the speaking file '%s': %s" % (path, error.strerror))
            self.conversation = core.conversation_from_text(text, path, speakers)

    def _speaking_strips(self, scene, speakers):
        """The sound strips named after a speaker: (speaker, file, the frame
        its sound starts at, its first and last frame shown + 1)."""
        out = []
        for strip in compat.sound_strips(scene):
            if strip.name not in speakers or strip.sound is None:
                continue
            if strip.sound.packed_file is not None:
                raise core.BakeError("the sound of strip '%s' is packed into the .blend: unpack it to a file "
                                     "(File > External Data > Unpack Resources)" % strip.name)
            out.append((strip.name, bpy.path.abspath(strip.sound.filepath, library=strip.sound.library),
                        strip.frame_start, strip.frame_final_start, strip.frame_final_end))
        if not out:
            raise core.BakeError("no sound strip is named after the viewer, a target or 'self' "
                                 "(Speaking: Sound Strips)")
        return out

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
        orientations of those and of the head, which the targets are placed
        from (and the head's when it turns over the user's animation)."""
        bones = self.armature.data.bones
        armature = self.armature.matrix_world.to_quaternion()
        listed, out = [], []
        rotated = [key for key in ("torso", "neck", "head", "left_eye", "right_eye")
                   if key in self.bones and not (self.aim and key in ("left_eye", "right_eye"))]
        entries = [(key, self.bones[key], (self.aim or self.layered) and key == "head") for key in rotated]
        entries += [(key, self.pivots[key], True) for key in ("left_eye", "right_eye") if self.aim]
        for key, name, world in entries:
            bone = bones[name]
            parent = bone.parent
            entry = {"name": name, "drives": key,
                     "rest_rotation": core.orientation_request(wxyz(armature @ bone.matrix_local.to_quaternion())),
                     "parent_rest_rotation": core.orientation_request(wxyz(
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

    def baker_run(self, baker, folder):
        scene = None
        if self.targets:
            scene = core.scene_request([(self.viewer.name, "person", 1.0)] +
                                       [(t[1], t[2], t[3]) for t in self.targets], self.conversation)
        return core.BakerRun(baker, folder, self.head_request(), core.viewer_request(self.viewer_samples),
                             self.model, self.seed, self.fps, (self.end - self.start) / self.fps,
                             motion=core.motion_request(self.body_samples), key_errors=self.baker_key_errors,
                             scene=scene, targets=[core.viewer_request(s) for s in self.target_samples])


def animated_bones(armature, names):
    """Those of the bones `names` that the armature's own animation moves: F-curves
    of its active action or of its NLA strips (not the gaze's), or drivers that
    read the frame (Rigify's many drivers read its switches, which are keyed
    on the bones they belong to when animated)."""
    data = armature.animation_data
    if data is None:
        return []
    actions = [data.action] if data.action is not None else []
    actions += [strip.action for track in data.nla_tracks if track.name != core.GAZE_TRACK
                for strip in track.strips if strip.action is not None]
    paths = [curve.data_path for action in actions for curve in compat.fcurves(action, armature)]
    paths += [driver.data_path for driver in data.drivers if "frame" in driver.driver.expression]
    return [name for name in names if any(path.startswith(fcurves.bone_path(name) + ".") for path in paths)]
