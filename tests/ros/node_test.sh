#!/usr/bin/env bash
# relief_node against a real ROS master: starts rosmaster on a free port, the node with
# parameters from the command line, then node_check (tests/ros/node_check.cpp), which publishes a
# simulated drive and checks what comes back. Then the node's refusal of a bad parameter.
# Usage: node_test.sh RELIEF_NODE NODE_CHECK
set -euo pipefail
node=$1 check=$2
work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  wait 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
# A port no other test or master uses: ask the kernel for one.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work ROS_LOG_DIR=$work
# Debian's rosmaster is a Python program that needs Debian's python3 (not a venv's).
PATH=/usr/bin:$PATH rosmaster --core -p "$port" > "$work/master.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  if python3 -c "import xmlrpc.client as x; x.ServerProxy('$ROS_MASTER_URI').getPid('/')" 2> /dev/null; then break; fi
  sleep 0.1
done

"$node" points:=/points _world_frame:=map _pose_topic:=/pose _map/length:=30 _ground/th_dist:=0.06 > "$work/node.log" 2>&1 &
pids+=($!)
if ! "$check"; then
  echo "--- relief_node's log:"; cat "$work/node.log"
  exit 1
fi

# A parameter the library refuses ends the node with a message naming the key.
if "$node" __name:=bad _ground/th_dist:=-1 > "$work/bad.log" 2>&1; then
  echo "FAIL: relief_node accepted ground/th_dist -1"; exit 1
fi
grep -q "ground.th_dist" "$work/bad.log" || { echo "FAIL: no message naming ground.th_dist:"; cat "$work/bad.log"; exit 1; }
echo "relief_node: passed"
