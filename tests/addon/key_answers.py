"""The Blender add-on's key reduction for key_reduction_test.cpp to compare with
the baker's: its bpy-free core's reduce_linear_keys, run by plain Python, on
each {"values": [...], "max_error": e} of the JSON file argv[1]; prints the
kept indices of each."""
import importlib.util
import json
import os
import sys

CORE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "blender_addon",
                    "gazebake_blender", "core.py")
spec = importlib.util.spec_from_file_location("gazebake_core", CORE)
core = importlib.util.module_from_spec(spec)
spec.loader.exec_module(core)

with open(sys.argv[1], encoding="utf-8") as f:
    cases = json.load(f)
json.dump([core.reduce_linear_keys(case["values"], case["max_error"]) for case in cases], sys.stdout)
