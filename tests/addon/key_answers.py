"""The Blender add-on's key reduction and lid weights for key_reduction_test.cpp
to compare with the baker's: its bpy-free core run by plain Python on each case
of the JSON file argv[1]: {"values": [...], "max_error": e} gives the kept
indices (reduce_linear_keys), {"lid_pitch_deg": [...], "range_deg": r} the
[up, down] shape key values (lid_weights)."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_core import load_core  # noqa: E402

core = load_core()

with open(sys.argv[1], encoding="utf-8") as f:
    cases = json.load(f)

def answer(case):
    if "lid_pitch_deg" in case:
        return list(core.lid_weights(case["lid_pitch_deg"], case["range_deg"]))
    return core.reduce_linear_keys(case["values"], case["max_error"])


json.dump([answer(case) for case in cases], sys.stdout)
