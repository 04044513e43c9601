#!/usr/bin/env python3
"""Where the sides of detected boxes lie against the true faces (docs/evaluation.md).

For each sequence folder written by `relief simulate` (truth.json, poses.txt) and detected with
`relief detect --sequence DIR --json DIR/det.json`, the last frame's boxes are matched to the true
boxes within 8 m of the robot's last pose (the nearest detection within max(0.5 m, half the true
length) of the true centre). Each matched box's four sides are measured in the true box's frame:
the detected extent along the true face's outward normal minus the true half extent, positive
outside the true face. A side faces the robot when the robot lies outside the plane of that true
face. Prints the medians of the facing and the other sides and the mean absolute offset.

    python3 scripts/box_sides.py DIR [DIR ...] [--detections det.json]
"""
import argparse
import json
import math
import statistics
import sys
from pathlib import Path


def robot_position(folder):
    """The translation of poses.txt's last line (KITTI: 12 numbers, row-major 3x4)."""
    lines = [line.split() for line in (folder / "poses.txt").read_text().splitlines() if line.strip()]
    last = [float(v) for v in lines[-1]]
    return last[3], last[7]


def side_offsets(folder, detections_name):
    """(faces_robot, offset in m) for every side of every matched box of one sequence."""
    truth = json.loads((folder / "truth.json").read_text())["obstacles"]
    frames = json.loads((folder / detections_name).read_text())["frames"]
    boxes = [o for o in frames[-1]["obstacles"] if o["type"] == "positive"]
    rx, ry = robot_position(folder)
    out = []
    for true_box in truth:
        if "length" not in true_box:
            continue  # a hole or a trench
        cx, cy = true_box["center"][0], true_box["center"][1]
        if math.hypot(cx - rx, cy - ry) > 8.0 or not boxes:
            continue
        near = min(boxes, key=lambda b: math.hypot(b["center"][0] - cx, b["center"][1] - cy))
        if math.hypot(near["center"][0] - cx, near["center"][1] - cy) > max(0.5, 0.5 * true_box["length"]):
            continue
        yaw = true_box["yaw"]
        e = (math.cos(yaw), math.sin(yaw))
        n = (-e[1], e[0])
        for axis, half in ((e, 0.5 * true_box["length"]), (n, 0.5 * true_box["width"])):
            along = [(x - cx) * axis[0] + (y - cy) * axis[1] for x, y in near["footprint"]]
            for sign, extent in ((1, max(along)), (-1, -min(along))):
                normal = (sign * axis[0], sign * axis[1])
                faces_robot = (rx - cx) * normal[0] + (ry - cy) * normal[1] > half
                out.append((faces_robot, extent - half))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--detections", default="det.json", help="detection JSON in each folder")
    args = parser.parse_args()
    sides = []
    for folder in args.folders:
        sides += side_offsets(folder, args.detections)
    facing = [v for f, v in sides if f]
    others = [v for f, v in sides if not f]
    if not facing or not others:
        sys.exit("box_sides: no matched box sides in these folders")
    print(f"facing the robot: {len(facing)} sides, median {100 * statistics.median(facing):+.1f} cm; "
          f"others: {len(others)} sides, median {100 * statistics.median(others):+.1f} cm; "
          f"mean |offset| {100 * statistics.mean(abs(v) for _, v in sides):.1f} cm")


if __name__ == "__main__":
    main()
