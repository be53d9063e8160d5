"""Sampling the scene for a bake: the viewer's world pose, the other targets'
and the body's motion, frame by frame, evaluating the scene only where it must."""
import mathutils

from . import compat, core
from .plan import wxyz


def _base_world(plan):
    """The neck base's evaluated world matrix at the current frame."""
    if plan.base_bone is None:
        return plan.armature.matrix_world.copy()
    return plan.armature.matrix_world @ plan.armature.pose.bones[plan.base_bone].matrix


def _viewer_from_keys(plan):
    """A function of the frame giving the viewer's world matrix from its
    F-curves, when keys alone move it (no parent, constraints, drivers,
    NLA or delta transforms); else None (then the scene is evaluated)."""
    viewer = plan.viewer
    data = viewer.animation_data
    if plan.viewer_bone or viewer.parent is not None or len(viewer.constraints) > 0:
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


def _body_is_still(plan):
    """Nothing moves the armature's body: no action or NLA track of the
    user's (a previous gaze track moves only what the gaze drives), no
    parent or object constraints, and drivers (Rigify has many) that do
    not read the frame."""
    armature = plan.armature
    data = armature.animation_data
    if armature.parent is not None or len(armature.constraints) > 0:
        return False
    if data is None:
        return True
    if data.action is not None or any(track.name != core.GAZE_TRACK for track in data.nla_tracks):
        return False
    return not any("frame" in driver.driver.expression for driver in data.drivers)


def sample(plan, evaluate_everything=False):
    """Samples frame by frame (a generator, so a modal bake can stop
    between frames): per frame the viewer's world pose, and the body's
    motion (the neck base's world transform relative to its rest pose at
    bake time), appended to plan.viewer_samples and plan.body_samples.
    Yields the fraction done; the caller restores the current frame.

    The scene is evaluated (frame_set) only when it must be: a viewer moved
    by keys alone is read from its F-curves, and a still body is sampled once."""
    if plan.base_bone is None:
        rest = plan.rest_world
    else:
        rest = plan.rest_world @ plan.armature.data.bones[plan.base_bone].matrix_local
    rest_inverse = rest.inverted()
    # Other targets are read from the evaluated scene.
    from_keys = None if evaluate_everything or plan.targets else _viewer_from_keys(plan)
    still = not evaluate_everything and _body_is_still(plan)
    still_body = _base_world(plan) @ rest_inverse if still else None
    plan.viewer_samples, plan.body_samples = [], []
    plan.target_samples = [[] for _ in plan.targets]
    # Over the user's animation: the head's own keys per frame (its basis and
    # its armature-space pose) and the armature's world matrix, the gaze of
    # an earlier bake muted meanwhile.
    plan.user_head_basis, plan.user_head, plan.armature_world = [], [], []
    muted = _mute_gaze(plan.armature) if plan.layered else []
    try:
        yield from _sample_frames(plan, from_keys, still, still_body, rest_inverse)
    finally:
        for track in muted:
            track.mute = False


def _mute_gaze(armature):
    """Mutes the armature's gaze tracks that play; gives them, to unmute."""
    data = armature.animation_data
    tracks = [t for t in data.nla_tracks if t.name == core.GAZE_TRACK and not t.mute] if data else []
    for track in tracks:
        track.mute = True
    return tracks


def _sample_frames(plan, from_keys, still, still_body, rest_inverse):
    scene = plan.scene
    head = plan.armature.pose.bones[plan.bones["head"]]
    for frame in range(plan.start, plan.end + 1):
        if from_keys is None or not still:
            scene.frame_set(frame)
        t = (frame - plan.start) / plan.fps
        if from_keys is not None:
            matrix = from_keys(frame)
        else:
            matrix = plan.viewer.matrix_world
            if plan.viewer_bone:
                matrix = matrix @ plan.viewer.pose.bones[plan.viewer_bone].matrix
        location, rotation, _ = matrix.decompose()
        plan.viewer_samples.append((t, tuple(location), wxyz(rotation)))
        for samples, (obj, _id, _kind, _salience) in zip(plan.target_samples, plan.targets):
            location, rotation, _ = obj.matrix_world.decompose()
            samples.append((t, tuple(location), wxyz(rotation)))
        moved = still_body if still else _base_world(plan) @ rest_inverse
        location, rotation, _ = moved.decompose()
        plan.body_samples.append((t, tuple(location), wxyz(rotation)))
        if plan.layered:
            plan.user_head_basis.append(head.matrix_basis.to_quaternion())
            plan.user_head.append(head.matrix.copy())
            plan.armature_world.append(plan.armature.matrix_world.copy())
        yield (frame - plan.start + 1) / (plan.end - plan.start + 1)

