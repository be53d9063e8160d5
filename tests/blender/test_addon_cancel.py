"""Run inside Blender with a window (under Xvfb, with --enable-event-simulate):
a bake started from the panel (modal) shows its progress and Esc cancels it,
leaving the scene as it was; one left alone finishes.

    xvfb-run -a blender --factory-startup --enable-event-simulate --python test_addon_cancel.py -- REPO BAKER WORK_DIR

Prints CANCEL_OK and exits 0 when all holds.
"""
import os
import sys
import traceback

import bpy

ARGS = sys.argv[sys.argv.index("--") + 1:]
REPO, BAKER, WORK = ARGS[0], ARGS[1], ARGS[2]
sys.argv = [sys.argv[0], "--", os.path.join(REPO, "blender_addon"), BAKER, WORK]
source = open(os.path.join(REPO, "tests", "blender", "test_addon.py")).read()
source = source.replace("    bpy.ops.wm.read_factory_settings(use_empty=True)\n",
                        "    for obj in list(bpy.data.objects):\n        bpy.data.objects.remove(obj)\n")
exec(source.replace("\nmain()\n", "\n"))  # build_scene() and the add-on import

STATE = {}


def state(scene):
    rig = bpy.data.objects["Rig"]
    return (sorted(a.name for a in bpy.data.actions), scene.frame_current,
            [pb.rotation_mode for pb in rig.pose.bones], len(rig.animation_data.nla_tracks))


def finish(ok, message):
    print(message)
    print("CANCEL_OK" if ok else "CANCEL_FAILED")
    sys.stdout.flush()
    os._exit(0 if ok else 1)


def start():
    try:
        gazebake_blender.register()  # noqa: F821
        window = bpy.context.window_manager.windows[0]
        with bpy.context.temp_override(window=window):
            scene, rig, face, camera = build_scene()  # noqa: F821
        # Long enough (about 4 s of sampling) that the steps after invoke's
        # quarter second (each at most twice the one before) cannot finish it
        # before Esc is read.
        scene.frame_end = 40000
        scene.frame_set(7)
        s = scene.gazebake
        s.armature, s.blink_mesh, s.viewer = rig, face, camera
        for bone in rig.pose.bones:
            bone.rotation_mode = "XYZ"
        STATE["scene"], STATE["window"] = scene, window
        STATE["before"] = state(scene)
        with bpy.context.temp_override(window=window, area=None):
            result = bpy.ops.gazebake.bake_gaze("INVOKE_DEFAULT")
        if result != {"RUNNING_MODAL"}:
            finish(False, "invoke returned %s" % result)
        # The bake samples its first steps in invoke: sampling has begun when
        # the current frame has moved. Esc goes to the modal bake's next step.
        STATE["sampling_seen"] = scene.frame_current != 7
        window.event_simulate(type="ESC", value="PRESS")
        window.event_simulate(type="ESC", value="RELEASE")
        bpy.app.timers.register(after_cancel, first_interval=0.5)
    except Exception:  # noqa: BLE001
        traceback.print_exc()
        finish(False, "setting up failed")


def after_cancel():
    scene = STATE["scene"]
    after = state(scene)
    ok = STATE["sampling_seen"] and after == STATE["before"]
    if not ok:
        finish(False, "sampling seen: %s; before %s, after %s" % (STATE["sampling_seen"], STATE["before"], after))
    # Now one left to finish (a short range).
    scene.frame_end = 120
    with bpy.context.temp_override(window=STATE["window"]):
        bpy.ops.gazebake.bake_gaze("INVOKE_DEFAULT")
    STATE["waits"] = 0
    bpy.app.timers.register(wait_for_finish, first_interval=0.2)
    return None


def wait_for_finish():
    STATE["waits"] += 1
    if "gaze" in bpy.data.actions:
        scene = STATE["scene"]
        ok = scene.frame_current == 7 and "gazebake" in bpy.data.objects["Rig"].animation_data.nla_tracks
        finish(ok, "cancelled, then a modal bake finished (frame %d)" % scene.frame_current)
    if STATE["waits"] > 300:
        finish(False, "the modal bake did not finish")
    return 0.1


bpy.app.timers.register(start, first_interval=1.0)
