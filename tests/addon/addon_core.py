"""The Blender add-on's bpy-free core (blender_addon/gazebake_blender/core.py),
loaded by plain Python for the tests that compare its rules with the baker's."""
import importlib.util
import os

CORE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "blender_addon",
                    "gazebake_blender", "core.py")


def load_core():
    spec = importlib.util.spec_from_file_location("gazebake_core", CORE)
    core = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(core)
    return core
