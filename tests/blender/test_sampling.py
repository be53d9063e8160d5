"""Run inside Blender: the add-on's sampling evaluates the scene at some
frames and interpolates the rest (sampling.py); this checks it against
evaluating every frame, on a scene made to be hard for it.

    blender -b --factory-startup --python test_sampling.py -- ADDON_DIR BAKER WORK_DIR

The rig's own animation (gaze over it, so the user's head is sampled too):
a chest sway, a head turning in Bezier keys, a step (constant keys) on the
neck, a three-frame nod between the evaluated grid's frames, and a noise
modifier on the chest over a few frames; the viewer walks, aimed by a
constraint. Every sampled value (the viewer, the body, the user's head and
the armature) is within the stated tolerances of the every-frame samples
(the worst printed with its frame), with far fewer frames evaluated; the
nod and the step are found; and without the key check (broken on purpose)
the nod is missed. Also the interpolation's own rules, bpy-free. Prints PASS
and exits 0 when all holds.
"""
import math
import os
import sys

import bpy
import mathutils
import numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_test_support import ROOT, arguments, check, finish, head_bones, new_rig, new_scene, walking_viewer  # noqa: E402

ADDON_DIR, BAKER, WORK = arguments()

import gazebake_blender  # noqa: E402
from gazebake_blender import interpolation, sampling  # noqa: E402

FRAMES = 400
# A nod while all else holds still, between the grid's frames 257 and 289
# and before their midpoint 273.
NOD = (262, 265, 268)


def check_interpolation():
    """The interpolation's rules on numbers alone."""
    x = numpy.array([0.0, 3.0, 4.0, 9.0, 16.0])
    # Bessel's tangents are the parabola's: a quadratic comes back exactly.
    quadratic = (0.3 * x * x + x + 2.0)[:, None]
    at = numpy.arange(0.0, 16.0, 0.25)
    got = interpolation.cubic(x, quadratic, at)[:, 0]
    inner = (at >= 3.0) & (at <= 9.0)  # the end intervals take the secant, not the parabola
    worst = numpy.max(numpy.abs(got - (0.3 * at * at + at + 2.0))[inner])
    check(worst < 1e-12, "a quadratic is interpolated %g off" % worst)
    # A step: nothing overshoots either level.
    step = numpy.array([0.0, 0.0, 1.0, 1.0, 1.0])[:, None]
    stepped = interpolation.cubic(x, step, at)[:, 0]
    check(stepped.min() >= 0.0 and stepped.max() <= 1.0,
          "a step overshoots: %g to %g" % (stepped.min(), stepped.max()))
    # Angles between nearby rotations in float32, as Blender keeps them:
    # 0.001 degree is measured, not rounded to 0.03.
    q = numpy.array([[1.0, 0.0, 0.0, 0.0]], dtype=numpy.float32)
    half = math.radians(0.001) / 2
    p = numpy.array([[math.cos(half), 0.0, 0.0, math.sin(half)]], dtype=numpy.float32)
    angle = math.degrees(interpolation.rotation_angles(p.astype(float), q.astype(float))[0])
    check(abs(angle - 0.001) < 2e-4, "0.001 degree measured as %g" % angle)
    # q and -q are one rotation: aligned puts each on the side of the one before.
    rows = numpy.zeros((3, 10))
    rows[:, 3:7] = [[1, 0, 0, 0], [-0.99, -0.1, 0, 0], [0.98, 0.2, 0, 0]]
    signs = numpy.sign(interpolation.aligned(rows)[:, 3])
    check(list(signs) == [1.0, 1.0, 1.0], "quaternions not aligned: %s" % signs)


def build_scene():
    scene = new_scene(FRAMES)
    rig = new_rig(scene, [ROOT, ("Chest", (0, 0, 1.1), (0, 0, 1.45), "Root")] + head_bones("Chest"))
    chest, neck, head = (rig.pose.bones[n] for n in ("Chest", "Neck", "Head"))
    chest.rotation_mode, neck.rotation_mode, head.rotation_mode = "XYZ", "XYZ", "QUATERNION"
    for frame, sway in ((1, 0.0), (70, 12.0), (140, -12.0), (210, 8.0), (300, 8.0), (400, 0.0)):
        chest.rotation_euler = (0.0, math.radians(sway), 0.0)
        chest.keyframe_insert("rotation_euler", frame=frame)
    for frame, yaw, pitch in ((1, 0, 0), (70, 30, 0), (140, -25, 0), (210, 20, 0), (NOD[0], 20, 0),
                              (NOD[1], 20, 20), (NOD[2], 20, 0), (300, 20, 0), (400, 0, 0)):
        head.rotation_quaternion = (mathutils.Quaternion((1, 0, 0), math.radians(pitch)) @
                                    mathutils.Quaternion((0, 1, 0), math.radians(yaw)))
        head.keyframe_insert("rotation_quaternion", frame=frame)
    # The neck steps by 10 degrees at frame 250 (constant keys).
    for frame, pitch in ((1, 0.0), (250, 10.0)):
        neck.rotation_euler = (math.radians(pitch), 0.0, 0.0)
        neck.keyframe_insert("rotation_euler", frame=frame)
    action = rig.animation_data.action
    for curve in gazebake_blender.compat.fcurves(action, rig):
        if curve.data_path.endswith('["Neck"].rotation_euler'):
            for point in curve.keyframe_points:
                point.interpolation = "CONSTANT"
        if curve.data_path.endswith('["Chest"].rotation_euler') and curve.array_index == 2:
            noise = curve.modifiers.new("NOISE")
            noise.strength, noise.scale = 0.05, 2.0
            noise.use_restricted_range, noise.frame_start, noise.frame_end = True, 320, 340
    arc = [(frame, (1.3 * math.sin(math.radians(a)), -1.3 * math.cos(math.radians(a)), 1.65))
           for frame, a in ((1, -40.0), (150, 40.0), (240, -20.0), (300, -20.0), (400, 10.0))]
    camera = walking_viewer(scene, arc)
    s = scene.gazebake
    s.armature, s.viewer, s.model, s.seed = rig, camera, "paper", 3
    return scene, rig


