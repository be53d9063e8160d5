#!/usr/bin/env python3
"""Convert a Corbillon et al. (MMSys'18) navigation trace into a gazebake viewer CSV.

Input: the trace's quaternion file, `timestamp viewpoint w x y z`: head-to-world
rotations in a frame with +X forward, +Y left, +Z up. gazebake's viewer looks
along -Z with +Y up and +X right, so the same rotation there is (w, -y, z, -x)
(gazebake reads these files directly too; see docs/viewer-formats.md).
The trace is orientation only: the head stays at --position. Unlike gazebake's
reader, this script re-centres the heading on its circular mean, so that the
viewer faces the character on average (the recording watched a 360-degree
video, not our character).

Usage: convert_corbillon.py user1_quaternion.txt > user1_session.csv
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


def rotate(q, v):
    x, y, z, w = q
    p = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), (-x, -y, -z, w))
    return p[:3]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("quaternion_file")
    parser.add_argument("--position", type=float, nargs=3, default=(0.0, 1.65, 1.0))
    args = parser.parse_args()
    rows = []
    with open(args.quaternion_file) as f:
        header = f.readline().split()
        if header != ["timestamp", "viewpoint", "w", "x", "y", "z"]:
            sys.exit(f"{args.quaternion_file}:1: unexpected header {header}")
        for number, line in enumerate(f, start=2):
            fields = line.split()
            if not fields:
                continue
            if len(fields) != 6:
                sys.exit(f"{args.quaternion_file}:{number}: expected 6 fields")
            t, _, w, x, y, z = (float(v) for v in fields)
            norm = math.sqrt(w * w + x * x + y * y + z * z)
            rows.append((t, (-y / norm, z / norm, -x / norm, w / norm)))  # (x, y, z, w)
    # Heading of the view direction (-Z) about +Y, averaged on the circle.
    headings = []
    for _, q in rows:
        d = rotate(q, (0.0, 0.0, -1.0))
        headings.append(math.atan2(-d[0], -d[2]))
    mean = math.atan2(sum(math.sin(h) for h in headings), sum(math.cos(h) for h in headings))
    recentre = (0.0, math.sin(-mean / 2), 0.0, math.cos(-mean / 2))
    out = sys.stdout
    out.write("t,px,py,pz,qx,qy,qz,qw\n")
    px, py, pz = args.position
    previous_t = None
    for t, q in rows:
        if previous_t is not None and t <= previous_t:
            sys.exit(f"time {t} does not increase")
        previous_t = t
        q = quat_mul(recentre, q)
        out.write(f"{t:.6f},{px:g},{py:g},{pz:g},{q[0]:.7f},{q[1]:.7f},{q[2]:.7f},{q[3]:.7f}\n")


if __name__ == "__main__":
    main()
