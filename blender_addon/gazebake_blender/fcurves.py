"""F-curve keys written in whole arrays: set, replaced at given frames,
merged over a range, and the keys a LINEAR channel keeps within an error."""
import bpy

from . import core


def set_keys(curve, frames, values):
    curve.keyframe_points.add(len(frames))
    coordinates = [0.0] * (2 * len(frames))
    coordinates[0::2] = frames
    coordinates[1::2] = values
    curve.keyframe_points.foreach_set("co", coordinates)
    linear = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value
    curve.keyframe_points.foreach_set("interpolation", [linear] * len(frames))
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


def merge_keys(curve, frames, values):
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


def kept_keys(frames, values, max_error):
    """(frames, values) of the keys a LINEAR channel keeps within `max_error`
    (holds exact); every frame where max_error is None (no reduction)."""
    if max_error is None:
        return frames, values
    kept = core.reduce_linear_keys(values, max_error)
    return [frames[k] for k in kept], [values[k] for k in kept]
