#!/usr/bin/env bash
# End-to-end checks of the breathcam command line: a small simulation writes
# and inspects cleanly; broken input gives a clear message and a non-zero exit.
set -uo pipefail
bin=$1
dir=$(mktemp -d)
# Background agents and servers are stopped whatever happens (the test's own jobs only).
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$dir"' EXIT
fail=0
check() {  # check NAME EXPECTED_RC PATTERN -- command…   (EXPECTED_RC "nonzero": any failure)
  local name=$1 want=$2 pattern=$3
  shift 4
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  local rc_ok=0
  if [ "$want" = nonzero ]; then [ "$rc" -ne 0 ] && rc_ok=1; else [ "$rc" -eq "$want" ] && rc_ok=1; fi
  if [ "$rc_ok" -ne 1 ] || ! grep -q -- "$pattern" <<<"$out"; then
    echo "FAIL $name: exit $rc (want $want), output:"
    echo "$out" | tail -5
    fail=1
  else
    echo "ok   $name"
  fi
}
check simulate 0 "wrote" -- "$bin" simulate --preset paper-table1 --experiments 14 --duration 0.2 --out "$dir/sim"
check inspect 0 "exp14" -- "$bin" inspect "$dir/sim" --all-frames
check calibrate 0 "cam0 ↔ cam1: agree" -- "$bin" calibrate "$dir/sim/calib" --board "$dir/sim/board.json" -o "$dir/rig.json"
[ -s "$dir/rig.json" ] && echo "ok   rig-written" || { echo "FAIL rig-written"; fail=1; }
check simulate-ir 0 "wrote" -- "$bin" simulate --preset paper-table1 --experiments 14 --duration 0.2 --ir --out "$dir/simir"
check calibrate-no-board 1 "board not found" -- "$bin" calibrate "$dir/simir/exp14" --board "$dir/sim/board.json" -o "$dir/rig2.json"
check calibrate-no-ir 1 "no IR or colour images" -- "$bin" calibrate "$dir/sim/exp14" --board "$dir/sim/board.json" -o "$dir/rig2.json"
[ ! -e "$dir/rig2.json" ] && echo "ok   no-partial-rig" || { echo "FAIL no-partial-rig"; fail=1; }
check process-auto-roi-too-short 1 "too few frames" -- "$bin" process "$dir/sim/exp14" --rig "$dir/rig.json" -o "$dir/out"
check process 0 "volume samples" -- "$bin" process "$dir/sim/exp14" --rig "$dir/rig.json" --roi 0.06,-0.255,-0.02,0.36,-0.045,0.14 -o "$dir/out"
# spec §5 header; the regional curves (docs/regions.md) and the sample time kernel column
# (docs/volume.md) follow volume_ml
case "$(head -1 "$dir/out/volume.csv")" in "t_s,volume_ml,thorax_ml,abdomen_ml,left_ml,right_ml"|"t_s,volume_ml,thorax_ml,abdomen_ml,left_ml,right_ml,taps") true ;; *) false ;; esac && echo "ok   volume-csv" || { echo "FAIL volume-csv"; head -1 "$dir/out/volume.csv"; fail=1; }
"$bin" process "$dir/sim/exp14" --rig "$dir/rig.json" --roi 0.06,-0.255,-0.02,0.36,-0.045,0.14 --no-regions -o "$dir/out-nr" >/dev/null 2>&1
case "$(head -1 "$dir/out-nr/volume.csv")" in "t_s,volume_ml"|"t_s,volume_ml,taps") true ;; *) false ;; esac && ! grep -q '"regions"' "$dir/out-nr/report.json" && echo "ok   process-no-regions" || { echo "FAIL process-no-regions"; fail=1; }
# Regional breathing (docs/regions.md): a chest that sinks as the abdomen rises is found
# paradoxical, by process on the frames and by analyse on the simulator's true regional curves.
"$bin" simulate --preset paradoxical --duration 10 --roi --out "$dir/para" >/dev/null 2>&1
check process-paradoxical 0 "regions: thorax -.* of Vt.*paradoxical)" -- "$bin" process "$dir/para/para01" --rig "$dir/para/para01/truth/rig.json" -o "$dir/para-p"
grep -q '"line_from": "motion"' "$dir/para-p/report.json" && grep -q '"phase_relation": "paradoxical"' "$dir/para-p/report.json" && grep -q '"tptef_te"' "$dir/para-p/report.json" && grep -q '"tidal_flow"' "$dir/para-p/report.json" && grep -q '"abdomen_lag_deg": [0-9-]' "$dir/para-p/report.json" && grep -q "paradoxical breathing: the abdomen moves against the thorax" "$dir/para-p/report.json" && echo "ok   process-paradoxical-report" || { echo "FAIL process-paradoxical-report"; grep -A16 '"regions"' "$dir/para-p/report.json"; fail=1; }
check analyse-true-regions 0 "regions: thorax -.* of Vt.*paradoxical)" -- "$bin" analyse "$dir/para/para01/truth/volume.csv"
check process-head-toward-bad nonzero "a zero direction" -- "$bin" process "$dir/para/para01" --rig "$dir/para/para01/truth/rig.json" --head-toward 0,0 -o "$dir/para-x"
check process-thorax-line 0 "thorax–abdomen line +0.010 m along the body .*from the option" -- "$bin" process "$dir/para/para01" --rig "$dir/para/para01/truth/rig.json" --thorax-abdomen-line 0.01 -o "$dir/para-l"
grep -q '"format": "breathcam-report"' "$dir/out/report.json" && grep -q "<svg" "$dir/out/volume.svg" && echo "ok   report-and-plot" || { echo "FAIL report-and-plot"; fail=1; }
# analyse: a curve on its own (spec §6), here a sine breath every 3 s, 60 s at 30 Hz, with
# a regional column that the reader ignores; then process's own volume.csv.
awk 'BEGIN { print "t_s,volume_ml,thorax_ml"; for (i = 0; i < 1800; i++) { t = i / 30; v = 1000 + 250 * (1 - cos(2 * 3.14159265 * t / 3)); printf "%.6f,%.4f,%.4f\n", t, v, v / 2 } }' > "$dir/sine.csv"
check analyse 0 "thorax_ml and abdomen_ml: no regional figures" -- "$bin" analyse "$dir/sine.csv" -o "$dir/an"
grep -q "RR  20.00" <("$bin" analyse "$dir/sine.csv") && echo "ok   analyse-rate" || { echo "FAIL analyse-rate"; fail=1; }
grep -q '"method": "curve"' "$dir/an/report.json" && grep -q '"cameras_used": \[\]' "$dir/an/report.json" && grep -q '"session": ".*sine.csv"' "$dir/an/report.json" && grep -q "<svg" "$dir/an/volume.svg" && echo "ok   analyse-report-and-plot" || { echo "FAIL analyse-report-and-plot"; fail=1; }
# The report as a FHIR R4 Bundle (docs/fhir.md), checked against HL7's JSON schema where
# tests/fhir's node modules are installed (scripts/test.sh installs them); the curve as EDF+
# (docs/exports.md; tests/report checks its every sample through EDFlib and MNE).
check analyse-fhir 0 "wrote $dir/sine-fhir.json (FHIR R4 Bundle)" -- "$bin" analyse "$dir/sine.csv" --fhir "$dir/sine-fhir.json" --fhir-patient Patient/1 --start-utc 2026-12-20T10:00:00Z --edf "$dir/sine.edf"
grep -q "wrote $dir/sine.edf (EDF+: 60 s at 30 Hz, 36 annotations)" <("$bin" analyse "$dir/sine.csv" --edf "$dir/sine.edf" --start-utc 2026-12-20T10:00:00Z) && head -c 256 "$dir/sine.edf" | grep -q "20.12.2610.00.00.*EDF+C" && echo "ok   analyse-edf" || { echo "FAIL analyse-edf"; head -c 256 "$dir/sine.edf"; fail=1; }
tr -d ' \n' < "$dir/sine-fhir.json" | grep -q '"code":"9279-1".*"valueQuantity":{"value":20.0,"unit":"breaths/minute","system":"http://unitsofmeasure.org","code":"/min"}' && grep -q '"end": "2026-12-20T10:00:59.966667Z"' "$dir/sine-fhir.json" && echo "ok   analyse-fhir-content" || { echo "FAIL analyse-fhir-content"; grep -n -A3 valueQuantity "$dir/sine-fhir.json" | head -8; fail=1; }
fhir_dir=$(dirname "$0")/../fhir
if [ -d "$fhir_dir/node_modules/ajv" ] && command -v node >/dev/null; then
  check analyse-fhir-schema 0 "" -- node "$fhir_dir/validate.mjs" "$dir/sine-fhir.json"
