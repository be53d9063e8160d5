"""Times, in one Blender run, the add-on's bake of 10,000 frames beside what an
animator would do instead: Damped Track constraints on the eye bones toward the
camera, baked with Blender's own Bake Action (visual keying).

    blender -b --factory-startup --python bench/blender_bake.py -- BAKER

Prints both times and their ratio (docs/performance.md).
"""
import os
import sys
import time

import bpy

BAKER = sys.argv[sys.argv.index("--") + 1]
HERE = os.path.dirname(os.path.abspath(__file__))
sys.argv = [sys.argv[0], "--", os.path.join(HERE, "..", "blender_addon"), BAKER, "/tmp"]
test = open(os.path.join(HERE, "..", "tests", "blender", "test_addon.py")).read()
exec(test.replace("\nmain()\n", "\n"))  # build_scene() and the add-on import

FRAMES = 10000


def scene_with_frames():
    scene, rig, face, camera = build_scene()  # noqa: F821 (from the test module)
    scene.frame_end = FRAMES
    # Keep the camera moving over the whole range.
    for i, frame in enumerate(range(1, FRAMES + 1, 240)):
        camera.location = (0.9 * ((i % 3) - 1), -1.1 - 0.2 * (i % 2), 1.65)
        camera.keyframe_insert("location", frame=frame)
    return scene, rig, face, camera


gazebake_blender.register()  # noqa: F821
scene, rig, face, camera = scene_with_frames()
s = scene.gazebake
s.armature, s.blink_mesh, s.viewer = rig, face, camera
start = time.perf_counter()
result = bpy.ops.gazebake.bake_gaze()
addon_seconds = time.perf_counter() - start
assert result == {"FINISHED"}, result

scene, rig, face, camera = scene_with_frames()
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="POSE")
for name in ("Eye.L", "Eye.R"):
    bone = rig.pose.bones[name]
    constraint = bone.constraints.new("DAMPED_TRACK")
    constraint.target = camera
    constraint.track_axis = "TRACK_Y"
    rig.data.bones[name].select = True
start = time.perf_counter()
bpy.ops.nla.bake(frame_start=1, frame_end=FRAMES, only_selected=True, visual_keying=True,
                 clear_constraints=True, bake_types={"POSE"})
damped_seconds = time.perf_counter() - start
print("add-on Bake Gaze, %d frames: %.2f s" % (FRAMES, addon_seconds))
print("Damped Track + Bake Action, %d frames: %.2f s" % (FRAMES, damped_seconds))
print("ratio (Damped Track / add-on): %.2f" % (damped_seconds / addon_seconds))
