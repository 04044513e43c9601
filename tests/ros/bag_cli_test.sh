#!/usr/bin/env bash
# `relief simulate --bag` and `relief detect --bag` (docs/ros.md): the bag gives the obstacles that
# the same drive gives as a sequence folder, frame by frame, through /tf and through the pose
# topic; a bad bag ends with one message naming it. Usage: bag_cli_test.sh RELIEF
set -uo pipefail
relief=$1
source "$(dirname "$0")/../cli/contract.sh"

"$relief" simulate --scene complex --seed 3 --frames 8 --out "$work/seq" --bag "$work/drive.bag" 2> /dev/null
check "simulate --bag writes a bag beside the folder" test -s "$work/drive.bag" -a -f "$work/seq/poses.txt"
"$relief" detect --sequence "$work/seq" --json "$work/seq.json"
"$relief" detect --bag "$work/drive.bag" --cloud-topic /points --tf map --json "$work/tf.json" --png "$work/tf.png" \
  --grid "$work/grid.yaml" --map "$work/map.pcd"
check "detect --bag --tf exits 0 and writes every output" test $? -eq 0 -a -s "$work/tf.png" -a -s "$work/grid.pgm" -a -s "$work/map.pcd"
"$relief" detect --bag "$work/drive.bag" --cloud-topic /points --pose-topic /pose --json "$work/pose.json"
check "detect --bag --pose-topic exits 0" test $? -eq 0
check "the bag's frames hold the sequence's obstacles, through /tf and through /pose" python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
load = lambda name: json.load(open(f"{work}/{name}.json"))["frames"]
seq = load("seq")
def sizes(frame):
    return sorted((o["type"], round(o.get("length", o.get("edge_width", 0)), 3), round(o.get("height", o.get("depth", 0)) or 0, 3))
                  for o in frame["obstacles"])
for name in ("tf", "pose"):
    bag = load(name)
    assert len(bag) == len(seq) == 8, (name, len(bag), len(seq))
    for a, b in zip(seq, bag):
        assert sizes(a) == sizes(b), (name, a["index"], sizes(a), sizes(b))
        assert b["source"].startswith("/points@16000000"), b["source"]
    assert len(seq[-1]["obstacles"]) >= 3, seq[-1]["obstacles"]
PY

head -c 100000 "$work/drive.bag" > "$work/cut.bag"
expect_error "a bag cut short" "cut.bag" detect --bag "$work/cut.bag" --cloud-topic /points --tf map
expect_error "a missing topic is named with the bag's topics" "no topic '/velodyne_points'" \
  detect --bag "$work/drive.bag" --cloud-topic /velodyne_points --tf map
expect_error "a pose topic of the wrong type" "topic '/points' is sensor_msgs/PointCloud2" \
  detect --bag "$work/drive.bag" --cloud-topic /points --pose-topic /points
expect_error "a world frame that tf does not have, with the cloud's stamp" "/points@1600000000.000000000" \
  detect --bag "$work/drive.bag" --cloud-topic /points --tf earth
expect_error "--bag without a pose source" "either a pose topic" detect --bag "$work/drive.bag" --cloud-topic /points
expect_error "--tf without --bag" "go with --bag" detect --sequence "$work/seq" --tf map
expect_error "simulate with neither output" "--out FOLDER, --bag FILE" simulate --scene flat

echo "bag command: $passed passed, $failures failed"
[[ $failures -eq 0 ]]