fi
check analyse-export-bad-start 1 "\"yesterday\": not a UTC time" -- "$bin" analyse "$dir/sine.csv" --edf "$dir/x.edf" --start-utc yesterday
check analyse-export-start-alone 1 "needs --fhir or --edf" -- "$bin" analyse "$dir/sine.csv" --start-utc 2026-12-20T10:00:00Z
check analyse-fhir-patient-alone nonzero "requires --fhir" -- "$bin" analyse "$dir/sine.csv" --fhir-patient Patient/1
"$bin" analyse "$dir/sine.csv" 2>&1 | grep -q "^wrote" && { echo "FAIL analyse-print-only: wrote files without -o"; fail=1; } || echo "ok   analyse-print-only"
# A chest-depth curve falls on inspiration: --invert analyses it the right way up. Here a
# ventilator's breath (1 s linear rise, exponential fall, every 3 s) as a camera in front
# would see it: IT comes out 1 s only with --invert.
awk 'BEGIN { print "t_s,volume_ml"; for (i = 0; i < 1800; i++) { t = i / 30; p = t - 3 * int(t / 3); v = p < 1 ? 500 * p : 500 * exp(-(p - 1) / 0.4); printf "%.6f,%.4f\n", t, 800 - v / 10 } }' > "$dir/depth.csv"
check analyse-invert 0 "IT  \(0\.9[5-9]\|1\.0[0-4]\)" -- "$bin" analyse "$dir/depth.csv" --invert
"$bin" analyse "$dir/depth.csv" 2>&1 | grep -q "IT  \(0\.9[5-9]\|1\.0[0-4]\)" && { echo "FAIL analyse-not-inverted: IT 1 s without --invert"; fail=1; } || echo "ok   analyse-not-inverted"
check analyse-process-output 0 "samples over" -- "$bin" analyse "$dir/out/volume.csv" -o "$dir/an-p"
grep -q '"method": "curve"' "$dir/an-p/report.json" && echo "ok   analyse-process-report" || { echo "FAIL analyse-process-report"; fail=1; }
# Bad curves: exit 1, naming the file (and the line, where there is one).
check analyse-missing 1 "^breathcam: error: .*nowhere.csv: cannot open" -- "$bin" analyse "$dir/nowhere.csv"
printf 't_s,vol\n0,1\n0.1,2\n' > "$dir/bad-header.csv"
check analyse-bad-header 1 "bad-header.csv:1: header has no column volume_ml" -- "$bin" analyse "$dir/bad-header.csv"
printf '0,1\n0.1,2\n' > "$dir/no-header.csv"
check analyse-no-header 1 "no-header.csv:1: no header" -- "$bin" analyse "$dir/no-header.csv"
printf 't_s,volume_ml\n0,1\n0.1,nan\n0.2,2\n' > "$dir/nan.csv"
check analyse-nan 1 "^breathcam: error: .*nan.csv:3: volume_ml is not finite" -- "$bin" analyse "$dir/nan.csv"
printf 't_s,volume_ml\n0,1\ninf,2\n' > "$dir/inf-t.csv"
check analyse-inf-time 1 "inf-t.csv:3: t_s is not finite" -- "$bin" analyse "$dir/inf-t.csv"
printf 't_s,volume_ml\n0,1\n0.1\n' > "$dir/short-row.csv"
check analyse-short-row 1 "short-row.csv:3: too few cells" -- "$bin" analyse "$dir/short-row.csv"
printf 't_s,volume_ml\n0,1\n0.2,2\n0.1,3\n' > "$dir/backwards.csv"
check analyse-time-backwards 1 "backwards.csv:4: t_s must strictly increase" -- "$bin" analyse "$dir/backwards.csv"
printf 't_s,volume_ml\n0,1\n' > "$dir/one.csv"
check analyse-one-sample 1 "one.csv: fewer than two samples" -- "$bin" analyse "$dir/one.csv"
"$bin" analyse "$dir/one.csv" -o "$dir/an-bad" >/dev/null 2>&1
[ ! -e "$dir/an-bad" ] && echo "ok   analyse-no-output-on-error" || { echo "FAIL analyse-no-output-on-error"; fail=1; }
check analyse-help 0 "analyse \[OPTIONS\] curve" -- "$bin" analyse --help
check analyse-help-invert 0 "--invert" -- "$bin" analyse --help
check analyse-bad-flow nonzero "inspiratory-flow" -- "$bin" analyse "$dir/one.csv" --inspiratory-flow square
check unknown-command nonzero '"frobnicate" is not a breathcam command; the commands are: .*analyse' -- "$bin" frobnicate x.csv
check no-command nonzero "the commands are: simulate" -- "$bin"
check process-poisson 0 "method poisson" -- "$bin" process "$dir/sim/exp14" --rig "$dir/rig.json" --method poisson --roi 0.06,-0.255,-0.02,0.36,-0.045,0.14 --save-frame 1 -o "$dir/outp"
[ -s "$dir/outp/frame_000001_cloud.ply" ] && [ -s "$dir/outp/frame_000001_mesh.ply" ] && echo "ok   save-frame-ply" || { echo "FAIL save-frame-ply"; fail=1; }
check process-poisson-roi-outside 1 "only 0 points inside the ROI" -- "$bin" process "$dir/sim/exp14" --rig "$dir/rig.json" --method poisson --roi 3,3,0,3.3,3.2,0.1 -o "$dir/outp2"
check process-roi-outside 1 "outside every camera" -- "$bin" process "$dir/sim/exp14" --rig "$dir/rig.json" --roi 3,3,0,3.3,3.2,0.1 -o "$dir/out2"
# A rig of one camera (cam0 only), from a one-camera simulation.
"$bin" simulate --preset paper-table1 --experiments 14 --duration 0.1 --cameras 1 --out "$dir/one" >/dev/null 2>&1
"$bin" calibrate "$dir/one/calib" --board "$dir/one/board.json" -o "$dir/rig1.json" >/dev/null 2>&1
check process-rig-missing-camera 1 "rig has no camera \"cam1\"" -- "$bin" process "$dir/sim/exp14" --rig "$dir/rig1.json" --roi 0.06,-0.255,-0.02,0.36,-0.045,0.14 -o "$dir/out3"
# validate: calibrates from sim/calib, processes each session with a reference.json; a
# broken reference is a failed row, not a stop.
cp -r "$dir/sim/exp14" "$dir/sim/exp99" && printf '{"vt_ml": 10, "rr_bpm": 50}' > "$dir/sim/exp99/reference.json"
check validate 0 "RMSD" -- "$bin" validate "$dir/sim" -o "$dir/val"
grep -q "exp99.*it_s" "$dir/val/validation.csv" && head -1 "$dir/val/validation.csv" | grep -q ",thorax_share_pct,.*,true_abdomen_lag_deg,error$" && grep -q '"format": "breathcam-validation"' "$dir/val/validation.json" && echo "ok   validate-files" || { echo "FAIL validate-files"; fail=1; }
rm -r "$dir/sim/exp99"
# validate's regional table: breathcam's figures beside those of the session's true regional curves.
"$bin" simulate --preset paper-table1 --experiments 6 --duration 8 --roi --out "$dir/valr" >/dev/null 2>&1
check validate-regions 0 "exp06 *| *4[0-9.]* / 4[0-9.]* | *[45][0-9.]* / 50.0 |" -- "$bin" validate "$dir/valr" --rig "$dir/valr/exp06/truth/rig.json" -o "$dir/valr-out"
python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["sessions"][0]["regions"]; t = s["truth"]; sys.exit(not (abs(s["thorax_share_pct"] - t["thorax_share_pct"]) < 5 and abs(t["left_share_pct"] - 50) < 1 and s["synchronous_breaths"] >= 1))' "$dir/valr-out/validation.json" && echo "ok   validate-regions-json" || { echo "FAIL validate-regions-json"; fail=1; }
# monitor: the live pipeline on a recording gives exactly process's outputs.
"$bin" simulate --preset paper-table1 --experiments 10 --duration 8 --fps 15 --out "$dir/mon" >/dev/null 2>&1
roi10=0.06,-0.255,-0.02,0.36,-0.045,0.14
"$bin" process "$dir/mon/exp10" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/mon-p" --fhir "$dir/mon-p.fhir.json" --edf "$dir/mon-p.edf" --start-utc 2026-12-22T08:00:00.25Z >/dev/null 2>&1
# Its FHIR and EDF+ exports read back against its report.json and volume.csv (EDF+ through
# MNE-Python where Debian's python3-mne is installed), and the bundle against the schema.
if [ -x /usr/bin/python3 ]; then
  check process-exports-read-back 0 "FHIR: 6 Observations" -- /usr/bin/python3 "$(dirname "$0")/exports_check.py" "$dir/mon-p.fhir.json" "$dir/mon-p.edf" "$dir/mon-p/volume.csv" "$dir/mon-p/report.json" 2026-12-22T08:00:00.25Z
