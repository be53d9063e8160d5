"""Sampling the scene for a bake: the viewer's world pose, the other targets'
and the body's motion, frame by frame, evaluating the scene only where it must.

Where the scene must be evaluated (a rig that moves, a viewer with
constraints), it is evaluated at every GRID_FRAMES-th frame, at the
midpoint of each two (whose check error, the evaluated transforms against
their interpolation from the frames around, splits the interval where it
exceeds CHECK_FACTOR times the tolerances(), down to every frame), and at
the keys of the animation that moves the rig's head and eyes or the viewer
where the motion bends or interpolation through those frames would miss
them; the frames between are interpolated (docs/blender.md). Sample Every Frame evaluates
every frame, for rigs whose pose depends on the order frames play in."""
import math

import mathutils

from . import aim, compat, core, fcurves, interpolation
from .plan import wxyz

GRID_FRAMES = 32
# A midpoint's check error is the interpolation's without it; with it added
# the error is about a sixteenth of that (fourth order, halved spacing), so an
# interval is kept when that check is within CHECK_FACTOR times the
# tolerances: a margin of four (measured: test_sampling.py, docs/performance.md).
CHECK_FACTOR = 4.0
# A key this far from its curve's keys either side is where the motion bends
# (frames): its curve is smooth on each side, not across it.
BEND_FRAMES = 8
# The sampling's share of the bake's rotation error (Max Rotation Error),
# and its rotation error when every frame is keyed (degrees).
ERROR_SHARE = 0.5
UNREDUCED_ERROR_DEG = 0.01


