"""Times, in one Blender run, the add-on's bake of a generated Rigify rig
(Blender's own human metarig, generated) beside what an animator would do
instead: the rig's eye target and head aimed at the camera by constraints,
baked with Blender's Bake Action (visual keying).

    blender -b --factory-startup --python bench/blender_rigify.py -- BAKER [FRAMES] [--animated] [--sampling-error] [--addon-only [KEEP]]

FRAMES defaults to 10,000; --addon-only times the add-on alone (for profiling
it: no ratio), keeping the baker's request and answer in the folder KEEP if
given. The camera is moved by keys alone (no constraints),
as a recorded or hand-keyed viewer is. With --animated the scene is a
realistic one instead: the rig has its own action (torso, chest and hips
sway, the head turns +-30 degrees), and the camera walks a +-90 degree arc
keyed by location only, aimed by a Track To constraint; so the rig is
evaluated on every frame. Prints both times, where the add-on's time goes,
and the ratio (docs/performance.md). With --sampling-error it also samples
the scene on every frame after the bake and prints how many frames the bake
evaluated and the worst error of what it interpolated (not timed).
"""
import math
import os
import sys
import time

import addon_utils
import bpy
import mathutils

ARGS = sys.argv[sys.argv.index("--") + 1:]
BAKER = ARGS[0]
ADDON_ONLY = "--addon-only" in ARGS
KEEP = ""
if ADDON_ONLY:
    where = ARGS.index("--addon-only")
    KEEP = ARGS[where + 1] if where + 1 < len(ARGS) else ""
    ARGS = ARGS[:where]
ANIMATED = "--animated" in ARGS
SAMPLING_ERROR = "--sampling-error" in ARGS
ARGS = [a for a in ARGS if a not in ("--animated", "--sampling-error")]
FRAMES = int(ARGS[1]) if len(ARGS) > 1 else 10000
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "blender_addon"))
os.environ["PATH"] = os.path.dirname(os.path.abspath(BAKER)) + os.pathsep + os.environ.get("PATH", "")

import gazebake_blender  # noqa: E402
from gazebake_blender import aim, compat, core, interpolation, sampling  # noqa: E402