fi
if [ -d "$fhir_dir/node_modules/ajv" ] && command -v node >/dev/null; then
  check process-fhir-schema 0 "" -- node "$fhir_dir/validate.mjs" "$dir/mon-p.fhir.json"
fi
# analyse reads process's volume.csv back and finds the same breaths.
"$bin" analyse "$dir/mon-p/volume.csv" -o "$dir/mon-a" >/dev/null 2>&1
[ "$(grep -c '"t_peak_s"' "$dir/mon-a/report.json")" = "$(grep -c '"t_peak_s"' "$dir/mon-p/report.json")" ] && grep -q '"t_peak_s"' "$dir/mon-p/report.json" && echo "ok   analyse-same-breaths" || { echo "FAIL analyse-same-breaths"; fail=1; }
grep -q '"fit_rms_ml"' "$dir/mon-a/report.json" && echo "ok   analyse-fit-rms" || { echo "FAIL analyse-fit-rms"; fail=1; }
"$bin" analyse "$dir/mon-p/volume.csv" --no-breath-fit -o "$dir/mon-a2" >/dev/null 2>&1
! grep -q '"fit_rms_ml"' "$dir/mon-a2/report.json" && grep -q '"t_peak_s"' "$dir/mon-a2/report.json" && echo "ok   analyse-no-breath-fit" || { echo "FAIL analyse-no-breath-fit"; fail=1; }
check monitor-session 0 "latency, frame in" -- "$bin" monitor "$dir/mon/exp10" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/mon-m"
cmp -s "$dir/mon-p/report.json" "$dir/mon-m/report.json" && cmp -s "$dir/mon-p/volume.csv" "$dir/mon-m/volume.csv" && echo "ok   monitor-equals-process" || { echo "FAIL monitor-equals-process"; diff "$dir/mon-p/report.json" "$dir/mon-m/report.json" | head -5; fail=1; }
grep -q '"type":"breath"' "$dir/mon-m/events.jsonl" && grep -q '"type":"summary"' "$dir/mon-m/events.jsonl" && echo "ok   monitor-events" || { echo "FAIL monitor-events"; fail=1; }
# Capture agents on loopback (docs/network.md): each replays one camera at its recorded pace on a
# port of its own choosing; record writes what arrives as a session, monitor processes it live.
# Both must give what the session folder gives, to the byte.
source "$(dirname "$0")/agents.sh"  # start_agent
start_agent a "$dir/mon/exp10#cam0"
start_agent b "$dir/mon/exp10#cam1"
check record-agents 0 "cam1: 120 frames written, 120 received, 0 lost" -- "$bin" record --subscribe tcp://127.0.0.1:$port_a --subscribe tcp://127.0.0.1:$port_b --clock agent --idle-stop 2 -o "$dir/net-rec"
wait $pid_a $pid_b
grep -q "cam0: 120 frames sent, 0 dropped" "$dir/agent-a.txt" && echo "ok   capture-sent-all" || { echo "FAIL capture-sent-all"; cat "$dir/agent-a.txt"; fail=1; }
"$bin" process "$dir/net-rec" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/net-p" >/dev/null 2>&1
cmp -s "$dir/mon-p/volume.csv" "$dir/net-p/volume.csv" && echo "ok   record-equals-session" || { echo "FAIL record-equals-session"; for c in cam0 cam1; do diff "$dir/mon/exp10/$c/depth.txt" "$dir/net-rec/$c/depth.txt" | head -4; done; diff "$dir/mon-p/volume.csv" "$dir/net-p/volume.csv" | head -4; fail=1; }
start_agent c "$dir/mon/exp10#cam0"
start_agent d "$dir/mon/exp10#cam1"
"$bin" monitor --subscribe tcp://127.0.0.1:$port_c --subscribe tcp://127.0.0.1:$port_d --clock agent --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/net-m" > "$dir/net-m.txt" 2>&1 &
pid_m=$!
wait $pid_c $pid_d
sleep 1
kill -INT $pid_m
wait $pid_m && grep -q "cam1: 120 frames received, 0 lost on the way, 1 agent run" "$dir/net-m.txt" && cmp -s "$dir/mon-p/volume.csv" "$dir/net-m/volume.csv" && echo "ok   monitor-agents-equals-process" || { echo "FAIL monitor-agents-equals-process"; tail -5 "$dir/net-m.txt"; fail=1; }
grep -q '"type":"network","t_s":[-0-9.e+]*,"camera":"cam1","received":[0-9]*,"lost":0,"runs":1,"clock":null}' "$dir/net-m/events.jsonl" && grep -q '"network":\[{"camera":"cam[01]","received":120,"lost":0,"runs":1,"clock":null},{"camera":"cam[01]","received":120,"lost":0,"runs":1,"clock":null}\]' "$dir/net-m/events.jsonl" && echo "ok   monitor-network-events" || { echo "FAIL monitor-network-events"; grep network "$dir/net-m/events.jsonl" | head -3; fail=1; }
# On the server's clock (the default): each agent's offset measured, one agent's clock 250 ms
# off and 100 ppm fast; the cameras still line up, and the session says how it was timed.
start_agent e "$dir/mon/exp10#cam0"
start_agent f "$dir/mon/exp10#cam1" --clock-shift 0.25 --clock-drift-ppm 100
check record-server-clock 0 "cam1: 120 frames written, 120 received, 0 lost, 1 agent run; clock " -- "$bin" record --subscribe tcp://127.0.0.1:$port_e --subscribe tcp://127.0.0.1:$port_f --idle-stop 2 -o "$dir/net-clk"
wait $pid_e $pid_f
grep -q "times: the server's clock" "$dir/net-clk/session.json" && echo "ok   record-server-clock-notes" || { echo "FAIL record-server-clock-notes"; fail=1; }
check process-server-clock 0 "RR  [34][0-9]\." -- "$bin" process "$dir/net-clk" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/net-clk-p"
# The monitor on the server's clock logs each agent's measured offset (agent − server) as it goes.
start_agent g "$dir/mon/exp10#cam0"
start_agent h "$dir/mon/exp10#cam1" --clock-shift 0.25 --clock-drift-ppm 100
"$bin" monitor --subscribe tcp://127.0.0.1:$port_g --subscribe tcp://127.0.0.1:$port_h --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 --events "$dir/net-clk-m.jsonl" > "$dir/net-clk-m.txt" 2>&1 &
pid_m=$!
wait $pid_g $pid_h
sleep 1
kill -INT $pid_m
# Each camera's last estimate: cam1's offset is cam0's + 0.25 s, plus the difference of the two
# replays' first frames (6.7 ms) less the time between the two agents' starts (their clocks count
# from when their subscriber came, in whichever order the monitor's connections completed: on a
# loaded machine up to 80 ms either way; net_tests check the 2 ms goal). Without the shift it
# would be about −0.25 s.
offset_of() { grep "\"type\":\"network\".*\"camera\":\"$1\"" "$dir/net-clk-m.jsonl" | tail -1 | sed -n 's/.*"offset_s":\([-0-9.e+]*\).*/\1/p'; }
wait $pid_m && awk -v a="$(offset_of cam0)" -v b="$(offset_of cam1)" 'BEGIN { d = b - a - 0.25; exit !(a != "" && b != "" && d > -0.15 && d < 0.15) }' && echo "ok   monitor-clock-events" || { echo "FAIL monitor-clock-events"; grep network "$dir/net-clk-m.jsonl" | tail -2; tail -3 "$dir/net-clk-m.txt"; fail=1; }
check record-no-agent 1 "0 of 1 cameras sent a frame within 1 s" -- "$bin" record --subscribe tcp://127.0.0.1:9 --wait 1 -o "$dir/net-none"
[ ! -e "$dir/net-none" ] && echo "ok   record-no-partial" || { echo "FAIL record-no-partial"; fail=1; }
# record is valid on disk after every frame (io/session_appender.h): killed with SIGKILL
# halfway, its session opens; --resume continues it, skipping the frames it already holds
# (the agents replay from the start), and the result is the whole session, frame for frame.
start_agent k "$dir/mon/exp10#cam0"
start_agent l "$dir/mon/exp10#cam1"
"$bin" record --subscribe tcp://127.0.0.1:$port_k --subscribe tcp://127.0.0.1:$port_l --clock agent --idle-stop 2 -o "$dir/net-kill" > "$dir/net-kill.txt" 2>&1 &
pid_r=$!
for _ in $(seq 100); do n=$(grep -c png "$dir/net-kill/cam1/depth.txt" 2>/dev/null); [ "${n:-0}" -ge 30 ] && break; sleep 0.05; done
kill -KILL $pid_r
wait $pid_r 2>/dev/null
killed_frames=$(grep -c png "$dir/net-kill/cam0/depth.txt")
check record-killed-is-a-session 0 "cam0" -- "$bin" inspect "$dir/net-kill"
[ "$killed_frames" -gt 0 ] && [ "$killed_frames" -lt 120 ] && echo "ok   record-killed-halfway ($killed_frames frames)" || { echo "FAIL record-killed-halfway: $killed_frames frames"; fail=1; }
wait $pid_k $pid_l
start_agent k "$dir/mon/exp10#cam0"
start_agent l "$dir/mon/exp10#cam1"
check record-resume 0 "cam0: [0-9]* frames written (after $killed_frames of an earlier run), [0-9]* skipped" -- "$bin" record --subscribe tcp://127.0.0.1:$port_k --subscribe tcp://127.0.0.1:$port_l --clock agent --idle-stop 2 --resume -o "$dir/net-kill"
wait $pid_k $pid_l
# (Once in CI, 2026-12-25, cam1's agent sent nothing to this record within 30 s; its own
# words, should that happen again.)
grep -q "frames sent, 0 dropped" "$dir/agent-l.txt" || { echo "agent l (cam1) said:"; tail -5 "$dir/agent-l.txt"; }
"$bin" process "$dir/net-kill" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/net-kill-p" >/dev/null 2>&1
cmp -s "$dir/mon-p/volume.csv" "$dir/net-kill-p/volume.csv" && echo "ok   record-resumed-equals-session" || { echo "FAIL record-resumed-equals-session"; for c in cam0 cam1; do diff "$dir/mon/exp10/$c/depth.txt" "$dir/net-kill/$c/depth.txt" | head -4; done; fail=1; }
# A server killed while its agents go on, and started again with --resume: the frames sent
# in between reached no server, and it says how many (from the gap's length); with them,
# every frame the agent sent is accounted for, to one frame.
start_agent m "$dir/mon/exp10#cam0"
start_agent n "$dir/mon/exp10#cam1"
"$bin" record --subscribe tcp://127.0.0.1:$port_m --subscribe tcp://127.0.0.1:$port_n --idle-stop 2 -o "$dir/net-srv" > "$dir/net-srv.txt" 2>&1 &
pid_r=$!
for _ in $(seq 100); do n=$(grep -c png "$dir/net-srv/cam0/depth.txt" 2>/dev/null); [ "${n:-0}" -ge 15 ] && break; sleep 0.05; done
kill -KILL $pid_r
wait $pid_r 2>/dev/null
sleep 1
"$bin" record --subscribe tcp://127.0.0.1:$port_m --subscribe tcp://127.0.0.1:$port_n --idle-stop 2 --resume -o "$dir/net-srv" > "$dir/net-srv2.txt" 2>&1
wait $pid_m $pid_n
read -r w e b < <(sed -n 's/^  cam0: \([0-9]*\) frames written (after \([0-9]*\) of an earlier run), [0-9]* received, 0 lost, 1 agent run; [0-9.]* s between the runs, about \([0-9]*\) frames that reached no server.*/\1 \2 \3/p' "$dir/net-srv2.txt")
sent=$(sed -n 's/^capture: cam0: \([0-9]*\) frames sent.*/\1/p' "$dir/agent-m.txt")
d=$(( ${sent:-0} - ${w:-0} - ${e:-0} - ${b:-0} ))
[ -n "$w" ] && [ "$b" -gt 0 ] && [ "${d#-}" -le 1 ] && echo "ok   record-server-restart ($e + $b + $w of $sent)" || { echo "FAIL record-server-restart: $e + $b + $w of $sent"; tail -4 "$dir/net-srv2.txt"; fail=1; }
check record-in-use 1 "exists and is not an empty folder (continue it with --resume" -- "$bin" record --subscribe tcp://127.0.0.1:9 --wait 1 -o "$dir/net-kill"
check record-resume-not-a-session 1 "cannot resume: not a session" -- "$bin" record --subscribe tcp://127.0.0.1:9 --wait 1 --resume -o "$dir/net-none2"
# Security (docs/network.md): any address but loopback needs CURVE keys (breathcam keys); an
# agent lets in only the servers its folder's authorized/ names, and logs whom it refused.
check keys 0 "wrote $dir/keys-a/cam0.key (public: give it to the other side)" -- "$bin" keys -o "$dir/keys-a" --name cam0
"$bin" keys -o "$dir/keys-a1" --name cam1 > /dev/null && "$bin" keys -o "$dir/keys-s" --name server > /dev/null && "$bin" keys -o "$dir/keys-x" --name stranger > /dev/null
check keys-no-overwrite 1 "cam0.key: exists: pass --force to replace the key pair" -- "$bin" keys -o "$dir/keys-a" --name cam0
[ "$(stat -c %a "$dir/keys-a/cam0.key_secret")" = 600 ] && [ "$(wc -c < "$dir/keys-a/cam0.key")" = 41 ] && echo "ok   keys-files" || { echo "FAIL keys-files"; ls -l "$dir/keys-a"; fail=1; }
check capture-public-needs-keys 1 "publish tcp://0.0.0.0:5555: not a loopback address, and frames must not cross a network in the clear: give --curve-keys DIR" -- "$bin" capture "$dir/mon/exp10#cam0" --publish tcp://0.0.0.0:5555
check record-public-needs-keys 1 "subscribe tcp://192.0.2.1:5555: not a loopback address" -- "$bin" record --subscribe tcp://192.0.2.1:5555 -o "$dir/net-x"
check monitor-public-needs-keys 1 "subscribe tcp://192.0.2.1:5555: not a loopback address" -- "$bin" monitor --subscribe tcp://192.0.2.1:5555 --rig "$dir/mon/exp10/truth/rig.json"
check calibrate-public-needs-keys 1 "subscribe tcp://192.0.2.1:5555: not a loopback address" -- "$bin" calibrate --subscribe tcp://192.0.2.1:5555 --board "$dir/sim/board.json" -o "$dir/rig-x.json"
[ ! -e "$dir/net-x" ] && echo "ok   public-no-partial" || { echo "FAIL public-no-partial"; fail=1; }
check capture-keys-none-authorised 1 "authorized: no server's public key" -- "$bin" capture "$dir/mon/exp10#cam0" --publish 'tcp://127.0.0.1:*' --curve-keys "$dir/keys-a"
for a in keys-a keys-a1; do mkdir -p "$dir/$a/authorized" && cp "$dir/keys-s/server.key" "$dir/$a/authorized/"; done
start_agent s "$dir/mon/exp10#cam0" --curve-keys "$dir/keys-a"
start_agent t "$dir/mon/exp10#cam1" --curve-keys "$dir/keys-a1"
check record-curve-unknown-agent 1 "known_agents: has no key for tcp://127.0.0.1:$port_s" -- "$bin" record --subscribe tcp://127.0.0.1:$port_s --curve-keys "$dir/keys-s" -o "$dir/net-x"
printf '# the capture agents\ntcp://127.0.0.1:%s %s\ntcp://127.0.0.1:%s %s\n' $port_s "$(cat "$dir/keys-a/cam0.key")" $port_t "$(cat "$dir/keys-a1/cam1.key")" > "$dir/keys-s/known_agents"
# Frames and clock exchanges both encrypted: the server's clock needs the agents' clocks answering.
check record-curve 0 "cam1: 120 frames written, 120 received, 0 lost, 1 agent run; clock " -- "$bin" record --subscribe tcp://127.0.0.1:$port_s --subscribe tcp://127.0.0.1:$port_t --curve-keys "$dir/keys-s" --idle-stop 2 -o "$dir/net-curve"
wait $pid_s $pid_t
grep -q "capture: --publish tcp://127.0.0.1:\*: a server at 127.0.0.1 let in ($dir/keys-a/authorized/server.key)" "$dir/agent-s.txt" && grep -q "cam0: 120 frames sent, 0 dropped (a subscriber's queue full); 0 connections refused" "$dir/agent-s.txt" && echo "ok   capture-curve-let-in" || { echo "FAIL capture-curve-let-in"; cat "$dir/agent-s.txt"; fail=1; }
check process-curve 0 "RR  [34][0-9]\." -- "$bin" process "$dir/net-curve" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 -o "$dir/net-curve-p"
# monitor and calibrate through the same encrypted links: every frame, and a rig whose cameras agree.
start_agent s2 "$dir/mon/exp10#cam0" --curve-keys "$dir/keys-a"
start_agent t2 "$dir/mon/exp10#cam1" --curve-keys "$dir/keys-a1"
start_agent c0 "$dir/sim/calib#cam0" --curve-keys "$dir/keys-a"
start_agent c1 "$dir/sim/calib#cam1" --curve-keys "$dir/keys-a1"
for p in $port_s2 $port_c0; do echo "tcp://127.0.0.1:$p $(cat "$dir/keys-a/cam0.key")" >> "$dir/keys-s/known_agents"; done
for p in $port_t2 $port_c1; do echo "tcp://127.0.0.1:$p $(cat "$dir/keys-a1/cam1.key")" >> "$dir/keys-s/known_agents"; done
"$bin" monitor --subscribe tcp://127.0.0.1:$port_s2 --subscribe tcp://127.0.0.1:$port_t2 --curve-keys "$dir/keys-s" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 --events "$dir/net-curve-m.jsonl" > "$dir/net-curve-m.txt" 2>&1 &
pid_m=$!
check calibrate-curve 0 "cam0 ↔ cam1: agree" -- "$bin" calibrate --subscribe tcp://127.0.0.1:$port_c0 --subscribe tcp://127.0.0.1:$port_c1 --curve-keys "$dir/keys-s" --board "$dir/sim/board.json" --duration 3 -o "$dir/rig-curve.json"
wait $pid_s2 $pid_t2 $pid_c0 $pid_c1
sleep 1
kill -INT $pid_m
wait $pid_m && grep -q "cam0: 120 frames received, 0 lost on the way" "$dir/net-curve-m.txt" && grep -q "cam1: 120 frames received, 0 lost on the way" "$dir/net-curve-m.txt" && echo "ok   monitor-curve" || { echo "FAIL monitor-curve"; tail -5 "$dir/net-curve-m.txt"; fail=1; }
# A server whose key the agent does not hold, and one without keys: no frame, and both sides say why.
start_agent u "$dir/mon/exp10#cam0" --curve-keys "$dir/keys-a"
printf 'tcp://127.0.0.1:%s %s\n' $port_u "$(cat "$dir/keys-a/cam0.key")" > "$dir/keys-x/known_agents"
check record-curve-refused 1 "0 of 1 cameras sent a frame within 2 s on tcp://127.0.0.1:$port_u; tcp://127.0.0.1:$port_u: the agent refused this server (ZAP status 400)" -- "$bin" record --subscribe tcp://127.0.0.1:$port_u --curve-keys "$dir/keys-x" --wait 2 -o "$dir/net-x"
check record-plain-at-curve-agent 1 "0 of 1 cameras sent a frame within 2 s on tcp://127.0.0.1:$port_u; tcp://127.0.0.1:$port_u: \(the agent encrypts (CURVE): give --curve-keys\|a handshake broke off\)" -- "$bin" record --subscribe tcp://127.0.0.1:$port_u --wait 2 -o "$dir/net-x"
kill -TERM $pid_u
wait $pid_u
grep -qF "refused a server at 127.0.0.1: its public key $(cat "$dir/keys-x/stranger.key") is not in $dir/keys-a/authorized/" "$dir/agent-u.txt" && grep -q "refused a server that does not encrypt (no --curve-keys)\|a handshake broke off (.*): a server without --curve-keys" "$dir/agent-u.txt" && grep -q "cam0: 0 frames sent, .*; [1-9][0-9]* connections\? refused; stopped by signal" "$dir/agent-u.txt" && echo "ok   capture-curve-refusals-logged" || { echo "FAIL capture-curve-refusals-logged"; cat "$dir/agent-u.txt"; fail=1; }
[ ! -e "$dir/net-x" ] && echo "ok   refused-no-partial" || { echo "FAIL refused-no-partial"; fail=1; }
# An agent killed (SIGKILL) mid-run and started again on the same port is picked up without
# restarting the servers: the monitor raises camera_lost and clears it, and a record taken at the
# same time holds both runs' frames, none lost within a run, as a valid session. (Killed after 35
# frames: the monitor's heightfield holds its first 30 frames a camera to choose their field order,
# and a camera lost and back within them is not seen to stop.) cam0 replays 24 s and the restarted
# cam1 only 6 s, so that cam1 is back well before cam0 ends however slow the machine: were cam0
# to end first, camera_lost would pass from cam1 to cam0 and never clear.
# (The agents wait for both servers before they send, so that both see every frame.)
"$bin" simulate --preset paper-table1 --experiments 10 --duration 24 --fps 15 --out "$dir/long" >/dev/null 2>&1
start_agent v "$dir/long/exp10#cam0" --subscribers 2
start_agent w "$dir/long/exp10#cam1" --subscribers 2
"$bin" monitor --subscribe tcp://127.0.0.1:$port_v --subscribe tcp://127.0.0.1:$port_w --rig "$dir/long/exp10/truth/rig.json" --roi $roi10 --events "$dir/restart.jsonl" > "$dir/restart-m.txt" 2>&1 &
pid_m=$!
"$bin" record --subscribe tcp://127.0.0.1:$port_v --subscribe tcp://127.0.0.1:$port_w --idle-stop 3 -o "$dir/net-restart" > "$dir/restart-r.txt" 2>&1 &
pid_r=$!
for _ in $(seq 400); do n=$(grep -c png "$dir/net-restart/cam1/depth.txt" 2>/dev/null); [ "${n:-0}" -ge 35 ] && break; sleep 0.05; done
kill -KILL $pid_w
wait $pid_w 2>/dev/null
# Restarted once cam0 has gone on for 10 frames (0.7 s; the new agent's start adds more) without
# it, as the record sees it: longer than the 0.5 s after which the monitor counts a camera
# stopped, and found however far behind the monitor is.
k0=$(grep -c png "$dir/net-restart/cam0/depth.txt")
for _ in $(seq 400); do [ "$(grep -c png "$dir/net-restart/cam0/depth.txt")" -ge $((k0 + 10)) ] && break; sleep 0.05; done
at_port=$port_w start_agent w2 "$dir/long/exp10#cam1" --subscribers 2 --duration 6
wait $pid_v $pid_w2
wait $pid_r
sleep 1
kill -INT $pid_m
wait $pid_m
grep -q "cam1: 90 frames sent, 0 dropped" "$dir/agent-w2.txt" && echo "ok   agent-restarted-same-port" || { echo "FAIL agent-restarted-same-port"; cat "$dir/agent-w2.txt"; fail=1; }
# camera_lost for cam1, then cleared, in that order.
grep -E '"type":"alarm_(raised|cleared)".*"alarm":"camera_lost"' "$dir/restart.jsonl" | head -2 | sed 's/.*"type":"\(alarm_[a-z]*\)".*"message":"\([^"]*\)".*/\1 \2/' > "$dir/restart-alarms.txt"
[ "$(sed -n 1p "$dir/restart-alarms.txt")" = "alarm_raised cam1 stopped sending frames; monitoring goes on with the others" ] && [ "$(sed -n 2p "$dir/restart-alarms.txt")" = "alarm_cleared every camera is sending again" ] && echo "ok   monitor-agent-restart-alarm" || { echo "FAIL monitor-agent-restart-alarm"; grep camera_lost "$dir/restart.jsonl"; tail -5 "$dir/restart-m.txt"; fail=1; }
grep -q '"type":"network".*"camera":"cam1","received":[0-9]*,"lost":0,"runs":2' "$dir/restart.jsonl" && echo "ok   monitor-agent-restart-runs" || { echo "FAIL monitor-agent-restart-runs"; grep network "$dir/restart.jsonl" | tail -3; fail=1; }
check record-agent-restart-is-a-session 0 "cam1" -- "$bin" inspect "$dir/net-restart" --all-frames
w1=$(sed -n 's/.*cam1: \([0-9]*\) frames written, \([0-9]*\) received, 0 lost, 2 agent runs.*/\1 \2/p' "$dir/restart-r.txt")
read -r w_written w_received <<<"$w1"
[ -n "$w1" ] && [ "$w_written" = "$w_received" ] && [ "$w_written" -ge 125 ] && [ "$(grep -c png "$dir/net-restart/cam1/depth.txt")" = "$w_written" ] && echo "ok   record-agent-restart-both-runs ($w_written frames of cam1)" || { echo "FAIL record-agent-restart-both-runs"; cat "$dir/restart-r.txt"; fail=1; }
# Three agents into one record, every frame accounted for (received + lost = sent + dropped): two
# Kinect v2-like cameras and an Azure-like 640×576 one, sent as cam2. Issue 15's 60 s run of
# this is bench/three_agents.sh (docs/network.md); here 8 s at 15 fps.
"$bin" simulate --preset paper-table1 --experiments 10 --duration 8 --fps 15 --sensor azure-nfov --cameras 1 --out "$dir/az3" > /dev/null 2>&1
start_agent x "$dir/mon/exp10#cam0"
start_agent y "$dir/mon/exp10#cam1"
start_agent z "$dir/az3/exp10#cam0" --camera-name cam2
"$bin" record --subscribe tcp://127.0.0.1:$port_x --subscribe tcp://127.0.0.1:$port_y --subscribe tcp://127.0.0.1:$port_z --idle-stop 2 -o "$dir/net-three" > "$dir/three.txt" 2>&1
wait $pid_x $pid_y $pid_z
accounted() {  # accounted RECORD_OUTPUT AGENT_LOG…: each agent's camera: received + lost = sent + dropped
  local bad=0 f cam sent dropped rec lost
  for f in "${@:2}"; do
    read -r cam sent dropped < <(sed -n 's/^capture: \([a-z0-9]*\): \([0-9]*\) frames sent, \([0-9]*\) dropped.*/\1 \2 \3/p' "$f")
    read -r rec lost < <(sed -n "s/^  $cam: [0-9]* frames written.*, \([0-9]*\) received, \([0-9]*\) lost.*/\1 \2/p" "$1")
    echo "     $cam: sent $sent + dropped $dropped, received $rec + lost $lost"
    [ -n "$cam" ] && [ -n "$rec" ] && [ $((rec + lost)) = $((sent + dropped)) ] || bad=1
  done
  return $bad
}
grep -q "cam2: 120 frames written, 120 received, 0 lost, 1 agent run" "$dir/three.txt" && accounted "$dir/three.txt" "$dir/agent-x.txt" "$dir/agent-y.txt" "$dir/agent-z.txt" && echo "ok   record-three-agents" || { echo "FAIL record-three-agents"; cat "$dir/three.txt"; fail=1; }
check record-three-agents-session 0 "cam2" -- "$bin" inspect "$dir/net-three" --all-frames
check capture-two-cameras 1 "has several cameras (cam0, cam1): choose one with #CAMERA" -- "$bin" capture "$dir/mon/exp10" --publish 'tcp://127.0.0.1:*'
check capture-bad-endpoint 1 "cannot bind" -- "$bin" capture "$dir/mon/exp10#cam0" --publish tcp://127.0.0.1:x
# A camera that stops mid-run: the monitor carries on with the other and says so.
head -n 62 "$dir/mon/exp10/cam1/depth.txt" > "$dir/d.txt" && mv "$dir/d.txt" "$dir/mon/exp10/cam1/depth.txt"
check monitor-camera-stops 0 "ALARM camera_lost: cam1 stopped sending frames" -- "$bin" monitor "$dir/mon/exp10" --rig "$dir/mon/exp10/truth/rig.json" --roi $roi10 --events "$dir/stop.jsonl" -o "$dir/stop-m"
# -o writes the curve as EDF+ too (docs/exports.md), every alarm an annotation beside the breaths',
# and the regional curves as signals after Volume (the header's labels, 16 characters each).
head -c 256 "$dir/stop-m/volume.edf" | grep -q "EDF+C" && grep -a -q "Alarm camera_lost" "$dir/stop-m/volume.edf" && grep -a -q "Inspiration" "$dir/stop-m/volume.edf" && echo "ok   monitor-edf-alarms" || { echo "FAIL monitor-edf-alarms"; ls "$dir/stop-m"; fail=1; }
head -c 352 "$dir/stop-m/volume.edf" | tail -c 96 | grep -q "^Volume  *Thorax  *Abdomen  *Left  *Right  *EDF Annotations" && echo "ok   monitor-edf-regions" || { echo "FAIL monitor-edf-regions"; head -c 352 "$dir/stop-m/volume.edf" | tail -c 96; fail=1; }
grep -q '"type":"breath","t_s":[67]' "$dir/stop.jsonl" && echo "ok   monitor-breaths-after-stop" || { echo "FAIL monitor-breaths-after-stop"; fail=1; }
check monitor-no-rig 1 "--rig RIG.json is required" -- "$bin" monitor "$dir/mon/exp10" -o "$dir/mon-x"
check monitor-poisson 1 "only --method heightfield" -- "$bin" monitor "$dir/mon/exp10" --rig "$dir/mon/exp10/truth/rig.json" --method poisson
# The simulator streaming an apnea (from t = 20 s): the alarm, timestamped, in the log.
# With --fhir-dir (docs/fhir.md): a bundle at 10 and 20 s and one for the last 8 s; the
# apnea period's respiratory rate absent, with its reason; numbered on after a restart.
mkdir -p "$dir/fhir-mon" && echo '{}' > "$dir/fhir-mon/breathcam-000041.json"
check monitor-sim-apnea 0 "ALARM apnea" -- "$bin" monitor sim:apnea --duration 28 --fps 15 --apnea-s 5 --roi $roi10 --events "$dir/apnea.jsonl" --fhir-dir "$dir/fhir-mon" --fhir-every 10 --fhir-patient Patient/7
grep -q '"type":"alarm_raised","t_s":2[0-9.]*,"alarm":"apnea"' "$dir/apnea.jsonl" && echo "ok   monitor-apnea-event" || { echo "FAIL monitor-apnea-event"; grep alarm "$dir/apnea.jsonl" | head -3; fail=1; }
[ "$(grep -c '"type":"fhir"' "$dir/apnea.jsonl")" = 3 ] && [ -s "$dir/fhir-mon/breathcam-000042.json" ] && [ -s "$dir/fhir-mon/breathcam-000044.json" ] && [ ! -e "$dir/fhir-mon/breathcam-000045.json" ] && echo "ok   monitor-fhir-periods" || { echo "FAIL monitor-fhir-periods"; ls "$dir/fhir-mon"; fail=1; }
tr -d ' \n' < "$dir/fhir-mon/breathcam-000042.json" | grep -q '"code":"9279-1".*"valueQuantity":{"value":[0-9.]*,"unit":"breaths/minute"' && tr -d ' \n' < "$dir/fhir-mon/breathcam-000044.json" | grep -q '"code":"9279-1".*"dataAbsentReason"' && grep -q '"reference": "Patient/7"' "$dir/fhir-mon/breathcam-000043.json" && echo "ok   monitor-fhir-content" || { echo "FAIL monitor-fhir-content"; fail=1; }
if [ -d "$fhir_dir/node_modules/ajv" ] && command -v node >/dev/null; then
  check monitor-fhir-schema 0 "" -- node "$fhir_dir/validate.mjs" "$dir/fhir-mon/breathcam-000042.json" "$dir/fhir-mon/breathcam-000043.json" "$dir/fhir-mon/breathcam-000044.json"
