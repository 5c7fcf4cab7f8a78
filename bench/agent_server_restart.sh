#!/usr/bin/env bash
# Issue 15's outage run on this machine: three capture agents and one `record` on loopback
# (two Kinect v2-like cameras at FPS, an Azure-like one at half of it), for SECONDS (60). At
# 20 s cam1's agent is killed (SIGKILL) and at 25 s started again; at 40 s the server itself
# is killed (SIGKILL) and at 42 s started again with --resume, while the agents go on.
# Checks: the session opens; in each camera's frames (on the server's clock) the only gaps
# longer than 2.5 frame intervals are the outages (cam1's agent, 20–25 s; the server, 40–42 s,
# every camera) and those the simulated camera has itself; no frame lost within a run; and,
# for the agents that ran throughout, frames sent = written before the server's kill + those
# the resumed server says reached no server + written after it (to one frame: that count is
# an estimate from the gap's length).
#
#   [FPS=15] bench/agent_server_restart.sh build/src/app/breathcam [SECONDS]
set -uo pipefail
bin=$1
seconds=${2:-60}
fps=${FPS:-15}
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$dir"' EXIT
"$bin" simulate --preset paper-table1 --experiments 10 --duration "$seconds" --fps "$fps" --out "$dir/kinect" > /dev/null 2>&1 || exit 1
"$bin" simulate --preset paper-table1 --experiments 10 --duration "$seconds" --fps "$(awk -v f="$fps" 'BEGIN { print f / 2 }')" --sensor azure-nfov --cameras 1 --out "$dir/azure" > /dev/null 2>&1 || exit 1
source "$(dirname "$0")/../tests/app/agents.sh"  # start_agent
start_agent cam0 "$dir/kinect/exp10#cam0"
start_agent cam1 "$dir/kinect/exp10#cam1"
start_agent cam2 "$dir/azure/exp10#cam0" --camera-name cam2
subs=(--subscribe "tcp://127.0.0.1:$port_cam0" --subscribe "tcp://127.0.0.1:$port_cam1" --subscribe "tcp://127.0.0.1:$port_cam2")
t0=$(date +%s.%N)
at() { sleep "$(awk -v t0="$t0" -v t="$1" -v now="$(date +%s.%N)" 'BEGIN { d = t0 + t - now; print (d > 0 ? d : 0) }')"; }
"$bin" record "${subs[@]}" --idle-stop 3 -o "$dir/rec" > "$dir/record-1.txt" 2>&1 &
pid_r=$!
at 20; kill -KILL "$pid_cam1"; echo "20 s: cam1's agent killed"
at 25; at_port=$port_cam1 start_agent cam1b "$dir/kinect/exp10#cam1" --duration $((seconds - 25)); echo "25 s: cam1's agent started again"
at 40; kill -KILL "$pid_r"; echo "40 s: the server killed"
at 42; echo "42 s: the server started again (--resume)"
"$bin" record "${subs[@]}" --idle-stop 3 --resume -o "$dir/rec" > "$dir/record-2.txt" 2>&1
rc=$?
wait 2>/dev/null
echo "--- first run (killed)"; grep -v "frames written$" "$dir/record-1.txt"
echo "--- resumed run"; cat "$dir/record-2.txt"
bad=0
[ "$rc" = 0 ] || { echo "the resumed record failed"; bad=1; }
"$bin" inspect "$dir/rec" > /dev/null || { echo "the recorded session does not open"; bad=1; }
grep -q " lost on the way\| frames lost" "$dir/record-1.txt" && { echo "the first run lost frames:"; grep "lost" "$dir/record-1.txt"; bad=1; }
for cam in cam0 cam1 cam2; do
  # Gaps longer than 2.5 median intervals, as "from–to/missing" on the session's clock less its
  # first frame; "other" ones (not the outages) must be frames the agent itself dropped.
  times=$(grep -v '^#' "$dir/rec/$cam/depth.txt" | cut -d' ' -f1)
  med=$(awk 'NR > 1 { print $1 - p } { p = $1 }' <<< "$times" | sort -g | awk '{ d[NR] = $1 } END { print d[int((NR + 1) / 2)] }')
  read -r outages others missing < <(awk -v med="$med" -v cam="$cam" '
    NR == 1 { t1 = $1 }
    NR > 1 && $1 - p > 2.5 * med {
      a = p - t1; b = $1 - t1; m = int((b - a) / med + 0.5) - 1
      if ((a > 38 && a < 42) || (cam == "cam1" && a > 18 && a < 21)) o = o sprintf("%.2f-%.2f,", a, b)
      else { x = x sprintf("%.2f-%.2f/%d,", a, b, m); n += m }
    }
    { p = $1 }
    END { printf "%s %s %d\n", o == "" ? "none" : o, x == "" ? "none" : x, n }' <<< "$times")
  read -r written earlier lost < <(sed -n "s/^  $cam: \([0-9]*\) frames written (after \([0-9]*\) of an earlier run), [0-9]* received, \([0-9]*\) lost.*/\1 \2 \3/p" "$dir/record-2.txt")
  between=$(sed -n "s/^  $cam: .*about \([0-9]*\) frames that reached no server.*/\1/p" "$dir/record-2.txt")
  agents=$cam; [ "$cam" = cam1 ] && agents="cam1 cam1b"
  sent=0 dropped=0
  for g in $agents; do
    read -r s_ d_ < <(sed -n "s/^capture: $cam: \([0-9]*\) frames sent, \([0-9]*\) dropped.*/\1 \2/p" "$dir/agent-$g.txt")
    sent=$((sent + ${s_:-0})) dropped=$((dropped + ${d_:-0}))
  done
  # The simulated cameras lose frames of their own (sim's drop_prob): gaps the replay has too.
  src="$dir/kinect/exp10/$cam"; [ "$cam" = cam2 ] && src="$dir/azure/exp10/cam0"
  own=$(grep -v '^#' "$src/depth.txt" | cut -d' ' -f1 | awk -v med="$med" 'NR > 1 && $1 - p > 2.5 * med { n += int(($1 - p) / med + 0.5) - 1 } { p = $1 } END { print n + 0 }')
  want=1; [ "$cam" = cam1 ] && want=2
  n=$(tr ',' ' ' <<< "${outages%,}" | wc -w)
  line="$cam: outages ${outages%,} (want $want); other gaps ${others%,} ($missing frames); written $earlier + $written, $between between the runs, lost ${lost:-?}; the agent's drops $dropped, the replayed camera's own gaps $own frames"
  [ "$n" = "$want" ] && [ "${lost:-1}" = 0 ] && [ "$missing" -le $((dropped + own)) ] || bad=1
  if [ "$cam" != cam1 ]; then  # (cam1's first agent was killed before it could count)
    line+="; sent $sent"
    d=$(( sent - earlier - written - between ))
    [ "${d#-}" -le 1 ] || { line+=" (MISMATCH by $d)"; bad=1; }
  fi
  echo "$line"
done
[ "$bad" = 0 ] && echo "outages: every gap accounted for, nothing lost outside them, the session valid" || echo "MISMATCH"
exit $bad