def samples(plan):
    """Everything sampling gives, per frame: (name, location or None, rotation)."""
    out = []
    for k in range(len(plan.viewer_samples)):
        frame = [("viewer", plan.viewer_samples[k][1], plan.viewer_samples[k][2]),
                 ("body", plan.body_samples[k][1], plan.body_samples[k][2])]
        if plan.layered:
            frame += [("user head basis", None, tuple(plan.user_head_basis[k])),
                      ("user head", tuple(plan.user_head[k].translation), tuple(plan.user_head[k].to_quaternion())),
                      ("armature", tuple(plan.armature_world[k].translation),
                       tuple(plan.armature_world[k].to_quaternion()))]
        out.append(frame)
    return out


def worst_errors(fast, slow, start):
    """Per sampled value: (worst position error, its frame, worst rotation error (deg), its frame)."""
    worst = {}
    for k, (a, b) in enumerate(zip(fast, slow)):
        for (name, location, rotation), (_, location_b, rotation_b) in zip(a, b):
            position = 0.0 if location is None else (mathutils.Vector(location) - mathutils.Vector(location_b)).length
            angle = math.degrees(interpolation.rotation_angles(numpy.array([rotation]), numpy.array([rotation_b]))[0])
            p, pf, r, rf = worst.get(name, (0.0, None, 0.0, None))
            if position > p:
                p, pf = position, start + k
            if angle > r:
                r, rf = angle, start + k
            worst[name] = (p, pf, r, rf)
    return worst


def within(worst, allowed, label):
    ok = True
    for name, (p, pf, r, rf) in sorted(worst.items()):
        print("%s: %s worst position %.2e (frame %s), rotation %.5f deg (frame %s)" % (label, name, p, pf, r, rf))
        ok = ok and p <= allowed.position and math.radians(r) <= allowed.rotation
    return ok


check_interpolation()
gazebake_blender.register()
scene, rig = build_scene()
plan = gazebake_blender.plan.Plan(bpy.context, scene.gazebake)
check(plan.layered, "the user's head animation is not gazed over")
allowed = sampling.tolerances(plan)
print("tolerances: position %.2e, rotation %.4f deg" % (allowed.position, math.degrees(allowed.rotation)))
list(sampling.sample(plan, evaluate_everything=True))
slow = samples(plan)
check(plan.evaluated_frames == list(range(1, FRAMES + 1)), "evaluate_everything skipped frames")
list(sampling.sample(plan))
fast = samples(plan)
evaluated = plan.evaluated_frames
print("evaluated %d of %d frames" % (len(evaluated), FRAMES))
check(len(fast) == len(slow) == FRAMES, "sampled %d and %d frames" % (len(fast), len(slow)))
check(within(worst_errors(fast, slow, 1), allowed, "interpolated"),
      "interpolated samples off the evaluated ones by more than the tolerances")
check(len(evaluated) < FRAMES // 2, "evaluated %d of %d frames" % (len(evaluated), FRAMES))
check(all(f in evaluated for f in NOD), "the nod's keys %s were not evaluated" % (NOD,))
check(249 in evaluated and 250 in evaluated, "the neck's step at frame 250 was not evaluated either side")
noisy = sum(f in evaluated for f in range(321, 340))
check(noisy >= 15, "only %d of the 19 frames of the chest's noise (320-340) were evaluated" % noisy)

# Broken on purpose: without the key check the nod falls between the
# evaluated frames, and the interpolated head misses it.
key_frames = sampling._key_frames
sampling._key_frames = lambda *args: (set(), set())
list(sampling.sample(plan))
sampling._key_frames = key_frames
broken = worst_errors(samples(plan), slow, 1)
check(not within(broken, allowed, "without the key check"), "without the key check the nod is still found")
check(any(f is not None and NOD[0] <= f <= NOD[2] for v in broken.values() for f in (v[1], v[3])),
      "without the key check the worst error is not at the nod: %s" % broken)

# Sample Every Frame evaluates each frame.
scene.gazebake.sample_every_frame = True
plan = gazebake_blender.plan.Plan(bpy.context, scene.gazebake)
list(sampling.sample(plan))
check(plan.evaluated_frames == list(range(1, FRAMES + 1)), "Sample Every Frame skipped frames")
check(within(worst_errors(samples(plan), slow, 1), interpolation.Tolerances(1e-9), "every frame"),
      "Sample Every Frame differs from evaluating everything")
finish()