fi
check monitor-fhir-every-short nonzero "fhir-every" -- "$bin" monitor sim:apnea --fhir-dir "$dir/fhir-mon" --fhir-every 5
check monitor-fhir-every-alone nonzero "requires --fhir-dir" -- "$bin" monitor sim:apnea --fhir-every 60
check monitor-fhir-dir-file 1 "cannot make the FHIR folder" -- "$bin" monitor sim:apnea --fhir-dir "$dir/fhir-mon/breathcam-000042.json"
# monitor --mqtt (docs/ward.md; tests/ward/ runs it against a broker): bad input is refused
# before anything starts.
check monitor-mqtt-needs-bed nonzero "\-\-mqtt requires \-\-bed" -- "$bin" monitor sim:apnea --mqtt 127.0.0.1:1883
check monitor-bed-needs-mqtt nonzero "\-\-bed requires \-\-mqtt" -- "$bin" monitor sim:apnea --bed 3
check monitor-mqtt-bad-address 1 "^breathcam: error: --mqtt broker.local: expected HOST:PORT, e.g. 127.0.0.1:1883" -- "$bin" monitor sim:apnea --mqtt broker.local --bed 3
check monitor-mqtt-bad-port 1 "^breathcam: error: --mqtt 127.0.0.1:80x: the port is not a number" -- "$bin" monitor sim:apnea --mqtt 127.0.0.1:80x --bed 3
check monitor-mqtt-bad-bed 1 "^breathcam: error: --bed \"ward/3\": '/' separates MQTT topic levels" -- "$bin" monitor sim:apnea --mqtt 127.0.0.1:1883 --bed ward/3
check monitor-mqtt-wildcard-bed 1 "^breathcam: error: --bed \"3+\": '+' is an MQTT wildcard" -- "$bin" monitor sim:apnea --mqtt 127.0.0.1:1883 --bed 3+
check monitor-mqtt-password-unreadable 1 "^breathcam: error: --mqtt 127.0.0.1:1883: --mqtt-password-file $dir/nowhere.txt: cannot read it" -- "$bin" monitor sim:apnea --mqtt 127.0.0.1:1883 --bed 3 --mqtt-user nurse --mqtt-password-file "$dir/nowhere.txt"
check monitor-mqtt-remote-needs-auth 1 "^breathcam: error: --mqtt 10.0.0.5:1883: a broker beyond this machine needs --mqtt-user" -- "$bin" monitor sim:apnea --mqtt 10.0.0.5:1883 --bed 3
no_broker=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
check monitor-mqtt-no-broker 1 "^breathcam: error: --mqtt 127.0.0.1:$no_broker: connection refused" -- "$bin" monitor sim:apnea --mqtt 127.0.0.1:$no_broker --bed 3
# ward (docs/ward.md; tests/dashboard/ward_test.mjs runs it): the same refusals.
check ward-needs-mqtt nonzero "\-\-mqtt is required" -- "$bin" ward
check ward-mqtt-bad-address 1 "^breathcam: error: --mqtt broker.local: expected HOST:PORT" -- "$bin" ward --mqtt broker.local
check ward-mqtt-no-broker 1 "^breathcam: error: --mqtt 127.0.0.1:$no_broker: connection refused" -- "$bin" ward --mqtt 127.0.0.1:$no_broker --http 127.0.0.1:0
check ward-http-remote-needs-token 1 "^breathcam: error: --http 10.0.0.5: listening beyond this machine needs --http-token" -- "$bin" ward --mqtt 127.0.0.1:$no_broker --http 10.0.0.5:8090
# import: a recording a real Azure Kinect wrote (tests/data/fixtures, from ../shared/fixtures), as a session folder.
fixtures="$(cd "$(dirname "$0")/.." && pwd)/data/fixtures"
mkv="$fixtures/azure-kinect/recording.mkv"
if [ -f "$mkv" ]; then
  check import-mkv 0 "wrote .*1 camera, 1 frames" -- "$bin" import "$mkv" -o "$dir/imp"
  check import-inspect 0 "recording 640×576  504.6/504.7 .* yes .*165–3690" -- "$bin" inspect "$dir/imp" --all-frames
  check import-exists 1 "pass --force" -- "$bin" import "$mkv" -o "$dir/imp"
  check import-same-name 1 "like another recording's" -- "$bin" import "$mkv" "$mkv" -o "$dir/imp2"
  check import-two-cameras 0 "2 cameras, 2 frames (left 1, right 1)" -- "$bin" import "$mkv" "$mkv" --camera left --camera right -o "$dir/imp2"
  check import-bad-offset 1 "expected CAMERA=SECONDS" -- "$bin" import "$mkv" --offset cam1 -o "$dir/imp3"
  check import-offset-unknown 1 "no recording's camera is named \"cam9\"" -- "$bin" import "$mkv" --offset cam9=0.1 -o "$dir/imp3"
  printf 'not a recording' > "$dir/fake.mkv"
  check import-not-mkv 1 "fake.mkv: cannot be read" -- "$bin" import "$dir/fake.mkv" -o "$dir/imp3"
  check import-unknown-ext 1 "is not a recording breathcam reads" -- "$bin" import "$dir/sine.csv" -o "$dir/imp3"
  ls -d "$dir"/imp3* > /dev/null 2>&1 && { echo "FAIL import-no-partial"; fail=1; } || echo "ok   import-no-partial"
