#!/usr/bin/env python3
"""Write the conversation example: scene.json, ann.csv, ben.csv, ball.csv.

The character stands at the origin facing +Z (eyes at 1.60 m). Two listeners
stand before it, Ann 0.55 m to its left and Ben 0.55 m to its right, 1.4 m
away, swaying a little and always looking at the character's eyes. A ball lies
on a table to the front right and rolls a short way five times. For ten
minutes the three take turns: Ann, Ben and the character ("self") speak in a
fixed pseudo-random order, utterances of 6 to 30 s with short pauses.
"""
import json
import math
import random

DURATION = 600.0
TARGET = (0.0, 1.60, 0.0)
EYE_HEIGHT = 1.65


def look_rotation(position):
    # The viewer convention: looking along its -Z, yaw then pitch toward the target.
    dx, dy, dz = (TARGET[i] - position[i] for i in range(3))
    yaw = math.atan2(-dx, -dz)
    pitch = math.atan2(dy, math.hypot(dx, dz))
    qy = (0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2))
    qx = (math.sin(pitch / 2), 0.0, 0.0, math.cos(pitch / 2))
    x = qy[3] * qx[0] + qy[0] * qx[3] + qy[1] * qx[2] - qy[2] * qx[1]
    y = qy[3] * qx[1] - qy[0] * qx[2] + qy[1] * qx[3] + qy[2] * qx[0]
    z = qy[3] * qx[2] + qy[0] * qx[1] - qy[1] * qx[0] + qy[2] * qx[3]
    w = qy[3] * qx[3] - qy[0] * qx[0] - qy[1] * qx[1] - qy[2] * qx[2]
    return x, y, z, w


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write("t,px,py,pz,qx,qy,qz,qw\n")
        for row in rows:
            f.write(",".join(f"{v:.6f}".rstrip("0").rstrip(".") for v in row) + "\n")


def person(x, phase):
    # A standing person sways a centimetre or two, slowly (keys every 0.5 s).
    rows = []
    for k in range(int(DURATION * 2) + 1):
        t = k * 0.5
        p = (x + 0.012 * math.sin(0.7 * t + phase), EYE_HEIGHT + 0.004 * math.sin(0.31 * t + phase),
             1.4 + 0.015 * math.sin(0.45 * t + 2 * phase))
        rows.append((t, *p, *look_rotation(p)))
    return rows


def ball():
    # At rest on the table; rolls 20 cm in 1.5 s at each of these times, and back later.
    rows = []
    x = 0.35
    rows.append((0.0, x, 1.0, 0.7, 0, 0, 0, 1))
    for start in (40.0, 130.0, 250.0, 400.0, 520.0):
        rows.append((start, x, 1.0, 0.7, 0, 0, 0, 1))
        x = 0.55 if x == 0.35 else 0.35
        rows.append((start + 1.5, x, 1.0, 0.7, 0, 0, 0, 1))
    rows.append((DURATION, x, 1.0, 0.7, 0, 0, 0, 1))
    return rows


def conversation():
    rng = random.Random(2026)
    speakers = ["ann", "ben", "self"]
    turns, t, last = [], 1.0, None
    while t < DURATION - 8.0:
        speaker = rng.choice([s for s in speakers if s != last])
        length = min(rng.uniform(6.0, 30.0), DURATION - t)
        turns.append({"speaker": speaker, "t0": round(t, 3), "t1": round(t + length, 3)})
        t += length + rng.uniform(0.3, 1.2)
        last = speaker
    return turns


def main():
    write_csv("ann.csv", person(-0.55, 0.0))
    write_csv("ben.csv", person(0.55, 1.3))
    write_csv("ball.csv", ball())
    scene = {
        "format": "gazebake-scene",
        "version": 1,
        "description": "Two listeners and a ball on a table; ten minutes of conversation "
                       "(examples/conversation/make_conversation.py).",
        "targets": [
            {"id": "ann", "kind": "person", "trajectory": "ann.csv"},
            {"id": "ben", "kind": "person", "trajectory": "ben.csv"},
            {"id": "ball", "kind": "object", "trajectory": "ball.csv", "salience": 1.5},
        ],
        "conversation": conversation(),
    }
    with open("scene.json", "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
