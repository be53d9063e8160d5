#!/usr/bin/env python3
"""Write demo_head.glb: a small character made for gazebake's examples and tests.

A torso, a neck, a head with a nose, two eyes with dark irises (so their
rotation shows) and upper eyelids with a "Blink" morph target that closes them.
Nodes: Root > Body, Neck > Head > (HeadMesh, LeftEye, RightEye, Eyelids).
The character faces +Z (glTF convention), eyes 1.60 m above the ground, its
left eye at +X. No skin: the bones are plain nodes. Standard library only.

Usage: make_demo_head.py [OUT.glb]
"""
import json
import math
import struct
import sys


class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.views = []
        self.accessors = []

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data),
                           "target": target})
        self.bin += data
        return len(self.views) - 1

    def vec3(self, values, with_bounds=True):
        data = b"".join(struct.pack("<3f", *v) for v in values)
        accessor = {"bufferView": self._view(data, 34962), "componentType": 5126,
                    "count": len(values), "type": "VEC3"}
        if with_bounds:
            # Bounds of the float32 values, as the validator checks them.
            f32 = [struct.unpack("<3f", struct.pack("<3f", *v)) for v in values]
            accessor["min"] = [min(v[i] for v in f32) for i in range(3)]
            accessor["max"] = [max(v[i] for v in f32) for i in range(3)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def indices(self, values):
        data = struct.pack("<%dH" % len(values), *values)
        self.accessors.append({"bufferView": self._view(data, 34963), "componentType": 5123,
                               "count": len(values), "type": "SCALAR"})
        return len(self.accessors) - 1


def sphere(center, radius, rings=12, segments=16, scale=(1, 1, 1)):
    positions, normals, indices = [], [], []
    for r in range(rings + 1):
        theta = math.pi * r / rings
        for s in range(segments + 1):
            phi = 2 * math.pi * s / segments
            n = (math.sin(theta) * math.sin(phi), math.cos(theta), math.sin(theta) * math.cos(phi))
            positions.append(tuple(center[i] + radius * scale[i] * n[i] for i in range(3)))
            m = [n[i] / scale[i] for i in range(3)]
            length = math.sqrt(sum(c * c for c in m))
            normals.append(tuple(c / length for c in m))
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            indices += [a, b, a + 1, a + 1, b, b + 1]
    return positions, normals, indices


def cap(center, radius, theta_max, rings=8, segments=12):
    """The upper-front part of a sphere: polar angle 0..theta_max from +Y, front half."""
    positions, normals, indices = [], [], []
    for r in range(rings + 1):
        theta = theta_max * r / rings
        for s in range(segments + 1):
            phi = -math.pi / 2 + math.pi * s / segments
            n = (math.sin(theta) * math.sin(phi), math.cos(theta), math.sin(theta) * math.cos(phi))
            positions.append(tuple(center[i] + radius * n[i] for i in range(3)))
            normals.append(n)
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            indices += [a, b, a + 1, a + 1, b, b + 1]
    return positions, normals, indices


def box(lo, hi):
    positions, normals, indices = [], [], []
    faces = [((1, 0, 0), 0, hi[0]), ((-1, 0, 0), 0, lo[0]), ((0, 1, 0), 1, hi[1]),
             ((0, -1, 0), 1, lo[1]), ((0, 0, 1), 2, hi[2]), ((0, 0, -1), 2, lo[2])]
    for normal, axis, value in faces:
        u, v = [i for i in range(3) if i != axis]
        base = len(positions)
        for cu, cv in ((lo[u], lo[v]), (hi[u], lo[v]), (hi[u], hi[v]), (lo[u], hi[v])):
            p = [0, 0, 0]
            p[axis], p[u], p[v] = value, cu, cv
            positions.append(tuple(p))
            normals.append(normal)
        # Counter-clockwise seen from outside.
        cross = [0, 0, 0]
        cross[axis] = 1
        sign = 1 if normal[axis] > 0 else -1
        order = [0, 1, 2, 0, 2, 3] if (sign > 0) == ((u, v) in ((1, 2), (2, 0), (0, 1))) else [0, 2, 1, 0, 3, 2]
        indices += [base + i for i in order]
    return positions, normals, indices


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "demo_head.glb"
    b = Builder()
    materials = [
        {"name": "Skin", "pbrMetallicRoughness": {"baseColorFactor": [0.92, 0.76, 0.66, 1], "metallicFactor": 0, "roughnessFactor": 0.8}},
        {"name": "EyeWhite", "pbrMetallicRoughness": {"baseColorFactor": [0.97, 0.97, 0.95, 1], "metallicFactor": 0, "roughnessFactor": 0.3}},
        {"name": "Iris", "pbrMetallicRoughness": {"baseColorFactor": [0.08, 0.18, 0.28, 1], "metallicFactor": 0, "roughnessFactor": 0.3}},
        {"name": "Shirt", "pbrMetallicRoughness": {"baseColorFactor": [0.25, 0.35, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.9}},
    ]

    def primitive(geometry, material, targets=None):
        positions, normals, indices = geometry
        p = {"attributes": {"POSITION": b.vec3(positions), "NORMAL": b.vec3(normals, False)},
             "indices": b.indices(indices), "material": material}
        if targets:
            p["targets"] = [{"POSITION": b.vec3(t)} for t in targets]
        return p

    eye_radius = 0.0145
    # Head space: origin at the head pivot (1.52 m); eyes at (+-0.032, 0.08, 0.07).
    head_mesh = {"name": "HeadMesh", "primitives": [
        primitive(sphere((0, 0.06, -0.02), 0.1, scale=(0.85, 1.1, 0.95)), 0),
        primitive(sphere((0, 0.045, 0.075), 0.014, rings=6, segments=8), 0),   # nose
    ]}
    eye_mesh = {"name": "EyeMesh", "primitives": [
        primitive(sphere((0, 0, 0), eye_radius), 1),
        primitive(sphere((0, 0, eye_radius * 0.82), eye_radius * 0.6, rings=6, segments=12, scale=(1, 1, 0.3)), 2),
    ]}
    lid_positions, lid_normals, lid_indices = [], [], []
    lid_closed = []
    for x in (0.032, -0.032):
        center = (x, 0.08, 0.07)
        base = len(lid_positions)
        p, n, i = cap(center, eye_radius * 1.18, math.radians(38))
        closed, _, _ = cap(center, eye_radius * 1.18, math.radians(172))
        lid_positions += p
        lid_normals += n
        lid_indices += [base + k for k in i]
        lid_closed += closed
    blink = [tuple(c - o for c, o in zip(cv, ov)) for cv, ov in zip(lid_closed, lid_positions)]
    lid_mesh = {"name": "EyelidMesh",
                "primitives": [primitive((lid_positions, lid_normals, lid_indices), 0, [blink])],
                "weights": [0.0], "extras": {"targetNames": ["Blink"]}}
    body_mesh = {"name": "BodyMesh", "primitives": [primitive(box((-0.18, 0.95, -0.1), (0.18, 1.47, 0.1)), 3)]}

    document = {
        "asset": {"version": "2.0", "generator": "gazebake examples/character/make_demo_head.py"},
        "scene": 0,
        "scenes": [{"name": "Scene", "nodes": [0]}],
        "nodes": [
            {"name": "Root", "children": [1, 2]},
            {"name": "Body", "mesh": 3},
            {"name": "Neck", "translation": [0, 1.45, 0], "children": [3]},
            {"name": "Head", "translation": [0, 0.07, 0], "mesh": 0, "children": [4, 5, 6]},
            {"name": "LeftEye", "translation": [0.032, 0.08, 0.07], "mesh": 1},
            {"name": "RightEye", "translation": [-0.032, 0.08, 0.07], "mesh": 1},
            {"name": "Eyelids", "mesh": 2},
        ],
        "meshes": [head_mesh, eye_mesh, lid_mesh, body_mesh],
        "materials": materials,
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": len(b.bin)}],
    }
    while len(b.bin) % 4:
        b.bin.append(0)
    json_chunk = json.dumps(document, separators=(",", ":")).encode()
    json_chunk += b" " * (-len(json_chunk) % 4)
    total = 12 + 8 + len(json_chunk) + 8 + len(b.bin)
    with open(out, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, total))
        f.write(struct.pack("<II", len(json_chunk), 0x4E4F534A) + json_chunk)
        f.write(struct.pack("<II", len(b.bin), 0x004E4942) + bytes(b.bin))


if __name__ == "__main__":
    main()