else
  echo "skip import: $mkv is absent"
fi
bag="$fixtures/realsense/single_depth_color_640x480.bag"
if [ -f "$bag" ]; then
  check import-bag 0 "wrote .*1 camera, 2 frames" -- "$bin" import "$bag" -o "$dir/impbag"
  check import-bag-inspect 0 "single_depth_color_640x480 640×480  390.4/390.4 " -- "$bin" inspect "$dir/impbag"
  [ -f "$mkv" ] && check import-mkv-and-bag 0 "2 cameras, 3 frames" -- "$bin" import "$mkv" "$bag" -o "$dir/impmix"
else
  echo "skip import-bag: $bag is absent"
fi
# A round trip through the vendor's format: a simulated Azure Kinect session, each camera
# written as a k4arecorder-layout MKV (tests/io/session_to_mkv.cpp), processed directly and
# imported: the same volume.csv to the byte. FFmpeg's Matroska muxer keeps whole milliseconds,
# so the session's times are put on that grid first; --offset gives each camera its start back.
to_mkv=${2:-}
if [ -n "$to_mkv" ]; then
  "$bin" simulate --preset paper-table1 --experiments 9 --duration 6 --sensor azure-nfov --out "$dir/az" > /dev/null 2>&1
  "$bin" calibrate "$dir/az/calib" --board "$dir/az/board.json" -o "$dir/az/rig.json" > /dev/null 2>&1
  offsets=()
  for c in cam0 cam1; do
    awk '/^#/ { print; next } { printf "%.3f %s\n", $1, $2 }' "$dir/az/exp09/$c/depth.txt" > "$dir/t.txt" && mv "$dir/t.txt" "$dir/az/exp09/$c/depth.txt"
    "$to_mkv" "$dir/az/exp09" $c "$dir/az/$c.mkv" > /dev/null
    offsets+=(--offset "$c=$(awk '!/^#/ { print $1; exit }' "$dir/az/exp09/$c/depth.txt")")
  done
  check mkv-process-session 0 "wrote" -- "$bin" process "$dir/az/exp09" --rig "$dir/az/rig.json" -o "$dir/az/out-s"
  check mkv-process-direct 0 "wrote" -- "$bin" process "$dir/az/cam0.mkv" "$dir/az/cam1.mkv" "${offsets[@]}" --rig "$dir/az/rig.json" -o "$dir/az/out-m"
  check mkv-import-sim 0 "2 cameras" -- "$bin" import "$dir/az/cam0.mkv" "$dir/az/cam1.mkv" "${offsets[@]}" -o "$dir/az/imp"
  check mkv-process-imported 0 "wrote" -- "$bin" process "$dir/az/imp" --rig "$dir/az/rig.json" -o "$dir/az/out-i"
  cmp -s "$dir/az/out-m/volume.csv" "$dir/az/out-i/volume.csv" && echo "ok   mkv-direct-equals-imported" || { echo "FAIL mkv-direct-equals-imported"; fail=1; }
  cmp -s "$dir/az/out-s/volume.csv" "$dir/az/out-m/volume.csv" && echo "ok   mkv-round-trip-equals-session" || { echo "FAIL mkv-round-trip-equals-session"; diff "$dir/az/out-s/volume.csv" "$dir/az/out-m/volume.csv" | head -3; fail=1; }
  # The other commands take recordings too: a folder of them (cameras named after the files).
  mkdir -p "$dir/az/rec/calib" "$dir/az/rec/exp09"
  cp "$dir/az/board.json" "$dir/az/rec/"
  cp "$dir/az/exp09/reference.json" "$dir/az/cam0.mkv" "$dir/az/cam1.mkv" "$dir/az/rec/exp09/"
  for c in cam0 cam1; do "$to_mkv" "$dir/az/calib" $c "$dir/az/rec/calib/$c.mkv" > /dev/null; done
  check inspect-recordings 0 "cam1 .*640×576 .* 179 .*5.967 " -- "$bin" inspect "$dir/az/rec/exp09"
  check process-recordings-folder 0 "wrote" -- "$bin" process "$dir/az/rec/exp09" "${offsets[@]}" --rig "$dir/az/rig.json" -o "$dir/az/out-f"
  cmp -s "$dir/az/out-s/volume.csv" "$dir/az/out-f/volume.csv" && echo "ok   recordings-folder-equals-session" || { echo "FAIL recordings-folder-equals-session"; fail=1; }
  check monitor-recordings 0 "end of stream" -- "$bin" monitor "$dir/az/cam0.mkv" "$dir/az/cam1.mkv" "${offsets[@]}" --rig "$dir/az/rig.json" -o "$dir/az/out-mon"
  cmp -s "$dir/az/out-s/volume.csv" "$dir/az/out-mon/volume.csv" && echo "ok   monitor-recordings-equals-session" || { echo "FAIL monitor-recordings-equals-session"; fail=1; }
  # The board found in the MKVs' IR: the same poses as from the session (two frames a camera).
  "$bin" calibrate "$dir/az/calib" --board "$dir/az/board.json" --max-frames 2 -o "$dir/az/rig2.json" 2>/dev/null | grep -v '^wrote' > "$dir/az/cal-s.txt"
  "$bin" calibrate "$dir/az/rec/calib" --board "$dir/az/board.json" --max-frames 2 -o "$dir/az/rig-m.json" 2>/dev/null | grep -v '^wrote' > "$dir/az/cal-m.txt"
  grep -q "cam0 ↔ cam1: agree" "$dir/az/cal-m.txt" && echo "ok   calibrate-recordings" || { echo "FAIL calibrate-recordings"; cat "$dir/az/cal-m.txt"; fail=1; }
  cmp -s "$dir/az/cal-s.txt" "$dir/az/cal-m.txt" && echo "ok   calibrate-recordings-equals-session" || { echo "FAIL calibrate-recordings-equals-session"; diff "$dir/az/cal-s.txt" "$dir/az/cal-m.txt" | head -5; fail=1; }
  # A recording cut short: the monitor carries on and says so in its events.
  mkdir -p "$dir/az/cut" && head -c $(( $(stat -c %s "$dir/az/cam0.mkv") * 6 / 10 )) "$dir/az/cam0.mkv" > "$dir/az/cut/cam0.mkv" && cp "$dir/az/cam1.mkv" "$dir/az/cut/"
  check monitor-cut-recording 0 "end of stream" -- "$bin" monitor "$dir/az/cut" --rig "$dir/az/rig.json" --events "$dir/az/cut.jsonl"
  grep -q '"type":"warning".*cam0.mkv: .*cut short' "$dir/az/cut.jsonl" && echo "ok   monitor-cut-recording-event" || { echo "FAIL monitor-cut-recording-event"; fail=1; }
  check validate-recordings 0 "exp09 .*100.0 .*99\.[0-9]* ± " -- "$bin" validate "$dir/az/rec" --rig "$dir/az/rig.json" -o "$dir/az/val"
  # And through RealSense's bag (tests/io/session_to_bag.cpp): nanosecond stamps keep the index's times.
  to_bag=${3:-}
  if [ -n "$to_bag" ]; then
    for c in cam0 cam1; do "$to_bag" "$dir/az/exp09" $c "$dir/az/$c.bag" > /dev/null; done
    check bag-process-direct 0 "wrote" -- "$bin" process "$dir/az/cam0.bag" "$dir/az/cam1.bag" "${offsets[@]}" --rig "$dir/az/rig.json" -o "$dir/az/out-b"
    cmp -s "$dir/az/out-s/volume.csv" "$dir/az/out-b/volume.csv" && echo "ok   bag-round-trip-equals-session" || { echo "FAIL bag-round-trip-equals-session"; diff "$dir/az/out-s/volume.csv" "$dir/az/out-b/volume.csv" | head -3; fail=1; }
    check bag-import-sim 0 "2 cameras" -- "$bin" import "$dir/az/cam0.bag" "$dir/az/cam1.bag" "${offsets[@]}" -o "$dir/az/imp-b"
    check bag-process-imported 0 "wrote" -- "$bin" process "$dir/az/imp-b" --rig "$dir/az/rig.json" -o "$dir/az/out-bi"
    cmp -s "$dir/az/out-b/volume.csv" "$dir/az/out-bi/volume.csv" && echo "ok   bag-direct-equals-imported" || { echo "FAIL bag-direct-equals-imported"; fail=1; }
    rm -f "$dir/az/cam0.bag" "$dir/az/cam1.bag"
  fi
  check process-offset-on-session 1 "for recordings" -- "$bin" process "$dir/az/exp09" --offset cam0=1 --rig "$dir/az/rig.json" -o "$dir/az/out-x"
fi
check out-exists 1 "pass --force" -- "$bin" simulate --preset paper-table1 --experiments 14 --duration 0.2 --out "$dir/sim"
check unknown-preset 1 "unknown preset" -- "$bin" simulate --preset nope --out "$dir/x"
check bad-flag nonzero "not in range" -- "$bin" simulate --preset paper-table1 --out "$dir/y" --cameras 0
head -c 100 "$dir/sim/exp14/cam1/depth/000002.png" > "$dir/trunc.png" && mv "$dir/trunc.png" "$dir/sim/exp14/cam1/depth/000002.png"
check truncated-png 1 "cam1/depth/000002.png: truncated PNG" -- "$bin" inspect "$dir/sim/exp14" --all-frames
rm -r "$dir/sim/exp14/cam0"
check missing-camera 1 "camera \"cam0\" is listed" -- "$bin" inspect "$dir/sim/exp14"
check not-a-session 1 "no session.json" -- "$bin" inspect "$dir"/nowhere
exit $fail
