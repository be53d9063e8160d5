"""Run inside Blender with a window (under Xvfb): one undo step undoes a bake.

    xvfb-run -a blender --factory-startup --python test_addon_undo.py -- REPO BAKER WORK_DIR

`ed.undo` needs a window, so this cannot run with -b: a timer runs the test
once the window is up, builds the scene of test_addon.py, bakes, undoes once,
and checks the actions and the bones' rotation modes are as before the bake.
Prints UNDO_OK and exits 0 when they are.
"""
import os
import sys
import traceback

import bpy

ARGS = sys.argv[sys.argv.index("--") + 1:]
REPO, BAKER, WORK = ARGS[0], ARGS[1], ARGS[2]
sys.argv = [sys.argv[0], "--", os.path.join(REPO, "blender_addon"), BAKER, WORK]
source = open(os.path.join(REPO, "tests", "blender", "test_addon.py")).read()
# With a window, reading the factory settings would replace it: clear the scene instead.
source = source.replace("    bpy.ops.wm.read_factory_settings(use_empty=True)\n",
                        "    for obj in list(bpy.data.objects):\n        bpy.data.objects.remove(obj)\n")
exec(source.replace("\nmain()\n", "\n"))  # build_scene() and the add-on import


def run():
    ok = False
    try:
        gazebake_blender.register()  # noqa: F821
        window = bpy.context.window_manager.windows[0]
        with bpy.context.temp_override(window=window):
            scene, rig, face, camera = build_scene()  # noqa: F821
        s = scene.gazebake
        s.armature, s.blink_mesh, s.viewer = rig, face, camera
        for bone in rig.pose.bones:
            bone.rotation_mode = "XYZ"  # the bake keys them in their own mode; undo keeps it too
        with bpy.context.temp_override(window=window):
            # The first push records the initial state; the second the state to return to.
            bpy.ops.ed.undo_push(message="scene built")
            bpy.ops.ed.undo_push(message="before the bake")
            before = sorted(a.name for a in bpy.data.actions)
            modes = [pb.rotation_mode for pb in bpy.data.objects["Rig"].pose.bones]
            baked = bpy.ops.gazebake.bake_gaze()
            after = sorted(a.name for a in bpy.data.actions)
            undone_result = bpy.ops.ed.undo()
            undone = sorted(a.name for a in bpy.data.actions)
            undone_modes = [pb.rotation_mode for pb in bpy.data.objects["Rig"].pose.bones]
        print("baked %s: %s; after one undo (%s): %s" % (baked, after, undone_result, undone))
        ok = (baked == {"FINISHED"} and after != before and undone == before and
              undone_modes == modes == ["XYZ"] * len(modes))
    except Exception:  # noqa: BLE001 - report anything, then fail
        traceback.print_exc()
    print("UNDO_OK" if ok else "UNDO_FAILED")
    sys.stdout.flush()
    os._exit(0 if ok else 1)


bpy.app.timers.register(run, first_interval=1.0)
