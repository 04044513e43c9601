#!/usr/bin/env bash
# The `relief` command's contract: simulate -> detect -> JSON/PNG/PCD, render, config, and one
# clear message with a non-zero exit on every kind of bad input.
set -uo pipefail
relief=$1
source "$(dirname "$0")/contract.sh"

"$relief" simulate --scene pit --seed 2 --frames 4 --out "$work/seq" 2> /dev/null
check "simulate writes KITTI layout" test -f "$work/seq/velodyne/000003.bin" -a -f "$work/seq/poses.txt" -a -f "$work/seq/truth.json"
"$relief" detect --sequence "$work/seq" --sensor-height 0.8 --json "$work/det.json" --png "$work/det.png" --map "$work/map.pcd" --grid "$work/grid.yaml"
check "detect exits 0" test $? -eq 0
check "detect JSON has a frame per cloud and the obstacle fields" python3 - "$work/det.json" <<'PY'
import json, sys
frames = json.load(open(sys.argv[1]))["frames"]
assert len(frames) == 4, len(frames)
f = frames[-1]
assert f["index"] == 3 and "total" in f["timing_ms"] and "points_in" in f["counters"]
neg = [o for o in f["obstacles"] if o["type"] == "negative"]
assert neg, f["obstacles"]
for key in ("edge_center", "edge", "normal_yaw", "edge_width", "depth", "depth_is_lower_bound", "crossable", "reason"):
    assert key in neg[0], key
