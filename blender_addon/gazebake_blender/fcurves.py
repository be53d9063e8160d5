"""F-curve keys written in whole arrays: set, replaced at given frames,
merged over a range, and the keys a LINEAR channel keeps within an error;
and a rotation as the channels of a bone's own rotation mode."""
import math

import bpy
import mathutils

from . import core


def bone_path(name, prop=None):
    """The data path of a pose bone (or of its property `prop`), the name
    escaped as Blender stores it: a name with a quote or a backslash would
    otherwise give a path that drives nothing."""
    path = 'pose.bones["%s"]' % bpy.utils.escape_identifier(name)
    return path + "." + prop if prop else path


def shape_key_path(name):
    """The data path of a shape key's value, the name escaped (as bone_path)."""
    return 'key_blocks["%s"].value' % bpy.utils.escape_identifier(name)


def set_keys(curve, frames, values):
    curve.keyframe_points.add(len(frames))
    coordinates = [0.0] * (2 * len(frames))
    coordinates[0::2] = frames
    coordinates[1::2] = values
    curve.keyframe_points.foreach_set("co", coordinates)
    curve.keyframe_points.foreach_set("interpolation", [_enum_value("interpolation", "LINEAR")] * len(frames))
    curve.update()


def replace_keys(curve, frames, values):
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


def _enum_value(prop, name):
    return bpy.types.Keyframe.bl_rna.properties[prop].enum_items[name].value


def _segment_key(point):
    """What a key gives the segments beside it (read per key: Blender 3.4's
    foreach_get/set do not reach the handle types)."""
    return {"co": tuple(point.co), "handle_left": tuple(point.handle_left),
            "handle_right": tuple(point.handle_right), "interpolation": point.interpolation}


def _cut(curve, left, right, x):
    """The segment from key `left` to key `right` (_segment_key) cut at time
    `x` so that it plays as before: (the left key's new right handle or None,
    the keys from x up to `right` as (frame, value, left handle, right
    handle, interpolation), `right`'s new left handle or None). Bezier
    segments are split exactly (de Casteljau), linear and constant ones by
    value; easings (sine, bounce, ...) get a key on every frame from the cut
    to `right` (the same on frames)."""
    interpolation = left["interpolation"]
    if interpolation == "BEZIER":
        (_, q0, r0, s), (_, r1, q2, _) = core.split_bezier(left["co"], left["handle_right"],
                                                          right["handle_left"], right["co"], x)
        return q0, [(x, s[1], r0, r1, "BEZIER")], q2
    if interpolation in ("LINEAR", "CONSTANT"):
        return None, [(x, curve.evaluate(x), None, None, interpolation)], None
    frames = range(int(round(x)), int(math.ceil(right["co"][0] - 1e-6)))
    return None, [(frame, curve.evaluate(frame), None, None, "LINEAR") for frame in frames], None


def _hold_handles(point):
    """A user's key beside the change keeps its handles where they are:
    automatic ones (recomputed from the neighbours, which changed) become
    aligned, vector ones free."""
    for side in ("handle_left_type", "handle_right_type"):
        if getattr(point, side) in ("AUTO", "AUTO_CLAMPED"):
            setattr(point, side, "ALIGNED")
        elif getattr(point, side) == "VECTOR":
            setattr(point, side, "FREE")


