#!/usr/bin/env bash
# Issue 15's rig on this machine: three capture agents and one `record` on loopback, two
# Kinect v2-like cameras (512×424) at 30 fps and an Azure-like one (640×576) at 15 fps, for
# SECONDS (60). Each agent replays a simulated session's camera at its recorded pace. Checks:
# every frame accounted for (received + lost = sent + dropped, per camera), the session valid
# (inspect), and, with --clock agent, each frame in the session equal, PNG for PNG, to the one
# the agent replayed at its time. Prints the counts; exit 1 on a mismatch or any frame lost.
#
# With MONITOR=1, a `monitor` subscribes too (each agent waits for both servers): its volume
# curve and breaths must equal, byte for byte, what `process` gives on the recorded session
# (one rig: the Kinect-like session's, and cam2 at the Azure-like session's camera pose, the
# same preset's).
#
#   [FPS=30] [MONITOR=1] bench/three_agents.sh build/src/app/breathcam [SECONDS] [--curve]
#
# --curve: the agents and the server with CURVE keys (breathcam keys), encrypted.
set -uo pipefail
bin=$1
seconds=${2:-60}
fps=${FPS:-30}  # the Kinect-like cameras' rate; the Azure-like one runs at half of it
curve=${3:-}
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; [ -n "${KEEP:-}" ] || rm -rf "$dir"' EXIT
t_start=$(date +%s)
"$bin" simulate --preset paper-table1 --experiments 10 --duration "$seconds" --fps "$fps" --out "$dir/kinect" > /dev/null 2>&1 || exit 1
"$bin" simulate --preset paper-table1 --experiments 10 --duration "$seconds" --fps "$(awk -v f="$fps" 'BEGIN { print f / 2 }')" --sensor azure-nfov --cameras 1 --out "$dir/azure" > /dev/null 2>&1 || exit 1
echo "simulated in $(( $(date +%s) - t_start )) s"
keys_agent=() keys_server=()
if [ "$curve" = --curve ]; then
  "$bin" keys -o "$dir/keys-agent" --name agent > /dev/null && "$bin" keys -o "$dir/keys-server" --name server > /dev/null || exit 1
  mkdir -p "$dir/keys-agent/authorized" && cp "$dir/keys-server/server.key" "$dir/keys-agent/authorized/"
  keys_agent=(--curve-keys "$dir/keys-agent") keys_server=(--curve-keys "$dir/keys-server")
fi
monitor=${MONITOR:-}
roi=0.06,-0.255,-0.02,0.36,-0.045,0.14
if [ -n "$monitor" ]; then
  keys_agent+=(--subscribers 2)
  python3 -c 'import json, sys
rig = json.load(open(sys.argv[1]))
rig["cameras"]["cam2"] = json.load(open(sys.argv[2]))["cameras"]["cam0"]
json.dump(rig, open(sys.argv[3], "w"), indent=1)' "$dir/kinect/exp10/truth/rig.json" "$dir/azure/exp10/truth/rig.json" "$dir/rig3.json" || exit 1
fi
source "$(dirname "$0")/../tests/app/agents.sh"  # start_agent
start_agent cam0 "$dir/kinect/exp10#cam0" "${keys_agent[@]}"
start_agent cam1 "$dir/kinect/exp10#cam1" "${keys_agent[@]}"
start_agent cam2 "$dir/azure/exp10#cam0" --camera-name cam2 "${keys_agent[@]}"
subs=()
for p in $port_cam0 $port_cam1 $port_cam2; do
  subs+=(--subscribe "tcp://127.0.0.1:$p")
  [ "$curve" = --curve ] && echo "tcp://127.0.0.1:$p $(cat "$dir/keys-agent/agent.key")" >> "$dir/keys-server/known_agents"
done
if [ -n "$monitor" ]; then
  "$bin" monitor "${subs[@]}" "${keys_server[@]}" --clock agent --rig "$dir/rig3.json" --roi $roi -o "$dir/mon" > "$dir/monitor.txt" 2>&1 &
  pid_mon=$!
