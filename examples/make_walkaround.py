#!/usr/bin/env python3
"""Write walkaround.json: a viewer walking around the character, keyframed.

The character stands at the origin facing +Z (eyes at 1.60 m). The viewer, eyes
at 1.65 m, starts 1.2 m in front, walks round to the character's left far past
the neck's reach (110 degrees), back across to the right (-70 degrees), steps
close, and returns, always looking at the character's eyes.
"""
import json
import math

# (time s, angle from the character's forward in degrees, distance m)
WAYPOINTS = [(0, 0, 1.2), (4, 0, 1.2), (10, 60, 1.2), (14, 110, 1.4), (18, 110, 1.4),
             (24, 0, 1.0), (28, -70, 1.2), (32, -70, 0.7), (38, 0, 1.2), (40, 0, 1.2)]
EYE_HEIGHT = 1.65
TARGET = (0.0, 1.60, 0.0)


def smooth(u):
    return u * u * (3 - 2 * u)


def sample(t):
    for (t0, a0, d0), (t1, a1, d1) in zip(WAYPOINTS, WAYPOINTS[1:]):
        if t0 <= t <= t1:
            u = smooth((t - t0) / (t1 - t0))
            return a0 + (a1 - a0) * u, d0 + (d1 - d0) * u
    raise ValueError(t)


def look_rotation(position):
    # Viewer looks along its -Z: yaw so -Z points at the target, then pitch.
    dx, dy, dz = (TARGET[i] - position[i] for i in range(3))
    yaw = math.atan2(-dx, -dz)
    pitch = math.atan2(dy, math.hypot(dx, dz))
    qy = (0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2))
    qx = (math.sin(pitch / 2), 0.0, 0.0, math.cos(pitch / 2))
    # q = qy * qx
    x = qy[3] * qx[0] + qy[0] * qx[3] + qy[1] * qx[2] - qy[2] * qx[1]
    y = qy[3] * qx[1] - qy[0] * qx[2] + qy[1] * qx[3] + qy[2] * qx[0]
    z = qy[3] * qx[2] + qy[0] * qx[1] - qy[1] * qx[0] + qy[2] * qx[3]
    w = qy[3] * qx[3] - qy[0] * qx[0] - qy[1] * qx[1] - qy[2] * qx[2]
    return [round(v, 7) for v in (x, y, z, w)]


def main():
    keyframes = []
    steps = int(WAYPOINTS[-1][0] / 0.25)
    for i in range(steps + 1):
        t = i * 0.25
        angle, distance = sample(t)
        a = math.radians(angle)
        position = [round(distance * math.sin(a), 6), EYE_HEIGHT, round(distance * math.cos(a), 6)]
        keyframes.append({"t": t, "position": position, "rotation": look_rotation(position)})
    with open("walkaround.json", "w") as f:
        f.write('{\n  "description": "A viewer walking around the character (made by make_walkaround.py)",\n')
        f.write('  "keyframes": [\n')
        f.write(",\n".join("    " + json.dumps(k) for k in keyframes))
        f.write("\n  ]\n}\n")


if __name__ == "__main__":
    main()