def build():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("rigify", default_set=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, FRAMES
    scene.render.fps = 24
    bpy.ops.object.armature_human_metarig_add()
    metarig = bpy.context.active_object
    bpy.ops.pose.rigify_generate()
    rig = next(o for o in bpy.data.objects if o.type == "ARMATURE" and o != metarig)
    bpy.data.objects.remove(metarig)
    height = rig.data.bones["head"].head_local.z + 0.1
    camera = bpy.data.objects.new("ViewerCam", bpy.data.cameras.new("ViewerCamData"))
    scene.collection.objects.link(camera)
    camera.rotation_mode = "XYZ"
    if ANIMATED:
        animate_body(rig)
        target = bpy.data.objects.new("LookTarget", None)
        target.location = (0.0, 0.0, height)
        scene.collection.objects.link(target)
        for i, frame in enumerate(range(1, FRAMES + 1, 120)):
            angle = math.radians(90.0 * math.sin(0.7 * i))
            camera.location = (1.6 * math.sin(angle), -1.6 * math.cos(angle), height)
            camera.keyframe_insert("location", frame=frame)
        constraint = camera.constraints.new("TRACK_TO")
        constraint.target = target
        constraint.track_axis = "TRACK_NEGATIVE_Z"
        constraint.up_axis = "UP_Y"
        return scene, rig, camera
    for i, frame in enumerate(range(1, FRAMES + 1, 120)):
        angle = math.radians(40.0 * math.sin(i))
        camera.location = (1.3 * math.sin(angle), -1.3 * math.cos(angle), height)
        camera.rotation_euler = (math.radians(90.0), 0.0, angle)
        camera.keyframe_insert("location", frame=frame)
        camera.keyframe_insert("rotation_euler", frame=frame)
    return scene, rig, camera


def animate_body(rig):
    """The rig's own action: the torso, chest and hips sway, the head turns."""
    for name, axis, amplitude in (("torso", (0, 0, 1), 8.0), ("chest", (0, 1, 0), 10.0),
                                  ("hips", (0, 1, 0), -6.0), ("head", (0, 1, 0), 30.0)):
        bone = rig.pose.bones[name]
        bone.rotation_mode = "QUATERNION"
        for i, frame in enumerate(range(1, FRAMES + 1, 60)):
            bone.rotation_quaternion = mathutils.Quaternion(axis, math.radians(amplitude * math.sin(0.9 * i)))
            bone.keyframe_insert("rotation_quaternion", frame=frame)


gazebake_blender.register()
scene, rig, camera = build()
s = scene.gazebake
s.armature, s.viewer = rig, camera
assert s.mode == "AIM", s.mode
timings = {}
original_sampling = sampling.sample


def timed_sampling(plan, *args, **kwargs):
    start = time.perf_counter()
    yield from original_sampling(plan, *args, **kwargs)
    timings["sampling"] = time.perf_counter() - start
    timings["plan"] = plan


def sampling_error(plan):
    """How many frames the bake evaluated, and the worst position and
    rotation error of its samples against sampling every frame."""
    samples = lambda: [plan.viewer_samples, plan.body_samples] + plan.target_samples  # noqa: E731
    fast, evaluated = [list(s) for s in samples()], len(plan.evaluated_frames)
    list(original_sampling(plan, evaluate_everything=True))
    worst_position, worst_rotation = (0.0, 0), (0.0, 0)
    for mine, every in zip(fast, samples()):
        for k, ((_, p, q), (_, p_every, q_every)) in enumerate(zip(mine, every)):
            position = (mathutils.Vector(p) - mathutils.Vector(p_every)).length
            rotation = math.degrees(interpolation.rotation_angles(
                interpolation.numpy.array([q]), interpolation.numpy.array([q_every]))[0])
            worst_position = max(worst_position, (position, plan.start + k))
            worst_rotation = max(worst_rotation, (rotation, plan.start + k))
    print("sampling: %d of %d frames evaluated; worst error %.5f deg (frame %d), %.2e (frame %d); tolerance "
          "%.4f deg, %.2e" % (evaluated, len(fast[0]), worst_rotation[0], worst_rotation[1], worst_position[0],
                              worst_position[1], math.degrees(sampling.tolerances(plan).rotation),
                              sampling.tolerances(plan).position))


sampling.sample = timed_sampling
original_aim = aim.aim


def timed_aim(*args, **kwargs):
    start = time.perf_counter()
    placed = original_aim(*args, **kwargs)
    timings["aim passes"] = time.perf_counter() - start
    return placed


aim.aim = timed_aim
original_start, original_answer = core.BakerRun.start, core.BakerRun._answer


def timed_start(self):
    timings["baker started"] = time.perf_counter()
    return original_start(self)


def timed_answer(self, *args):
    # The baker has ended when its answer is read (the add-on waits on its pipes).
    start = time.perf_counter()
    timings["baker"] = start - timings["baker started"]
    answer = original_answer(self, *args)
    timings["reading the answer"] = time.perf_counter() - start
    return answer


core.BakerRun.start, core.BakerRun._answer = timed_start, timed_answer
start = time.perf_counter()
result = bpy.ops.gazebake.bake_gaze(keep_files=KEEP)
addon_seconds = time.perf_counter() - start
assert result == {"FINISHED"}, result
breakdown = ", ".join("%s %.2f s" % (name, timings[name])
                      for name in ("sampling", "baker", "reading the answer", "aim passes") if name in timings)
if ADDON_ONLY:
    print("add-on Bake Gaze (aim targets), %d frames: %.2f s (%s)" % (FRAMES, addon_seconds, breakdown))
if SAMPLING_ERROR:
    sampling_error(timings["plan"])
if ADDON_ONLY:
    sys.exit(0)

scene, rig, camera = build()
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="POSE")
eyes = rig.pose.bones["eyes"]
follow = eyes.constraints.new("COPY_LOCATION")
follow.target = camera
head = rig.pose.bones["head"]
track = head.constraints.new("DAMPED_TRACK")
track.target = camera
track.track_axis = "TRACK_NEGATIVE_Z"
for pose_bone in rig.pose.bones:
    compat.set_selected(pose_bone, pose_bone.name in ("eyes", "head"))
start = time.perf_counter()
bpy.ops.nla.bake(frame_start=1, frame_end=FRAMES, only_selected=True, visual_keying=True,
                 clear_constraints=True, bake_types={"POSE"})
reference_seconds = time.perf_counter() - start
print("Blender %s, %d frames, generated Rigify rig (%d bones)" % (bpy.app.version_string, FRAMES, len(rig.data.bones)))
print("add-on Bake Gaze (aim targets): %.2f s (%s)" % (addon_seconds, breakdown))
print("constraints + Bake Action: %.2f s" % reference_seconds)
print("ratio (Bake Action / add-on): %.2f" % (reference_seconds / addon_seconds))