def merge_keys(curve, frames, values, static=None):
    """Keys over [frames[0], frames[-1]] replaced by ours (LINEAR), and the
    curve plays as before outside that range: a key with the curve's own
    value one frame either side (where a user's segment spans it, cut as it
    plays, its shape kept), the user's keys beside the change holding their
    handles. `static`: the value of a curve without keys (the property's)."""
    points = curve.keyframe_points
    first, last = frames[0], frames[-1]
    before_frame, after_frame = first - 1, last + 1
    times = [0.0] * (2 * len(points))
    points.foreach_get("co", times)
    times = times[0::2]  # ascending: Blender keeps them sorted

    def last_below(x):
        found = [i for i, t in enumerate(times) if t < x]
        return found[-1] if found else None

    def first_above(x):
        return next((i for i, t in enumerate(times) if t > x), None)

    def at(x):
        return curve.evaluate(x) if times else static

    before, after = last_below(first - 0.5), first_above(last + 0.5)
    # Both cuts from the curve as it was (they may cut one segment).
    tail, after_handle = [], None
    if after is not None and abs(times[after] - after_frame) < 1e-6:
        pass
    elif after is not None and last_below(after_frame - 1e-6) is not None:
        spanning = _segment_key(points[last_below(after_frame - 1e-6)])
        _, tail, after_handle = _cut(curve, spanning, _segment_key(points[after]), after_frame)
    else:
        tail = [(after_frame, at(after_frame), None, None, "LINEAR")]
    lead, before_handle, before_interpolation = [], None, "LINEAR"  # the user's key on to ours
    if before is not None and abs(times[before] - before_frame) < 1e-6:
        pass
    elif before is not None and first_above(before_frame + 1e-6) is not None:
        spanning = _segment_key(points[first_above(before_frame + 1e-6)])
        before_handle, lead, _ = _cut(curve, _segment_key(points[before]), spanning, before_frame)
        before_interpolation = None  # the cut keeps the segment's
    else:
        lead = [(before_frame, at(before_frame), None, None, "LINEAR")]
    if lead:
        lead[-1] = lead[-1][:4] + ("LINEAR",)  # on to our first key

    # The user's keys inside the range go; ours, the cuts' and the neighbours' changes come.
    removed = [i for i, t in enumerate(times) if first - 0.5 <= t <= last + 0.5]
    for i in reversed(removed):
        points.remove(points[i], fast=True)
    if before is not None:
        point = points[before]
        _hold_handles(point)
        if before_handle is not None:
            point.handle_right = before_handle
        if before_interpolation is not None:
            point.interpolation = before_interpolation
    if after is not None:
        point = points[after - len(removed)]
        _hold_handles(point)
        if after_handle is not None:
            point.handle_left = after_handle
    new = lead + [(frame, value, None, None, "LINEAR") for frame, value in zip(frames, values)] + tail
    old_count = len(points)
    points.add(len(new))
    arrays = {}
    for prop in ("co", "handle_left", "handle_right"):
        arrays[prop] = [0.0] * (2 * len(points))
        points.foreach_get(prop, arrays[prop])
    interpolations = [0] * len(points)
    points.foreach_get("interpolation", interpolations)
    for k, (frame, value, handle_left, handle_right, interpolation) in enumerate(new):
        i = old_count + k
        arrays["co"][2 * i:2 * i + 2] = (frame, value)
        arrays["handle_left"][2 * i:2 * i + 2] = handle_left or (frame - 0.5, value)
        arrays["handle_right"][2 * i:2 * i + 2] = handle_right or (frame + 0.5, value)
        interpolations[i] = _enum_value("interpolation", interpolation)
    for k, (_, _, handle_left, _, _) in enumerate(new):
        if handle_left is not None:  # a Bezier cut: its handles as computed
            points[old_count + k].handle_left_type = "FREE"
            points[old_count + k].handle_right_type = "FREE"
    for prop, array in arrays.items():
        points.foreach_set(prop, array)
    points.foreach_set("interpolation", interpolations)
    curve.update()


def kept_keys(frames, values, max_error):
    """(frames, values) of the keys a LINEAR channel keeps within `max_error`
    (holds exact); every frame where max_error is None (no reduction)."""
    if max_error is None:
        return frames, values
    kept = core.reduce_linear_keys(values, max_error)
    return [frames[k] for k in kept], [values[k] for k in kept]


EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


def rotation_channels(mode, rotations):
    """`rotations` ((w, x, y, z) per frame) in a bone's own rotation mode, so
    the user's keys in that mode keep driving the bone: (the property keyed,
    one list of values per channel). Euler orders give each frame the Euler
    nearest the previous frame's (curves without 360-degree jumps);
    axis-angle keeps the axis on the previous frame's side."""
    if mode == "QUATERNION":
        return "rotation_quaternion", [[q[i] for q in rotations] for i in range(4)]
    if mode in EULER_ORDERS:
        eulers, previous = [], None
        for q in rotations:
            euler = mathutils.Quaternion(q).to_euler(mode, previous) if previous is not None else \
                mathutils.Quaternion(q).to_euler(mode)
            eulers.append(euler)
            previous = euler
        return "rotation_euler", [[e[i] for e in eulers] for i in range(3)]
    if mode == "AXIS_ANGLE":
        values, previous = [], None
        for q in rotations:
            axis, angle = mathutils.Quaternion(q).to_axis_angle()
            if previous is not None and axis.dot(previous) < 0.0:
                axis, angle = -axis, -angle
            previous = axis
            values.append((angle, axis[0], axis[1], axis[2]))
        return "rotation_axis_angle", [[v[i] for v in values] for i in range(4)]
    raise core.BakeError("unknown rotation mode '%s'" % mode)


def keeps_reduced_rotation_keys(mode):
    """The baker's reduced keys bound the error of quaternion channels, which
    Blender blends component by component as the baker assumes; Euler and
    axis-angle channels blend otherwise, so they get a key on every frame."""
    return mode == "QUATERNION"
