"""Times, in one Blender run with a window (under Xvfb), the bake started from
the panel (modal: progress in the status bar, Esc cancels) beside the same
bake run from a script, on the realistic scene of bench/blender_rigify.py
--animated (a generated Rigify rig with its own action, a camera walking
with a Track To constraint).

    xvfb-run -a -s '-screen 0 1280x720x24' blender --factory-startup --python bench/blender_modal.py -- BAKER [FRAMES]

FRAMES defaults to 2,000. Each way runs twice, alternating (scripted, modal,
scripted, modal); prints each time and the ratio of the modal's best to the
script's best (docs/performance.md; the goal is at most 1.2).
"""
import os
import sys
import time
import traceback

import bpy

ARGS = sys.argv[sys.argv.index("--") + 1:]
BAKER = ARGS[0]
FRAMES = ARGS[1] if len(ARGS) > 1 else "2000"
HERE = os.path.dirname(os.path.abspath(__file__))
# The scene of blender_rigify.py --animated, without its timings and Bake Action.
sys.argv = [sys.argv[0], "--", BAKER, FRAMES, "--animated", "--addon-only"]
source = open(os.path.join(HERE, "blender_rigify.py")).read()
source = source[:source.index("gazebake_blender.register()")]
# With a window, reading the factory settings would replace it: clear the scene instead.
source = source.replace("    bpy.ops.wm.read_factory_settings(use_empty=True)\n",
                        "    for obj in list(bpy.data.objects):\n        bpy.data.objects.remove(obj)\n")
exec(source)  # build() and the add-on import

STATE = {"times": {"scripted": [], "modal": []}, "runs": ["scripted", "modal", "scripted", "modal"]}


def finish(ok):
    times = STATE["times"]
    for way in ("scripted", "modal"):
        print("%s bake, %s frames: %s" % (way, FRAMES, ", ".join("%.2f s" % t for t in times[way])))
    if ok:
        print("ratio (modal / scripted, best of each): %.2f" % (min(times["modal"]) / min(times["scripted"])))
    sys.stdout.flush()
    os._exit(0 if ok else 1)


def start():
    try:
        gazebake_blender.register()  # noqa: F821
        window = bpy.context.window_manager.windows[0]
        with bpy.context.temp_override(window=window):
            scene, rig, camera = build()  # noqa: F821
        s = scene.gazebake
        s.armature, s.viewer, s.overwrite = rig, camera, True
        STATE["window"] = window
        bpy.app.timers.register(next_run, first_interval=0.5)
    except Exception:  # noqa: BLE001
        traceback.print_exc()
        finish(False)


def next_run():
    if not STATE["runs"]:
        finish(True)
    way = STATE["runs"].pop(0)
    scene = bpy.context.scene
    name = "gaze_%d" % len(STATE["runs"])
    scene.gazebake.action_name = name
    STATE["way"], STATE["name"], STATE["start"] = way, name, time.perf_counter()
    with bpy.context.temp_override(window=STATE["window"]):
        result = bpy.ops.gazebake.bake_gaze("EXEC_DEFAULT" if way == "scripted" else "INVOKE_DEFAULT")
    if way == "scripted":
        STATE["times"]["scripted"].append(time.perf_counter() - STATE["start"])
        return 0.5
    if result != {"RUNNING_MODAL"}:
        print("invoke returned %s" % result)
        finish(False)
    bpy.app.timers.register(wait_for_modal, first_interval=0.01)
    return None


def wait_for_modal():
    # The modal bake has written its action when it is done.
    if STATE["name"] in bpy.data.actions and bpy.data.actions[STATE["name"]].users > 0:
        STATE["times"]["modal"].append(time.perf_counter() - STATE["start"])
        bpy.app.timers.register(next_run, first_interval=0.5)
        return None
    if time.perf_counter() - STATE["start"] > 600:
        print("the modal bake did not finish in 600 s")
        finish(False)
    return 0.01


bpy.app.timers.register(start, first_interval=1.0)
