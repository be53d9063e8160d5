#!/usr/bin/env python3
"""Write camera_orbit.gltf: an animated camera circling the character, as a viewer.

A glTF camera looks along its -Z with +Y up, as gazebake's viewer does, so a
camera node can be the viewer:  gazebake bake --viewer camera_orbit.gltf
--viewer-node ViewerCamera ...  The camera keeps 1.3 m from the character, eyes
at 1.7 m, swings to 60 degrees on the character's left and 40 on its right over
20 s, always looking at the character's eyes (1.60 m). Standard library only.
"""
import base64
import json
import math
import struct

WAYPOINTS = [(0, 0), (3, 0), (8, 60), (10, 60), (16, -40), (20, 0)]  # (s, degrees)
RADIUS, HEIGHT, TARGET_Y = 1.3, 1.7, 1.60


def angle_at(t):
    for (t0, a0), (t1, a1) in zip(WAYPOINTS, WAYPOINTS[1:]):
        if t0 <= t <= t1:
            u = (t - t0) / (t1 - t0)
            return a0 + (a1 - a0) * u * u * (3 - 2 * u)
    return WAYPOINTS[-1][1]


def main():
    times, translations, rotations = [], [], []
    for i in range(41):
        t = i * 0.5
        a = math.radians(angle_at(t))
        p = (RADIUS * math.sin(a), HEIGHT, RADIUS * math.cos(a))
        yaw = math.atan2(p[0], p[2])  # -Z toward the origin
        pitch = math.atan2(TARGET_Y - HEIGHT, RADIUS)
        qy = (0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2))
        qx = (math.sin(pitch / 2), 0.0, 0.0, math.cos(pitch / 2))
        q = (qy[3] * qx[0], qy[1] * qx[3], -qy[1] * qx[0], qy[3] * qx[3])  # qy * qx
        times.append(t)
        translations.append(p)
        rotations.append(q)
    data = struct.pack("<%df" % len(times), *times)
    data += b"".join(struct.pack("<3f", *p) for p in translations)
    data += b"".join(struct.pack("<4f", *q) for q in rotations)
    n = len(times)
    t32 = [struct.unpack("<f", struct.pack("<f", t))[0] for t in times]
    document = {
        "asset": {"version": "2.0", "generator": "gazebake examples/make_camera_orbit.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "ViewerCamera", "camera": 0, "translation": list(translations[0]),
                   "rotation": list(rotations[0])}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.05, "aspectRatio": 1.5}}],
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 4 * n},
                        {"buffer": 0, "byteOffset": 4 * n, "byteLength": 12 * n},
                        {"buffer": 0, "byteOffset": 16 * n, "byteLength": 16 * n}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": n, "type": "SCALAR",
                       "min": [min(t32)], "max": [max(t32)]},
                      {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC4"}],
        "animations": [{"name": "orbit",
                        "samplers": [{"input": 0, "output": 1}, {"input": 0, "output": 2}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
                                     {"sampler": 1, "target": {"node": 0, "path": "rotation"}}]}],
    }
    with open("camera_orbit.gltf", "w") as f:
        json.dump(document, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
