"""The Blender add-on's rig-name answers for rig_names_test.cpp to compare with
the C++ detector's: its bpy-free core (core.py), run by plain Python, on each
list of bone names in the JSON file argv[1]; prints, per list, the bones
detect_rig finds and the known rig it matched."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_core import load_core  # noqa: E402

core = load_core()

with open(sys.argv[1], encoding="utf-8") as f:
    cases = json.load(f)
answers = []
for names in cases:
    found = core.detect_rig(names)
    answers.append({"bones": {key: found[key] for key in core.BONE_KEYS}, "rig": found["rig"]})
json.dump(answers, sys.stdout, ensure_ascii=False)