def tolerances(plan):
    """The errors interpolated samples may have (interpolation.Tolerances)."""
    error_deg = plan.key_errors[0] * ERROR_SHARE if plan.key_errors else UNREDUCED_ERROR_DEG
    return interpolation.Tolerances(error_deg)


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
    by keys alone is read from its F-curves, a still body is sampled once,
    and the rest at the frames the module's note says (every frame with
    plan.every_frame). evaluate_everything evaluates every frame and reads
    everything from it (the reference the tests compare with). Records the
    evaluated frames, in order, in plan.evaluated_frames."""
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
        yield from _sample_frames(plan, from_keys, still, still_body, rest_inverse,
                                  evaluate_everything or plan.every_frame)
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


def _sample_frames(plan, from_keys, still, still_body, rest_inverse, every_frame):
    scene = plan.scene
    head = plan.armature.pose.bones[plan.bones["head"]]
    frames = range(plan.start, plan.end + 1)

    def read():
        """The transforms only the evaluated scene gives, at the current frame."""
        matrices = []
        if from_keys is None:
            matrix = plan.viewer.matrix_world
            if plan.viewer_bone:
                matrix = matrix @ plan.viewer.pose.bones[plan.viewer_bone].matrix
            matrices.append(matrix)
        matrices += [obj.matrix_world for obj, _id, _kind, _salience in plan.targets]
        if not still:
            matrices.append(_base_world(plan) @ rest_inverse)
        if plan.layered:
            matrices += [head.matrix_basis, head.matrix, plan.armature.matrix_world]
        return [m.copy() for m in matrices]

    evaluated = {}  # frame: the matrices read()
    breaks = []  # frames where the motion may bend (interpolation.cubic)
    if from_keys is None or not still:
        if every_frame:
            for frame in frames:
                scene.frame_set(frame)
                evaluated[frame] = read()
                yield 0.99 * (frame - plan.start + 1) / len(frames)
        else:
            yield from _evaluate_adaptively(plan, read, evaluated, breaks)
    plan.evaluated_frames = sorted(evaluated)
    between = _interpolated(plan, evaluated, breaks)
    for k, frame in enumerate(frames):
        t = k / plan.fps
        if frame in evaluated:
            transforms = [(m, *m.decompose()) for m in evaluated[frame]]
        else:  # nothing to interpolate when the scene needs no evaluation
            transforms = between.get(frame, ())
        transforms = iter(transforms)
        if from_keys is not None:
            location, rotation, _ = from_keys(frame).decompose()
        else:
            _, location, rotation, _ = next(transforms)
        plan.viewer_samples.append((t, tuple(location), wxyz(rotation)))
        for samples in plan.target_samples:
            _, location, rotation, _ = next(transforms)
            samples.append((t, tuple(location), wxyz(rotation)))
        if still:
            location, rotation, _ = still_body.decompose()
        else:
            _, location, rotation, _ = next(transforms)
        plan.body_samples.append((t, tuple(location), wxyz(rotation)))
        if plan.layered:
            basis, user_head, armature_world = next(transforms), next(transforms), next(transforms)
            plan.user_head_basis.append(basis[0].to_quaternion())
            plan.user_head.append(user_head[0])
            plan.armature_world.append(armature_world[0])
        if frame not in evaluated and k % 256 == 255:
            yield 0.99 + 0.01 * k / len(frames)
    yield 1.0


def _row(matrices):
    """The matrices as a row of transforms (interpolation.py)."""
    row = []
    for matrix in matrices:
        location, rotation, scale = matrix.decompose()
        row += [*location, *wxyz(rotation), *scale]
    return row


def _interpolated(plan, evaluated, breaks):
    """Per frame not evaluated, its transforms interpolated from the evaluated
    frames, each (matrix, location, rotation, scale) as mathutils gives them
    (the matrix only for the user's head and armature, which need it)."""
    knots = sorted(evaluated)
    wanted = [f for f in range(plan.start, plan.end + 1) if f not in evaluated]
    if not knots or not wanted:
        return {}
    rows = interpolation.aligned([_row(evaluated[f]) for f in knots])
    values = interpolation.normalised(interpolation.cubic(knots, rows, wanted, breaks)).tolist()
    count = len(evaluated[knots[0]])
    with_matrix = range(count - 3, count) if plan.layered else range(0)
    out = {}
    for frame, row in zip(wanted, values):
        transforms = []
        for index, first in enumerate(range(0, len(row), interpolation.WIDTH)):
            location, rotation = row[first:first + 3], mathutils.Quaternion(row[first + 3:first + 7])
            scale = row[first + 7:first + 10]
            matrix = mathutils.Matrix.LocRotScale(location, rotation, scale) if index in with_matrix else None
            transforms.append((matrix, location, rotation, scale))
        out[frame] = transforms
    return out


def _evaluate_adaptively(plan, read, evaluated, breaks):
    """Evaluates the scene at the frames the module's note says, putting
    read() of each in evaluated and the frames where the motion may bend in
    breaks; yields the fraction done (an estimate)."""
    scene, first, last = plan.scene, plan.start, plan.end
    knots = set(range(first, last + 1, GRID_FRAMES)) | {last} | set(aim.probe_frames(list(range(first, last + 1))))
    allowed = tolerances(plan)
    checked = interpolation.Tolerances(math.degrees(allowed.rotation) * CHECK_FACTOR)
    keyed, bends = _key_frames(plan, sorted(knots | set(range(first, last + 1, GRID_FRAMES // 2))), allowed.channel)
    knots |= keyed | bends
    breaks.extend(sorted(bends))
    estimate = 2 * len(knots)
    rows = {}  # frame: _row of its evaluated matrices

    def evaluate(frame):
        scene.frame_set(frame)
        evaluated[frame] = read()
        rows[frame] = _row(evaluated[frame])
        return min(0.99, 0.99 * len(evaluated) / estimate)

    for frame in sorted(knots):
        yield evaluate(frame)
    ordered = sorted(knots)
    pending = [(a, b) for a, b in zip(ordered, ordered[1:]) if b - a > 1]
    while pending:
        midpoints = [(a + b) // 2 for a, b in pending]
        ordered = sorted(evaluated)
        predicted = interpolation.cubic(ordered, interpolation.aligned([rows[f] for f in ordered]), midpoints,
                                        breaks)
        for frame in midpoints:
            yield evaluate(frame)
        ok = interpolation.within_tolerance(predicted, [rows[f] for f in midpoints], checked)
        pending = [half for (a, b), m, good in zip(pending, midpoints, ok) if not good
                   for half in ((a, m), (m, b)) if half[1] - half[0] > 1]


def _moving_bones(plan):
    """The bones whose motion can move the head, the eyes or the neck base:
    theirs and their parents', and their constraints' targets', in turn."""
    pose_bones, todo, found = plan.armature.pose.bones, [plan.bones["head"]], set()
    todo += [plan.bones[key] for key in ("left_eye", "right_eye")] + list(plan.pivots.values())
    if plan.base_bone is not None:
        todo.append(plan.base_bone)
    while todo:
        name = todo.pop()
        if name in found or name not in pose_bones:
            continue
        found.add(name)
        bone = pose_bones[name]
        if bone.parent is not None:
            todo.append(bone.parent.name)
        for constraint in bone.constraints:
            if getattr(constraint, "target", None) == plan.armature and getattr(constraint, "subtarget", ""):
                todo.append(constraint.subtarget)
    return found


def _animated_curves(plan):
    """The F-curves of the actions the rig, the viewer and the targets play
    directly that can move what the bake samples."""
    prefixes = tuple(fcurves.bone_path(name) + "." for name in _moving_bones(plan))
    objects = [(plan.armature, True), (plan.viewer, False)] + [(t[0], False) for t in plan.targets]
    curves = []
    for obj, is_rig in objects:
        data = obj.animation_data
        if data is None or data.action is None:
            continue
        for curve in compat.fcurves(data.action, obj):
            if curve.mute or len(curve.keyframe_points) == 0:
                continue
            if is_rig and curve.data_path.startswith("pose.") and not curve.data_path.startswith(prefixes):
                continue
            curves.append(curve)
    return curves


def _key_frames(plan, knots, tolerance):
    """Where the keys of _animated_curves need evaluated frames: the frames
    either side of each key that interpolation through the frames `knots`
    would miss (its value off by more than tolerance), and of each key at
    least BEND_FRAMES from its curve's keys either side, where the motion
    bends (its curve's second derivative jumps): two sets of frames."""
    first, last = plan.start, plan.end
    missed, bends = set(), set()

    def either_side(frame):
        return {max(first, math.floor(frame)), min(last, math.ceil(frame))}

    for curve in _animated_curves(plan):
        if len(curve.modifiers) > 0:  # noise and cycles move it between keys: every frame is a key
            keys = [(frame, curve.evaluate(frame)) for frame in range(first, last + 1)]
        else:
            keys = [(p.co[0], p.co[1]) for p in curve.keyframe_points]
            for i, (frame, _) in enumerate(keys):
                before = frame - keys[i - 1][0] if i > 0 else math.inf
                after = keys[i + 1][0] - frame if i + 1 < len(keys) else math.inf
                if first <= frame <= last and min(before, after) >= BEND_FRAMES:
                    bends |= either_side(frame)
            keys = [k for k in keys if first <= k[0] <= last]
        if not keys:
            continue
        values = [curve.evaluate(frame) for frame in knots]
        for frame in interpolation.channel_misses(knots, values, [k[0] for k in keys], [k[1] for k in keys],
                                                  tolerance):
            missed |= either_side(frame)
    return missed, bends
