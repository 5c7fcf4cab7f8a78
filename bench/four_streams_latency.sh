#!/usr/bin/env bash
# Issue 15's latency goal on this machine: CAMERAS (4) Kinect v2-like streams (512×424) at FPS
# (30) for SECONDS (30), each from its own capture agent on loopback, into one `monitor` on
# the server's clock (each agent's clock offset measured, every frame put on this computer's
# clock at its capture). Prints the monitor's latency from a frame's capture to its volume
# sample, and from a frame's arrival to it, with the frames received and lost per camera.
# Exit 1 when a frame is lost or the monitor fails (the latency is reported, not judged).
#
#   [CAMERAS=4] [FPS=30] [MONITOR_FLAGS=…] bench/four_streams_latency.sh build/src/app/breathcam [SECONDS]
#
# MONITOR_FLAGS="--mattress-field 1", say: a fixed field order, so that no frame is held back
# while the data choose it (the first 30 of each camera otherwise are: p99 is then theirs).
set -uo pipefail
bin=$1
seconds=${2:-30}
cameras=${CAMERAS:-4}
fps=${FPS:-30}
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$dir"' EXIT
"$bin" simulate --preset paper-table1 --experiments 10 --duration "$seconds" --fps "$fps" --cameras "$cameras" --out "$dir/s" > /dev/null 2>&1 || exit 1
source "$(dirname "$0")/../tests/app/agents.sh"  # start_agent
subs=() pids=()
for ((c = 0; c < cameras; ++c)); do
  start_agent "cam$c" "$dir/s/exp10#cam$c"
  port_var="port_cam$c" pid_var="pid_cam$c"
  subs+=(--subscribe "tcp://127.0.0.1:${!port_var}")
  pids+=("${!pid_var}")
done
"$bin" monitor "${subs[@]}" ${MONITOR_FLAGS:-} --rig "$dir/s/exp10/truth/rig.json" --roi 0.06,-0.255,-0.02,0.36,-0.045,0.14 --events "$dir/events.jsonl" > "$dir/monitor.txt" 2>&1 &
pid_m=$!
wait "${pids[@]}"
sleep 2
kill -INT $pid_m
wait $pid_m
rc=$?
grep "frames received\|latency" "$dir/monitor.txt"
lost=$(sed -n 's/.* frames received, \([0-9]*\) lost on the way.*/\1/p' "$dir/monitor.txt" | paste -sd+ | bc)
[ "$rc" = 0 ] && [ "${lost:-1}" = 0 ] || { echo "FAILED (monitor exit $rc, ${lost:-?} frames lost)"; tail -5 "$dir/monitor.txt"; exit 1; }
echo "$cameras streams at $fps fps for $seconds s: no frame lost"
