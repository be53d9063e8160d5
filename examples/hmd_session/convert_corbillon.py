#!/usr/bin/env python3
"""Convert a Corbillon et al. (MMSys'18) navigation trace into a gazebake viewer CSV.

Input: the trace's euler file, `timestamp viewpoint x y z`, Unity eulerAngles in
radians (the file's header says "yaw pitch roll", but the columns are Unity's
eulerAngles x (pitch), y (heading), z (roll): the heading is the second angle).
Unity is left-handed (+Z forward); gazebake is right-handed with the viewer
looking along its -Z, so each rotation is mirrored in Z:
    q_unity = Ry(y) Rx(x) Rz(z)   ->   q = Ry(-y) Rx(-x) Rz(z).
The trace is orientation only: the head stays at --position. The heading is
re-centred on its circular mean so the viewer faces the character on average
(the recording watched a 360-degree video, not our character).

Usage: convert_corbillon.py user1_euler.txt > session.csv
"""
import argparse
import math
import sys


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def axis_angle(axis, angle):
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("euler_file")
    parser.add_argument("--position", type=float, nargs=3, default=(0.0, 1.65, 1.0))
    args = parser.parse_args()
    rows = []
    with open(args.euler_file) as f:
        header = f.readline().split()
        if header[:2] != ["timestamp", "viewpoint"]:
            sys.exit(f"{args.euler_file}:1: unexpected header {header}")
        for number, line in enumerate(f, start=2):
            fields = line.split()
            if not fields:
                continue
            if len(fields) != 5:
                sys.exit(f"{args.euler_file}:{number}: expected 5 fields")
            t, _, x, y, z = (float(v) for v in fields)
            rows.append((t, x, y, z))
    mean_heading = math.atan2(sum(math.sin(r[2]) for r in rows), sum(math.cos(r[2]) for r in rows))
    out = sys.stdout
    out.write("t,px,py,pz,qx,qy,qz,qw\n")
    px, py, pz = args.position
    previous_t = None
    for t, x, y, z in rows:
        if previous_t is not None and t <= previous_t:
            sys.exit(f"time {t} does not increase")
        previous_t = t
        q = quat_mul(axis_angle((0, 1, 0), -(y - mean_heading)),
                     quat_mul(axis_angle((1, 0, 0), -x), axis_angle((0, 0, 1), z)))
        out.write(f"{t:.6f},{px:g},{py:g},{pz:g},{q[0]:.7f},{q[1]:.7f},{q[2]:.7f},{q[3]:.7f}\n")


if __name__ == "__main__":
    main()
