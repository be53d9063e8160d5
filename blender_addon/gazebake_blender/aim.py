"""Aim-target rigs (Rigify, Auto-Rig Pro): the head corrected for the parent
it really has, and the eye targets placed on the gaze lines."""
import math

import mathutils

from . import core, fcurves
from .plan import animated_bones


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


def _only_the_gaze_animates(armature):
    """Nothing but the gaze track animates the armature (drivers on constant
    inputs, as Rigify's, allowed): its bones' relations are the same on every
    frame, so probing a few frames tells them."""
    data = armature.animation_data
    if data is None or data.action is not None or armature.parent is not None or len(armature.constraints) > 0:
        return False
    return all(track.name == core.GAZE_TRACK for track in data.nla_tracks)


def probe_frames(frames):
    """The frames the rig is checked at (sampling evaluates them too)."""
    count = len(frames)
    return sorted({frames[0], frames[count // 4], frames[count // 2], frames[(3 * count) // 4], frames[-1]})


def _all_close(matrices, tolerance=1e-5):
    first = matrices[0]
    return all(abs(m[i][j] - first[i][j]) <= tolerance for m in matrices[1:] for i in range(4) for j in range(4))


def _rotation_close(matrices, tolerance=1e-5):
    first = matrices[0].to_quaternion()
    return all(first.rotation_difference(m.to_quaternion()).angle <= tolerance for m in matrices[1:])


def aim(plan, frames, oriented, curves, viewer_samples, keyed):
    """Aim-target rigs (Rigify, Auto-Rig Pro): the head is corrected for the
    parent it really has (Rigify's head follows its own MCH chain, not the
    neck), then each eye target is placed on the eye's gaze line at the
    viewer's distance. Gives per eye target its locations per frame (three
    lists, in its parent's frame) and the largest change of any one that
    keeps the eye within plan.target_error_deg (key_target_tolerance; None
    without key reduction).

    Through the evaluated rig: frame by frame in general; when nothing but the
    gaze animates the armature, or the gaze goes over the user's animation
    and that moves nothing on the eyes' side, the rig is evaluated at five
    probe frames only, and if the head's parent is fixed and the targets'
    parents and the eye centres ride rigidly on the head there, those
    relations are used for every frame (else frame by frame)."""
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
        # Probed (the rig evaluated at a few frames only) when nothing but the
        # gaze animates the armature, or when the gaze goes over the user's
        # animation and that animation moves nothing on the eyes' side.
        self.layered = plan.layered
        self.probes = (probe_frames(frames) if len(frames) > 10 and (
            _only_the_gaze_animates(self.armature) or (self.layered and not self._eye_side_animated()))
            else None)

    def _eye_side_animated(self):
        """Whether the user's animation moves a bone between the eyes and the
        head: the eye targets and pivots and their parents, up to the head
        and its parents (which the samples follow)."""
        bones, head_side = self.bones, set()
        bone = bones[self.head]
        while bone is not None:
            head_side.add(bone.name)
            bone = bone.parent
        eye_side = set()
        for name in [self.plan.bones[key] for key in _EYES] + [self.plan.pivots[key] for key in _EYES]:
            bone = bones[name]
            while bone is not None and bone.name not in head_side:
                eye_side.add(bone.name)
                bone = bone.parent
        return bool(animated_bones(self.armature, sorted(eye_side)))

    def target_frame(self, key):
        target_bone = self.plan.bones[key]
        return _parent_pose(self.armature, target_bone) @ _rest_to_pose(self.bones, target_bone)

    def body_turn(self, k):
        """The body's rotation from its rest pose at the current frame k
        (armature space): the baker aimed from the moved body, and the rig's
        head and eyes do not always hang from it (Rigify's head follows the
        torso). Over the user's animation the body is the user's head, as
        sampled before the gaze was keyed."""
        base = self.plan.base_bone
        if self.layered:
            return self.plan.user_head[k].to_quaternion() @ self.bones[base].matrix_local.to_quaternion().inverted()
        if base is None:
            return mathutils.Quaternion()
        return (self.armature.pose.bones[base].matrix.to_quaternion() @
                self.bones[base].matrix_local.to_quaternion().inverted())

    def correct_head(self, head_curves):
        """The head as if it hung from the neck: rotated from its real parent.
        (Over the user's animation the head rides on its own parent already.)"""
        armature, bones, head, neck = self.armature, self.bones, self.head, self.neck
        if neck is None or bones[head].parent is None or bones[head].parent.name == neck or self.layered:
            return
        fixed_parent = None
        if self.probes:
            sampled = []
            for frame in self.probes:
                self.scene.frame_set(frame)
                sampled.append(_parent_pose(armature, head) @ _rest_to_pose(bones, head))
            if _rotation_close(sampled):  # only its rotation matters here
                fixed_parent = sampled[0]
        bases = []
        previous = None
        for k, frame in enumerate(self.frames):
            if fixed_parent is None:
                self.scene.frame_set(frame)
                parent = _parent_pose(armature, head) @ _rest_to_pose(bones, head)
                wanted = self.body_turn(k) @ self.wanted_head[k]
            else:
                parent, wanted = fixed_parent, self.wanted_head[k]
            basis = (parent.to_quaternion().inverted() @ wanted).normalized()
            if previous is not None and basis.dot(previous) < 0.0:
                basis = -basis
            previous = basis
            bases.append(tuple(basis))
        _, channels = fcurves.rotation_channels(armature.pose.bones[head].rotation_mode, bases)
        for curve, values in zip(head_curves, channels):
            fcurves.replace_keys(curve, self.frames, values)

    def riding_on_the_head(self):
        """Rigid on the head? Then the targets' parents and the eye centres
        follow the head as asked, frame by frame, without evaluating the rig:
        (the neck's parent or None, the head's offset, per eye (target
        relation, eye centre)); None when they do not. The head's position
        rides on the neck (as keyed) when there is one; over the user's
        animation it is where the user's animation puts it (sampled)."""
        if not self.probes:
            return None
        armature, bones, head, neck = self.armature, self.bones, self.head, self.neck
        neck_parents, head_offsets, relations, ok = [], [], {key: ([], []) for key in _EYES}, True
        for frame in self.probes:
            self.scene.frame_set(frame)
            k = frame - self.frames[0]
            now = armature.pose.bones[head].matrix.copy()
            if self.layered:
                # The head as sampled from the user's animation, turned by the gaze.
                wanted = self.body_turn(k) @ self.wanted_head[k]
                ok = ok and _rotation_close([now, wanted.to_matrix().to_4x4()])
                ok = ok and (now.translation - self.plan.user_head[k].translation).length <= 1e-5
            else:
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
        ok = ok and (self.layered or _all_close(head_offsets)) and (neck is None or _all_close(neck_parents))
        ok = ok and all(_all_close(r[0]) and _all_close(r[1]) for r in relations.values())
        if not ok:
            return None
        return (neck_parents[0] if neck is not None else None,
                None if self.layered else head_offsets[0].to_translation(),
                {key: (relations[key][0][0], relations[key][1][0].to_translation()) for key in _EYES})

    def eye_targets(self, viewer_samples, riding):
        """The eye targets on the gaze lines: per eye its locations (three
        lists, in its parent's frame) and the least gaze distance per unit
        of location."""
        armature, head = self.armature, self.head

        def head_position(k):
            neck_parent, offset, _ = riding
            if self.layered:
                return self.plan.user_head[k].translation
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
                turn = self.body_turn(k)
                head_now = armature.pose.bones[head].matrix.to_quaternion()
                # The head as evaluated, over what the bake asked of it.
                residual = head_now @ (turn @ self.wanted_head[k]).inverted() @ turn
            elif self.layered:
                world_inverse = self.plan.armature_world[k].inverted()
                turn = self.body_turn(k)
                head_now = mathutils.Matrix.Translation(head_position(k)) @ \
                    (turn @ self.wanted_head[k]).to_matrix().to_4x4()
                residual = turn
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

