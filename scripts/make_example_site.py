#!/usr/bin/env python3
"""Writes examples/site: a small synthetic site for `latnav features build` (and its CLI test).

The ground truth is analytic, in metres, on a 20 m x 20 m site with its lower-left corner at the
origin (the grid `--grid 80,80,0.25,0,0`):
  - road (label 1, asphalt): the band 8 < y < 12, all along x;
  - gravel (label 3): the disc of radius 1.5 m around (15, 15.5);
  - grass (label 2): everything else;
  - an obstacle (a box 14.6 <= x <= 15.4, 5.1 <= y <= 6.9) that only the LiDAR sees.
Label images are rendered through the pinhole model of latnav's GroundProjection (camera body
x forward, y left, z up; optical z = body x, x = -body y, y = -body z; R = Rz(yaw) Ry(pitch)
Rx(roll), pitch > 0 looks down); a pixel whose ray misses the ground or lands off the site is
label 0 (void). Scans are a 2D LiDAR ray-cast against the box (no return: inf).
Only the Python standard library is used, so anyone can regenerate the files:
  python3 scripts/make_example_site.py examples/site
"""
import math
import os
import struct
import sys
import zlib

SITE = 20.0
CELL = 0.25
WIDTH, HEIGHT, FX, FY, CX, CY = 256, 192, 144.0, 144.0, 127.5, 95.5
MOUNT = dict(x=0.2, y=0.0, z=1.2, roll=0.0, pitch=0.45, yaw=0.0)
# Beyond about 7 m a 0.25 m cell spans less than one pixel row and some cells would catch no
# pixel centre: the range keeps the terrain maps free of such holes.
MAX_RANGE = 7.0
BOX = (14.6, 15.4, 5.1, 6.9)
# Robot poses along the road (x, y, yaw), and one camera pose given directly.
ROBOT_VIEWS = [(1.0, 10.0, 0.0), (6.0, 10.0, 0.0), (11.0, 10.0, 0.0), (19.0, 10.0, math.pi)]
ROBOT_VIEWS += [(x, 10.0, yaw) for x in (3.0, 9.0, 15.0) for yaw in (math.pi / 2, -math.pi / 2)]
CAMERA_VIEW = dict(x=15.0, y=9.0, z=1.4, roll=0.0, pitch=0.5, yaw=math.pi)
SCAN_POSES = [(1.0, 10.0, 0.0), (5.0, 10.0, 0.0), (9.0, 10.0, 0.0), (13.0, 10.0, 0.0)]


def label_at(x, y):
    if not (0.0 <= x < SITE and 0.0 <= y < SITE):
        return 0
    if 8.0 < y < 12.0:
        return 1
    if math.hypot(x - 15.0, y - 15.5) < 1.5:
        return 3
    return 2


def rotation(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def compose(robot, mount):
    x, y, yaw = robot
    c, s = math.cos(yaw), math.sin(yaw)
    return dict(x=x + c * mount["x"] - s * mount["y"], y=y + s * mount["x"] + c * mount["y"], z=mount["z"],
                roll=mount["roll"], pitch=mount["pitch"], yaw=yaw + mount["yaw"])


def render(pose):
    r = rotation(pose["roll"], pose["pitch"], pose["yaw"])
    rows = []
    for v in range(HEIGHT):
        row = bytearray(WIDTH)
        for u in range(WIDTH):
            xn, yn = (u - CX) / FX, (v - CY) / FY
            body = (1.0, -xn, -yn)
            d = [sum(r[i][j] * body[j] for j in range(3)) for i in range(3)]
            if d[2] >= 0:
                continue
            t = -pose["z"] / d[2]
            row[u] = label_at(pose["x"] + t * d[0], pose["y"] + t * d[1])
        rows.append(bytes(row))
    return rows


def write_png(path, rows, width, height):
    raw = b"".join(b"\x00" + r for r in rows)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def box_range(x, y, angle, rmax):
    dx, dy = math.cos(angle), math.sin(angle)
    t0, t1 = 0.0, rmax
    for o, d, lo, hi in ((x, dx, BOX[0], BOX[1]), (y, dy, BOX[2], BOX[3])):
        if abs(d) < 1e-12:
            if not (lo <= o <= hi):
                return None
            continue
        a, b = (lo - o) / d, (hi - o) / d
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 if t0 <= t1 and t0 > 0 else None


def fmt(v):
    return repr(float(v))  # shortest text that reads back to the same double


def main(out):
    os.makedirs(os.path.join(out, "images"), exist_ok=True)
    views = [("robot", compose(p, MOUNT), p) for p in ROBOT_VIEWS] + [("camera", CAMERA_VIEW, None)]
    lines = ["# Keyframes of the example site (written by scripts/make_example_site.py).",
             "description: ten robot poses on the road, looking along it and to both sides, and one camera pose given directly",
             "keyframes:"]
    for i, (kind, pose, robot) in enumerate(views):
        name = "images/kf%d.png" % i
        write_png(os.path.join(out, name), render(pose), WIDTH, HEIGHT)
        lines.append("  - image: " + name)
        if kind == "robot":
            lines.append("    robot: {x: %s, y: %s, yaw: %s}" % (fmt(robot[0]), fmt(robot[1]), fmt(robot[2])))
        else:
            lines.append("    camera: {x: %s, y: %s, z: %s, roll: %s, pitch: %s, yaw: %s}" %
                         tuple(fmt(pose[k]) for k in ("x", "y", "z", "roll", "pitch", "yaw")))
        lines.append("    timestamp: %s" % fmt(2.0 * i))
    with open(os.path.join(out, "keyframes.yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")

    with open(os.path.join(out, "camera.yaml"), "w") as f:
        f.write("# The example site's camera (written by scripts/make_example_site.py): a pinhole\n"
                "# without distortion, 1.2 m up, 0.2 m ahead of the robot's base, pitched 0.45 rad down.\n"
                "width: %d\nheight: %d\nfx: %s\nfy: %s\ncx: %s\ncy: %s\nmax_range_m: %s\n"
                "mounting: {x: %s, y: %s, z: %s, roll: %s, pitch: %s, yaw: %s}\n" %
                (WIDTH, HEIGHT, fmt(FX), fmt(FY), fmt(CX), fmt(CY), fmt(MAX_RANGE),
                 *(fmt(MOUNT[k]) for k in ("x", "y", "z", "roll", "pitch", "yaw"))))

    scan_lines = ["# latnav scan csv format_version 1", "t,x,y,theta,angle_min,angle_increment,range_max,ranges"]
    increment = math.radians(2.0)
    for i, (x, y, theta) in enumerate(SCAN_POSES):
        ranges = []
        for b in range(180):
            r = box_range(x, y, theta - math.pi + b * increment, 12.0)
            ranges.append("inf" if r is None else "%.2f" % r)
        scan_lines.append("%s,%s,%s,%s,%s,%s,12,%s" % (fmt(float(i)), fmt(x), fmt(y), fmt(theta), fmt(-math.pi),
                                                      fmt(increment), ";".join(ranges)))
    with open(os.path.join(out, "scans.csv"), "w") as f:
        f.write("\n".join(scan_lines) + "\n")

    # A binary mask: communication range, a disc of 6 m around a relay at (4, 4); row 0 = top.
    n = int(SITE / CELL)
    rows = []
    for row in range(n):
        y = (n - 1 - row + 0.5) * CELL
        rows.append(bytes(255 if math.hypot((x + 0.5) * CELL - 4.0, y - 4.0) <= 6.0 else 0 for x in range(n)))
    write_png(os.path.join(out, "comms.png"), rows, n, n)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "examples/site")
