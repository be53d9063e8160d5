"""What the scripts that run Blender's own glTF importer share (imported by
check_gltf_import.py and check_gltf_reduced.py from their own folder)."""
import sys

import numpy

# Debian's Blender 3.4 importer still calls numpy.bool, which current numpy removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def fail(message):
    print("FAIL: " + message)
    sys.stdout.flush()
    sys.exit(1)
