#!/usr/bin/env bash
# The `relief` command's contract: simulate -> detect -> JSON/PNG/PCD, render, config, and one
# clear message with a non-zero exit on every kind of bad input.
set -uo pipefail
relief=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0 passed=0
check() {  # name, then a condition that must hold
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
# expect_error NAME TEXT ARGS...: exits non-zero and stderr names TEXT
expect_error() {
  local name=$1 text=$2; shift 2
  if "$relief" "$@" > "$work/out" 2> "$work/err"; then
    echo "FAIL: $name: exit status 0"; failures=$((failures + 1)); return
  fi
  if ! grep -qF -- "$text" "$work/err"; then
    echo "FAIL: $name: stderr lacks '$text':"; cat "$work/err"; failures=$((failures + 1)); return
  fi
  if [[ $(wc -l < "$work/err") -gt 3 ]]; then
    echo "FAIL: $name: more than one message:"; cat "$work/err"; failures=$((failures + 1)); return
  fi
  passed=$((passed + 1))
}

"$relief" simulate --scene pit --seed 2 --frames 4 --out "$work/seq" 2> /dev/null
check "simulate writes KITTI layout" test -f "$work/seq/velodyne/000003.bin" -a -f "$work/seq/poses.txt" -a -f "$work/seq/truth.json"
"$relief" detect --sequence "$work/seq" --sensor-height 0.8 --json "$work/det.json" --png "$work/det.png" --map "$work/map.pcd"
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
"$relief" render --map "$work/map.pcd" --json "$work/det.json" --out "$work/render.png"
check "render writes a PNG" test -s "$work/render.png"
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
expect_error "neither cloud nor sequence" "either" detect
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

echo "$passed passed, $failures failed"
[[ $failures -eq 0 ]]