PY
check "detect writes a PNG" bash -c "head -c 8 '$work/det.png' | od -An -c | grep -q 'P   N   G'"
check "detect writes the map as PCD" grep -aq "FIELDS x y z variance" "$work/map.pcd"
check "detect writes the planner grid as a map_server map: the pit lethal, the ground free" python3 - "$work" <<'PY'
import json, math, sys
work = sys.argv[1]
yaml = dict(line.split(": ", 1) for line in open(f"{work}/grid.yaml").read().splitlines())
assert yaml["image"] == '"grid.pgm"' and yaml["mode"] == "raw", yaml
res = float(yaml["resolution"])
x0, y0, _ = (float(v) for v in yaml["origin"].strip("[]").split(","))
data = open(f"{work}/grid.pgm", "rb").read()
header = data.split(b"\n", 3)
assert header[0] == b"P5" and header[2] == b"255", header[:3]
n = int(header[1].split()[0])
pixels = header[3]
assert len(pixels) == n * n
cost = lambda x, y: pixels[(n - 1 - int((y - y0) / res)) * n + int((x - x0) / res)]  # row 0 is the top
f = json.load(open(f"{work}/det.json"))["frames"][-1]
hole = [o for o in f["obstacles"] if o["type"] == "negative"][0]
assert not hole["crossable"]
inside = [hole["edge_center"][0] + 0.3 * math.cos(hole["normal_yaw"]), hole["edge_center"][1] + 0.3 * math.sin(hole["normal_yaw"])]
before = [hole["edge_center"][0] - 0.5 * math.cos(hole["normal_yaw"]), hole["edge_center"][1] - 0.5 * math.sin(hole["normal_yaw"])]
assert cost(*inside) == 100, cost(*inside)
assert cost(*before) == 0, cost(*before)
assert set(pixels) <= {0, 50, 100, 255} and 255 in set(pixels)
PY
"$relief" render --map "$work/map.pcd" --json "$work/det.json" --out "$work/render.png"
check "render writes a PNG" test -s "$work/render.png"
# Issue 15, item 11: the map PCD's float32 x has 8 m steps at 1e8 m (a 20 m map had 3 distinct x).
"$relief" detect --cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0 --map "$work/near_map.pcd" > /dev/null
"$relief" detect --cloud "$work/seq/velodyne/000000.bin" --pose 1e8,-1e8,0.8,0,0,0 --map "$work/far_map.pcd" > /dev/null
check "a map at 1e8 m keeps its cells 0.1 m apart (VIEWPOINT + float32)" python3 - "$work/near_map.pcd" "$work/far_map.pcd" <<'PY'
import struct, sys
def world_xy(path):
    data = open(path, "rb").read()
    end = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    view = [l for l in data[:end].decode().split("\n") if l.startswith("VIEWPOINT")][0].split()[1:]
    v = struct.unpack("<%df" % ((len(data) - end) // 4), data[end:])
    return sorted({round(float(view[0]) + x, 3) for x in v[0::4]}), sorted({round(float(view[1]) + y, 3) for y in v[1::4]})
near, far = world_xy(sys.argv[1]), world_xy(sys.argv[2])
for k, shift in ((0, 1e8), (1, -1e8)):
    assert len(far[k]) == len(near[k]) > 100, (len(far[k]), len(near[k]))
    assert max(abs(f - shift - n) for f, n in zip(far[k], near[k])) < 2e-3
    assert all(abs((b - a) / 0.1 - round((b - a) / 0.1)) < 0.02 for a, b in zip(far[k], far[k][1:]))
PY
"$relief" render --map "$work/near_map.pcd" --out "$work/near_map.png" && "$relief" render --map "$work/far_map.pcd" --out "$work/far_map.png"
# Not byte for byte: at 1e8 m a double's step (15 nm) moves a few returns across a cell border.
check "render reads the map at 1e8 m back on the grid of the map at the origin" python3 -c "
import sys; size = lambda p: open(p, 'rb').read(24)[16:24]
sys.exit(size('$work/near_map.png') != size('$work/far_map.png'))"
"$relief" detect --cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0 > "$work/single.json"
check "single cloud to stdout" python3 -c "import json,sys; assert len(json.load(open('$work/single.json'))['frames']) == 1"
"$relief" config --dump > "$work/config.yaml"
check "config dump lists keys with meanings" grep -q "th_dist: 0.05  # m from the plane" "$work/config.yaml"
"$relief" detect --cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0 --config "$work/config.yaml" > /dev/null
check "the dumped config reads back" test $? -eq 0

expect_error "missing cloud names the file" "nope.pcd" detect --cloud "$work/nope.pcd" --pose 0,0,0,0,0,0
expect_error "bad pose text" "--pose" detect --cloud "$work/seq/velodyne/000000.bin" --pose 1,2,3
expect_error "unknown --set key" "ground.bogus" detect --cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0 --set ground.bogus=1
expect_error "out of range value" "map.resolution" detect --cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0 --set map.resolution=-1
printf 'ground:\n  no_such: 3\n' > "$work/bad.yaml"
expect_error "unknown YAML key" "no_such" detect --cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0 --config "$work/bad.yaml"
cp -r "$work/seq" "$work/badseq"
sed -i '3s/.*/1 0 0 0 0 1 0/' "$work/badseq/poses.txt"
expect_error "bad pose line names its line" ":3" detect --sequence "$work/badseq"
head -c 100 "$work/seq/velodyne/000000.bin" > "$work/badseq/velodyne/000001.bin"
cp "$work/seq/poses.txt" "$work/badseq/poses.txt"
expect_error "truncated cloud names the file" "000001.bin" detect --sequence "$work/badseq"
expect_error "no input" "give one of --cloud (with --pose), --sequence or --bag" detect
expect_error "unknown scene lists the names" "regular" simulate --scene bogus --out "$work/x"

# Device faults: an ICD loader that finds no platform (OCL_ICD_VENDORS names an empty folder).
mkdir -p "$work/no_vendors"
one_cloud=(--cloud "$work/seq/velodyne/000000.bin" --pose 0,0,0.8,0,0,0)
OCL_ICD_VENDORS="$work/no_vendors" expect_error "opencl without a platform is an error" "OpenCL" \
  detect "${one_cloud[@]}" --backend opencl
OCL_ICD_VENDORS="$work/no_vendors" "$relief" detect "${one_cloud[@]}" --backend auto > /dev/null 2> "$work/err"
check "auto without a platform runs on the CPU" test $? -eq 0
check "auto says so once" test "$(grep -c 'notice: backend auto' "$work/err")" -eq 1
RELIEF_BACKEND=cuda expect_error "a bad RELIEF_BACKEND names itself" "RELIEF_BACKEND" detect "${one_cloud[@]}" --backend auto

# Issue 15: hostile inputs, second round. Each case crashed, hung, ran unbounded or was taken
# without a word before its fix; every run is bounded by `timeout` so a regression fails, not hangs.
t() { timeout 20 "$@"; }
printf 'VERSION 0.7\nFIELDS x y z variance\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\nnan 0 0 0\n1 1 0 0\n' > "$work/nan.pcd"
expect_error "render: a NaN x is refused" "nan.pcd" render --map "$work/nan.pcd" --out "$work/n.png"
sed 's/^nan 0 0 0/0 0 inf 0/' "$work/nan.pcd" > "$work/inf.pcd"
expect_error "render: an Inf height is refused" "non-finite" render --map "$work/inf.pcd" --out "$work/n.png"
sed 's/^nan 0 0 0/3e9 0 0 0/' "$work/nan.pcd" > "$work/far.pcd"
expect_error "render: x / resolution beyond INT_MAX is refused" "far.pcd" render --map "$work/far.pcd" --out "$work/n.png"
expect_error "render: a canvas past 8192 cells is refused at once" "--resolution" render --map "$work/map.pcd" --resolution 0.001 --out "$work/n.png"
for far in 1e7 1e8 1e308; do
  python3 - "$work/det.json" "$work/far_$far.json" "$far" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
v = float(sys.argv[3])
d["frames"][-1]["obstacles"] = [{"type": "positive", "center": [v, 0, 0], "length": 1, "width": 1, "height": 1,
    "yaw": 0, "footprint": [[v, 0], [v, 1], [0, 1], [0, 0]]}]
json.dump(d, open(sys.argv[2], "w"))
PY
  start=$SECONDS
  t "$relief" render --map "$work/map.pcd" --json "$work/far_$far.json" --out "$work/far.png"
  check "render: a footprint at $far m is drawn clipped, at once" test $? -eq 0 -a $((SECONDS - start)) -le 2
done
python3 -c "import sys; open(sys.argv[1],'w').write(open(sys.argv[2]).read().replace('\"yaw\": 0', '\"yaw\": 1e999', 1))" "$work/inf.json" "$work/far_1e7.json"
expect_error "render: a JSON number of 1e999 is refused naming the file" "inf.json" render --map "$work/map.pcd" --json "$work/inf.json" --out "$work/n.png"

cp -r "$work/seq" "$work/highseq"
awk 'NR==2 {$12 = "1e39"} {print}' "$work/seq/poses.txt" > "$work/highseq/poses.txt"
expect_error "a pose at z = 1e39 is refused naming frame and poses.txt line" "poses.txt:2" detect --sequence "$work/highseq"
check "...and the pose problem" grep -q "pose: z = 1e+39" "$work/err"

if [[ -w /dev/full ]]; then
  # expect_error sends standard output to a file, so these two run by hand.
  t "$relief" detect --sequence "$work/seq" > /dev/full 2> "$work/err"
  check "detect to a full standard output exits non-zero" test $? -ne 0
  check "...naming standard output" grep -q "standard output" "$work/err"
  expect_error "--json to a full disk names the file" "/dev/full" detect "${one_cloud[@]}" --json /dev/full
  expect_error "--png to a full disk names the file" "/dev/full" detect "${one_cloud[@]}" --json "$work/x.json" --png /dev/full
  expect_error "--map to a full disk names the file" "/dev/full" detect "${one_cloud[@]}" --json "$work/x.json" --map /dev/full
  expect_error "render --out to a full disk names the file" "/dev/full" render --map "$work/map.pcd" --out /dev/full
  "$relief" config --dump > /dev/full 2> "$work/err"
  check "config --dump to a full standard output exits non-zero" test $? -ne 0
  check "...naming standard output" grep -q "standard output" "$work/err"
fi

printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 20000000\nHEIGHT 1\nPOINTS 20000000\nDATA binary_compressed\n' > "$work/big.pcd"
head -c 64 /dev/zero >> "$work/big.pcd"
expect_error "a cloud over input.max_points is refused naming the cap" "input.max_points = 10000000" detect --cloud "$work/big.pcd" --pose 0,0,0.8,0,0,0
expect_error "--max-points lowers the cap" "input.max_points = 1000" detect "${one_cloud[@]}" --max-points 1000
"$relief" config --dump --max-points 123456 > "$work/max_points.yaml"
check "--max-points reaches the configuration" grep -q "max_points: 123456" "$work/max_points.yaml"

cp -r "$work/seq" "$work/longposes"
head -2 "$work/seq/poses.txt" >> "$work/longposes/poses.txt"
expect_error "more poses than clouds is refused" "6 poses for 4 clouds" detect --sequence "$work/longposes"
expect_error "--pose with --sequence is refused" "--pose" detect --sequence "$work/seq" --pose 0,0,0,0,0,0
expect_error "eval --scenes -1 is refused" "--scenes" eval --scenes -1
printf 'ground:\n  th_dist: 0.1\n  th_dist: 0.2\n' > "$work/dup.yaml"
expect_error "a YAML key given twice is refused" "twice" config --dump --config "$work/dup.yaml"
printf 'ground:\n  th_dist: 0.1\n---\nground:\n  th_dist: 0.2\n' > "$work/two.yaml"
expect_error "a second YAML document is refused" "second YAML document" config --dump --config "$work/two.yaml"
python3 -c "print('ground:\n  th_dist: ' + '[' * 100000)" > "$work/deep.yaml"
expect_error "deeply nested YAML names the nesting" "nested deeper" config --dump --config "$work/deep.yaml"
expect_error "--sensor-height 1e-7 is reported as 1e-07" "1e-07" config --dump --sensor-height 1e-7

mkdir -p "$work/pcdseq/velodyne"
cp "$work/seq/poses.txt" "$work/pcdseq/"
python3 - "$work/seq/velodyne" "$work/pcdseq/velodyne" <<'PY'
import struct, sys, os
for i in range(4):
    data = open(os.path.join(sys.argv[1], "%06d.bin" % i), "rb").read()
    n = len(data) // 16
    ext = "pcd" if i % 2 == 0 else "ply"
    out = open(os.path.join(sys.argv[2], "%06d.%s" % (i, ext)), "wb")
    if ext == "pcd":
        out.write(("VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH %d\nHEIGHT 1\nPOINTS %d\nDATA binary\n" % (n, n)).encode())
    else:
        out.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n" % n).encode())
    out.write(data)
PY
"$relief" detect --sequence "$work/pcdseq" --sensor-height 0.8 > "$work/pcdseq.json"
check "velodyne/*.pcd and *.ply make a sequence" python3 -c "import json; assert len(json.load(open('$work/pcdseq.json'))['frames']) == 4"

# Item 10: 2e9 frames made every pose first (8 GB in 60 s, no frame written); now frames stream.
timeout 8 "$relief" simulate --scene flat --sensor vlp16 --frames 2000000000 --out "$work/long" 2> /dev/null
check "simulate --frames 2e9 writes frames from the start" test -f "$work/long/velodyne/000000.bin"
rm -rf "$work/long"

echo "$passed passed, $failures failed"
[[ $failures -eq 0 ]]
