#!/usr/bin/env bash
# The main job: set up, build, simulate the paper's "complex" scene with an OS1-64 driving
# towards it, detect the obstacles, and write out/demo/detections.{json,png}.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
relief=build/src/cli/relief
"$relief" simulate --scene complex --seed 3 --sensor os1-64 --frames 20 --out out/demo
"$relief" detect --sequence out/demo --sensor-height 0.8 --sensor os1-64 \
  --json out/demo/detections.json --png out/demo/detections.png --map out/demo/map.pcd
python3 - <<'PY'
import json
frames = json.load(open("out/demo/detections.json"))["frames"]
last = frames[-1]
print(f"{len(frames)} frames; last frame {last['timing_ms']['total']:.2f} ms, obstacles:")
for o in last["obstacles"]:
    if o["type"] == "positive":
        print(f"  box    at ({o['center'][0]:.2f}, {o['center'][1]:.2f})  {o['length']:.2f} x {o['width']:.2f} x {o['height']:.2f} m  yaw {o['yaw']:.2f}  crossable={o['crossable']}")
    elif o["type"] == "negative":
        print(f"  hole   edge at ({o['edge_center'][0]:.2f}, {o['edge_center'][1]:.2f})  depth {o['depth']:.2f} m  crossable={o['crossable']}")
    else:
        print(f"  trench edge at ({o['edge_center'][0]:.2f}, {o['edge_center'][1]:.2f})  span {o['span']:.2f} m  crossable={o['crossable']}")
print("truth:", len(json.load(open("out/demo/truth.json"))["obstacles"]), "obstacles in out/demo/truth.json; picture: out/demo/detections.png")
PY
