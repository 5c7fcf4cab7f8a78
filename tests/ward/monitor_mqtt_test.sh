#!/usr/bin/env bash
# monitor --mqtt through a real broker (docs/ward.md): a Mosquitto of the
# test's own on a free loopback port, Mosquitto's own mosquitto_sub as the
# independent subscriber (a persistent session, like the ward's).
#  1. The simulator's apnea, at recorded speed: state, breaths, figures and the
#     alarm arrive; the broker is stopped before the apnea alarm and started
#     again after it: the monitor reconnects by itself and the alarm raised
#     during the outage arrives after it (QoS 1, persistent sessions); the end
#     leaves the retained state "ended".
#  2. kill -9 of a monitor: the broker publishes its will (the retained state
#     goes offline).
set -uo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
. "$here/broker.sh"
dir=$(mktemp -d)
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  broker_cleanup
  wait 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
fail=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; shift; for f in "$@"; do echo "--- $f"; tail -8 "$f"; done; fail=1; }

broker_init "$dir/broker"
broker_start || exit 1
roi=0.06,-0.255,-0.02,0.36,-0.045,0.14
topics='breathcam/v1/bed/#'
mosquitto_sub -h 127.0.0.1 -p "$broker_port" -i test-watch -c -q 1 -t "$topics" -v > "$dir/sub.txt" 2> "$dir/sub.err" &
pids+=($!)

# 1. Publishing, and a broker restart across the apnea alarm (raised at t ≈ 25 s).
"$bin" monitor sim:apnea --duration 34 --fps 15 --apnea-s 5 --roi $roi --realtime \
  --mqtt 127.0.0.1:"$broker_port" --bed icu-3 --mqtt-keepalive 5 --events "$dir/m1.jsonl" > "$dir/m1.txt" 2>&1 &
m1=$!
pids+=($m1)
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-3/state .*"online":true,"status":"monitoring' 120 && ok monitor-mqtt-state-online || bad monitor-mqtt-state-online "$dir/sub.txt" "$dir/m1.txt"
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-3/breath \{"schema":1,"bed":"icu-3","time":"[0-9T:.-]+Z","type":"breath","t_s":[0-9.]+,"breath":\{"t_start_s"' && ok monitor-mqtt-breath || bad monitor-mqtt-breath "$dir/sub.txt"
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-3/figures \{"schema":1,"bed":"icu-3","time":"[^"]+","t_s":[0-9.]+,"figures":\{"rr_bpm":[0-9.]+,.*"curve":\[\[' && ok monitor-mqtt-figures || bad monitor-mqtt-figures "$dir/sub.txt"
# Stream time 20 s (the apnea's start) reached: stop the broker; start it again once
# the monitor has raised the alarm.
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-3/figures .*"t_s":2[0-9]\.' 120 || bad monitor-mqtt-reached-20s "$dir/sub.txt" "$dir/m1.txt"
broker_stop
grep -q '"type":"alarm_raised".*"alarm":"apnea"' "$dir/sub.txt" && bad monitor-mqtt-alarm-before-outage "$dir/sub.txt"
wait_for "$dir/m1.txt" 'ALARM apnea' 60 && ok monitor-mqtt-alarm-during-outage || bad monitor-mqtt-alarm-during-outage "$dir/m1.txt"
broker_start || exit 1
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-3/alarm \{"schema":1,"bed":"icu-3","time":"[^"]+","type":"alarm_raised","t_s":2[0-9.]+,"alarm":"apnea",.*"priority":"high"\}' && ok monitor-mqtt-alarm-after-restart || bad monitor-mqtt-alarm-after-restart "$dir/sub.txt" "$dir/m1.txt" "$dir/broker/broker.log"
wait $m1 && ok monitor-mqtt-ends || bad monitor-mqtt-ends "$dir/m1.txt"
grep -q "ward: bed icu-3: [0-9]* messages published, \([0-9]*\) of \1 QoS 1 acknowledged, [0-9]* dropped, 2 connections" "$dir/m1.txt" && ok monitor-mqtt-reconnected || bad monitor-mqtt-reconnected "$dir/m1.txt"
grep -q '"type":"warning".*"message":"--mqtt 127.0.0.1:[0-9]*: connection lost' "$dir/m1.jsonl" && grep -q '"message":"--mqtt 127.0.0.1:[0-9]*: connected again' "$dir/m1.jsonl" && ok monitor-mqtt-outage-logged || bad monitor-mqtt-outage-logged "$dir/m1.jsonl"
grep -q '"mqtt":{"bed":"icu-3","published":[0-9]*,"acknowledged":[0-9]*,"pending":0,"dropped":[0-9]*,"connections":2}' "$dir/m1.jsonl" && ok monitor-mqtt-summary || bad monitor-mqtt-summary "$dir/m1.jsonl"
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-3/state .*"online":false,"status":"ended"' && ok monitor-mqtt-ended || bad monitor-mqtt-ended "$dir/sub.txt"
# Each alarm raised in events.jsonl arrived once at least (QoS 1 may repeat).
raised=$(grep -c '"type":"alarm_raised"' "$dir/m1.jsonl")
got=$(grep '^breathcam/v1/bed/icu-3/alarm ' "$dir/sub.txt" | grep -o '"type":"alarm_raised","t_s":[0-9.]*' | sort -u | wc -l)
[ "$raised" -ge 1 ] && [ "$got" -eq "$raised" ] && ok monitor-mqtt-no-alarm-lost || { echo "raised $raised, received $got"; bad monitor-mqtt-no-alarm-lost "$dir/sub.txt"; }
# A newcomer reads the retained state.
timeout 20 mosquitto_sub -h 127.0.0.1 -p "$broker_port" -C 1 -t breathcam/v1/bed/icu-3/state > "$dir/retained.txt" 2>&1
grep -q '"bed":"icu-3","time":"[^"]*","online":false,"status":"ended"' "$dir/retained.txt" && ok monitor-mqtt-retained || bad monitor-mqtt-retained "$dir/retained.txt"

# 2. The will: a monitor killed with SIGKILL shows offline.
"$bin" monitor sim:apnea --duration 60 --fps 15 --roi $roi --realtime \
  --mqtt 127.0.0.1:"$broker_port" --bed icu-4 --mqtt-keepalive 5 --events "$dir/m2.jsonl" > "$dir/m2.txt" 2>&1 &
m2=$!
pids+=($m2)
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-4/state .*"status":"monitoring' 120 || bad monitor-mqtt-second-bed "$dir/m2.txt"
kill -9 $m2
wait $m2 2>/dev/null
wait_for "$dir/sub.txt" '^breathcam/v1/bed/icu-4/state \{"schema":1,"bed":"icu-4","online":false,"status":"offline","reason":"[^"]*last will' 30 && ok monitor-mqtt-will || bad monitor-mqtt-will "$dir/sub.txt" "$dir/broker/broker.log"
timeout 20 mosquitto_sub -h 127.0.0.1 -p "$broker_port" -C 1 -t breathcam/v1/bed/icu-4/state > "$dir/retained4.txt" 2>&1
grep -q '"online":false,"status":"offline"' "$dir/retained4.txt" && ok monitor-mqtt-will-retained || bad monitor-mqtt-will-retained "$dir/retained4.txt"
exit $fail
