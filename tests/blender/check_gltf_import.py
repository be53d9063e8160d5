"""Run inside Blender: imports a baked glTF with Blender's own importer and checks
that the gaze animation arrived: rotation keys on the eye and head nodes and keys
on the blink shape key, at the frames the animation's times give.

    blender -b --factory-startup --python check_gltf_import.py -- FILE.glb EXPECT.json

EXPECT.json: {"animation": "gaze", "nodes": ["LeftEye", ...], "shape_key": "Blink",
              "times": [t0, t1, ...], "blink_times": [...]} (seconds; blink_times
              default to times), and optionally "world_rotations": {node: [[w, x, y,
              z] per time, glTF's frame]} with "world_tolerance_deg": the rotations
              the nodes must have as Blender plays the import. Exit status 0 when
              all holds.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gltf_import_support import fail  # noqa: E402  (and numpy made fit for the 3.4 importer)

import math  # noqa: E402

import bpy  # noqa: E402
import mathutils  # noqa: E402


# glTF's +Y up is Blender's +Z: the importer turns the scene by 90 degrees about X.
Y_UP_TO_Z_UP = mathutils.Quaternion((1.0, 0.0, 0.0), math.radians(90.0))


def _mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def degrees_between(a, b):
    """The angle between two rotations (w, x, y, z), in Python's doubles:
    mathutils works in single precision, whose acos near 1 cannot tell 0.01
    degree from 0."""
    w, x, y, z = _mul((a[0], -a[1], -a[2], -a[3]), b)
    return math.degrees(2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w)))


def check_world_rotations(obj, expected, frames, offset, tolerance_deg):
    """The object's world rotation at each frame, as Blender plays the import,
    against the expected one (glTF's frame, [w, x, y, z]): within tolerance_deg,
    and a copy turned by five times that fails (the check can see an error)."""
    scene = bpy.context.scene
    worst, worst_frame, control = 0.0, None, math.inf
    half = math.radians(5.0 * tolerance_deg) / 2.0
    nudge = (math.cos(half), 0.0, 0.0, math.sin(half))
    for frame, wxyz in zip(frames, expected):
        at = frame + offset
        scene.frame_set(int(math.floor(at)), subframe=at - math.floor(at))
        played = tuple(obj.matrix_world.to_quaternion())
        up = tuple(Y_UP_TO_Z_UP)
        wanted = _mul(_mul(up, tuple(wxyz)), (up[0], -up[1], -up[2], -up[3]))
        error = degrees_between(played, wanted)
        if error > worst:
            worst, worst_frame = error, at
        control = min(control, degrees_between(played, _mul(wanted, nudge)))
    if worst > tolerance_deg:
        fail("%s: world rotation %.4f degrees off the track at frame %g" % (obj.name, worst, worst_frame))
    if control <= tolerance_deg:
        fail("%s: a rotation %.3f degrees off passes the check" % (obj.name, 5.0 * tolerance_deg))
    print("ok: %s world rotation within %.5f degrees of the track at %d frames" % (obj.name, worst, len(frames)))


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    path, expect_path = args[0], args[1]
    with open(expect_path) as f:
        expect = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_scene.gltf(filepath=path)
    if result != {"FINISHED"}:
        fail("import returned %s" % result)
    fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    times = expect["times"]
    expected_frames = [t * fps for t in times]

    def check_keys(fcurves, what, expected_frames=expected_frames):
        if not fcurves:
            fail("no curves for " + what)
        for curve in fcurves:
            frames = [k.co.x for k in curve.keyframe_points]
            if len(frames) != len(expected_frames):
                fail("%s %s: %d keys, expected %d" % (what, curve.data_path, len(frames), len(expected_frames)))
            # Blender may offset all keys by a constant (its start frame); the spacing must match.
            offset = frames[0] - expected_frames[0]
            worst = max(abs(f - e - offset) for f, e in zip(frames, expected_frames))
            if worst > 1e-3:
                fail("%s %s: key times differ by up to %g frames" % (what, curve.data_path, worst))
        return len(fcurves)

    for name in expect["nodes"]:
        obj = bpy.data.objects.get(name)
        if obj is None:
            fail("no object named " + name)
        anim = obj.animation_data
        if anim is None or anim.action is None:
            # The importer may keep the action in an NLA track.
            actions = [s.action for t in (anim.nla_tracks if anim else []) for s in t.strips]
            action = next((a for a in actions if a and expect["animation"] in a.name), None)
        else:
            action = anim.action
        if action is None:
            fail("no action on " + name)
        curves = [c for c in action.fcurves if c.data_path == "rotation_quaternion"]
        if len(curves) != 4:
            fail("%s: %d rotation_quaternion curves, expected 4" % (name, len(curves)))
        check_keys(curves, name)
        # The eyes really move: their rotation is not constant.
        values = [k.co.y for c in curves for k in c.keyframe_points]
        if max(values) - min(values) < 1e-3:
            fail(name + ": rotation keys are constant")
        print("ok: %s action %s, %d keys" % (name, action.name, len(curves[0].keyframe_points)))
        if name in expect.get("world_rotations", {}):
            offset = curves[0].keyframe_points[0].co.x - expected_frames[0]
            check_world_rotations(obj, expect["world_rotations"][name], expected_frames, offset,
                                  expect["world_tolerance_deg"])

    if expect.get("shape_key"):
        found = False
        for mesh in bpy.data.meshes:
            keys = mesh.shape_keys
            if keys is None or expect["shape_key"] not in keys.key_blocks:
                continue
            anim = keys.animation_data
            action = anim.action if anim else None
            if action is None and anim:
                actions = [s.action for t in anim.nla_tracks for s in t.strips]
                action = actions[0] if actions else None
            if action is None:
                continue
            path = 'key_blocks["%s"].value' % expect["shape_key"]
            curves = [c for c in action.fcurves if c.data_path == path]
            # The blink has keys at the closed phases too ("blink_times").
            check_keys(curves, mesh.name + " " + path, [t * fps for t in expect.get("blink_times", times)])
            values = [k.co.y for k in curves[0].keyframe_points]
            if max(values) < 0.999:
                fail("the blink never closes the eyes fully (max %g)" % max(values))
            print("ok: shape key %s on %s, %d keys" % (expect["shape_key"], mesh.name, len(values)))
            found = True
        if not found:
            fail("no animated shape key " + expect["shape_key"])
    print("PASS")
    sys.stdout.flush()
    sys.exit(0)


main()