fi
"$bin" record "${subs[@]}" "${keys_server[@]}" --clock agent --idle-stop 3 -o "$dir/rec" > "$dir/record.txt" 2>&1
rc=$?
wait $pid_cam0 $pid_cam1 $pid_cam2
if [ -n "$monitor" ]; then
  sleep 2
  kill -INT $pid_mon
  wait $pid_mon
  grep "frames received\|latency" "$dir/monitor.txt"
fi
cat "$dir/record.txt"
[ "$rc" = 0 ] || exit 1
bad=0 lossy=0
for cam in cam0 cam1 cam2; do
  read -r sent dropped < <(sed -n "s/^capture: $cam: \([0-9]*\) frames sent, \([0-9]*\) dropped.*/\1 \2/p" "$dir/agent-$cam.txt")
  read -r written received lost < <(sed -n "s/^  $cam: \([0-9]*\) frames written, \([0-9]*\) received, \([0-9]*\) lost.*/\1 \2 \3/p" "$dir/record.txt")
  src="$dir/kinect/exp10/$cam"
  [ "$cam" = cam2 ] && src="$dir/azure/exp10/cam0"
  # Each frame written against the replayed one of the same time (--clock agent keeps the
  # agents' stamps, the recording's times): the same PNG, byte for byte.
  same=0
  join <(grep -v '^#' "$src/depth.txt" | sort -k1,1) <(grep -v '^#' "$dir/rec/$cam/depth.txt" | sort -k1,1) > "$dir/join-$cam.txt"
  [ "$(wc -l < "$dir/join-$cam.txt")" = "$written" ] || { echo "  $cam: $(wc -l < "$dir/join-$cam.txt") of $written frames at a replayed time"; same=1; }
  while read -r _ a b; do cmp -s "$src/$a" "$dir/rec/$cam/$b" || { echo "  $cam: $b differs from the replayed $a"; same=1; break; }; done < "$dir/join-$cam.txt"
  frames=$(grep -vc '^#' "$src/depth.txt")
  echo "$cam: replayed $frames, sent $sent + dropped $dropped; received $received + lost $lost; written $written, $([ $same = 0 ] && echo "each equal to the replayed frame of its time" || echo "NOT equal")"
  [ -n "$sent" ] && [ -n "$received" ] && [ $((received + lost)) = $((sent + dropped)) ] && [ "$same" = 0 ] || bad=1
  [ "$written" = "$frames" ] || lossy=1
done
"$bin" inspect "$dir/rec" > /dev/null || { echo "the recorded session does not open"; bad=1; }
if [ -n "$monitor" ]; then
  "$bin" process "$dir/rec" --rig "$dir/rig3.json" --roi $roi -o "$dir/proc" > "$dir/process.txt" 2>&1
  # (report.json's "session" names the source: the folder, or the endpoints.)
  if cmp -s "$dir/proc/volume.csv" "$dir/mon/volume.csv" && cmp -s <(grep -v '^ "session"' "$dir/proc/report.json") <(grep -v '^ "session"' "$dir/mon/report.json"); then
    echo "monitor over the network: volume.csv and report.json equal to process's on the recorded session ($(grep -c '"t_peak_s"' "$dir/proc/report.json") breaths, $(($(wc -l < "$dir/proc/volume.csv") - 1)) samples)"
  else
    echo "monitor over the network DIFFERS from process on the recorded session:"
    diff "$dir/proc/volume.csv" "$dir/mon/volume.csv" | head -4
    diff "$dir/proc/report.json" "$dir/mon/report.json" | head -6
    bad=1
  fi
fi
if [ "$bad" = 1 ]; then
  echo "MISMATCH"
elif [ "$lossy" = 1 ]; then
  echo "three agents, $seconds s: every frame accounted for (received + lost = sent + dropped), the session valid and equal to what arrived; but frames were lost"
else
  echo "three agents, $seconds s: every frame sent arrived and was written, the session valid and equal to what was sent"
fi
exit $(( bad || lossy ))
