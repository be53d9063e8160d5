"""Run inside Blender: imports a dense and a key-reduced bake of the same gaze
with Blender's own glTF importer and plays both: the reduced keys arrive as
keys (LINEAR), and every driven object's world rotation and the blink shape key
follow the dense import within the stated errors, sampled between frames too.

    blender -b --factory-startup --python check_gltf_reduced.py -- DENSE.glb REDUCED.glb EXPECT.json

EXPECT.json: {"nodes": ["LeftEye", ...], "shape_key": "Blink", "duration_s": 6,
              "max_error_deg": 0.05, "max_weight_error": 0.005, "keys": {"LeftEye": n, ...}}
(keys: how many keys each node's channel has in REDUCED). Exit status 0 when all holds.
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gltf_import_support import fail  # noqa: E402  (and numpy made fit for the 3.4 importer)

import bpy  # noqa: E402


def activate_action(datablock):
    """The datablock's action, made active if the importer left it on an NLA
    strip (so it plays alone); None without one."""
    anim = datablock.animation_data
    if anim is None:
        return None
    if anim.action is None:
        strips = [s for t in anim.nla_tracks for s in t.strips]
        if not strips:
            return None
        anim.action = strips[0].action
        # Blender 4.4+: one action holds a slot per object.
        if hasattr(strips[0], "action_slot") and strips[0].action_slot is not None:
            anim.action_slot = strips[0].action_slot
        for track in anim.nla_tracks:
            track.mute = True
    return anim.action


def curves_of(datablock, path):
    action = datablock.animation_data.action
    # Blender 4.4+ keeps F-curves in layered actions' channelbags, one per slot.
    if hasattr(action, "layers") and len(action.layers) > 0:
        slot = datablock.animation_data.action_slot
        found = []
        for layer in action.layers:
            for strip in layer.strips:
                for bag in strip.channelbags:
                    if slot is None or bag.slot == slot:
                        found += [c for c in bag.fcurves if c.data_path == path]
        return found
    return [c for c in action.fcurves if c.data_path == path]


def play(path, expect, times):
    """The import's world rotations per node and shape-key values at `times` (s)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if bpy.ops.import_scene.gltf(filepath=path) != {"FINISHED"}:
        fail("import of %s failed" % path)
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    keys = {}
    for name in expect["nodes"]:
        obj = bpy.data.objects[name]
        if activate_action(obj) is None:
            fail("%s: no action on %s" % (path, name))
        curves = curves_of(obj, "rotation_quaternion")
        if len(curves) != 4:
            fail("%s: %s has %d rotation curves" % (path, name, len(curves)))
        keys[name] = len(curves[0].keyframe_points)
        for curve in curves:
            for point in curve.keyframe_points:
                if point.interpolation != "LINEAR":
                    fail("%s: %s key at frame %g is %s" % (path, name, point.co.x, point.interpolation))
    shape = None
    for mesh in bpy.data.meshes:
        if mesh.shape_keys is not None and expect["shape_key"] in mesh.shape_keys.key_blocks:
            shape = mesh.shape_keys
            activate_action(shape)
    rotations = {name: [] for name in expect["nodes"]}
    weights = []
    for t in times:
        frame = t * fps + 1.0  # the importer's keys start at frame 1
        scene.frame_set(int(math.floor(frame)), subframe=frame - math.floor(frame))
        for name in expect["nodes"]:
            rotations[name].append(bpy.data.objects[name].matrix_world.to_quaternion())
        weights.append(shape.key_blocks[expect["shape_key"]].value)
    return rotations, weights, keys


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    dense_path, reduced_path, expect_path = args
    with open(expect_path) as f:
        expect = json.load(f)
    steps = int(expect["duration_s"] * 240)
    times = [i / 240.0 for i in range(steps + 1)]  # ten samples a frame at 24 fps
    dense, dense_weights, dense_keys = play(dense_path, expect, times)
    reduced, reduced_weights, reduced_keys = play(reduced_path, expect, times)
    for name in expect["nodes"]:
        if expect["keys"].get(name, -1) >= 0 and reduced_keys[name] != expect["keys"][name]:
            fail("%s: %d keys imported, the file has %d" % (name, reduced_keys[name], expect["keys"][name]))
        if reduced_keys[name] >= dense_keys[name]:
            fail("%s: %d keys, no fewer than dense (%d)" % (name, reduced_keys[name], dense_keys[name]))
    worst, worst_at = 0.0, None
    for name in expect["nodes"]:
        for t, a, b in zip(times, dense[name], reduced[name]):
            angle = math.degrees(a.rotation_difference(b).angle)
            angle = min(angle, 360.0 - angle)
            if angle > worst:
                worst, worst_at = angle, (name, t)
    worst_weight = max(abs(a - b) for a, b in zip(dense_weights, reduced_weights))
    if max(dense_weights) < 0.999:
        fail("the dense import never closes the eyes (max %g)" % max(dense_weights))
    print("worst rotation %.5f deg at %s; worst weight %.6f; keys %s of %s" %
          (worst, worst_at, worst_weight, reduced_keys, dense_keys))
    if worst > expect["max_error_deg"]:
        fail("rotation off the dense import by %.5f deg at %s" % (worst, worst_at))
    if worst_weight > expect["max_weight_error"]:
        fail("blink off the dense import by %.6f" % worst_weight)
    print("PASS")
    sys.stdout.flush()
    sys.exit(0)


main()
