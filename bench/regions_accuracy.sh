#!/bin/bash
# Regional breathing end to end (issue 17, docs/regions.md): simulated sessions
# with known regional motion, processed from their frames (true rig, hand ROI),
# against the same analysis of the simulator's true regional curves
# (truth/volume.csv's thorax_ml … right_ml columns, `breathcam analyse`).
#
#   bench/regions_accuracy.sh [BUILD_DIR] [OUT_DIR]     (DURATION=30 SEEDS="1 2" ROI=hand)
#
# ROI=auto: no ROI given, so `process` finds it (volume/auto_roi.h), as a
# user who passes no --roi; CASES="name …" runs only those cases.
#
# Prints, per case and seed: the thorax and left shares of Vt (%) and the
# thoraco-abdominal phase (°), measured and true, and the breaths labelled
# paradoxical / synchronous.
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/regions-bench}
bin=$build/src/app/breathcam
duration=${DURATION:-30}
seeds=${SEEDS:-1 2}
roi_flag=--roi
[ "${ROI:-hand}" = auto ] && roi_flag=
mkdir -p "$out"

# name | simulate flags | session folder
cases=(
  "spont-infant-30|--preset spontaneous --right-chest-share 0.7|spont01"
  "spont-infant-7|--preset spontaneous --right-chest-share 0.7 --fps 7|spont01"
  "para-infant-30|--preset paradoxical|para01"
  "para-infant-7|--preset paradoxical --fps 7|para01"
  "async-infant-30|--preset paradoxical|async01"
  "async-infant-7|--preset paradoxical --fps 7|async01"
  "adult-vent-30|--preset adult-ventilated --abdomen-lag 0.3 --right-chest-share 0.7|adult01"
  "adult-para-30|--preset adult-ventilated --abdomen-share 1.8|adult01"
)

field() {  # field REPORT KEY: regions.KEY, or the count of breaths labelled KEY
  python3 - "$1" "$2" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
k = sys.argv[2]
if k.startswith("label:"):
    lab = k[6:]
    n = sum(1 for b in r["breaths"] if b.get("phase_relation") == lab)
    print(f"{n}/{len(r['breaths'])}")
else:
    v = r.get("regions", {}).get(k)
    print("n/a" if v is None else f"{v:.1f}")
EOF
}

printf "%-16s %4s | %-13s | %-13s | %-13s | %-9s %-9s\n" case seed "thorax % m/t" "left % m/t" \
  "TAA ° m/t" parad sync
for c in "${cases[@]}"; do
  IFS='|' read -r name flags folder <<<"$c"
  if [ -n "${CASES:-}" ] && [[ " $CASES " != *" $name "* ]]; then continue; fi
  for seed in $seeds; do
    d=$out/$name-$seed
    if [ ! -d "$d/$folder" ]; then
      # shellcheck disable=SC2086
      "$bin" simulate $flags --duration "$duration" --seed "$seed" $roi_flag --force --out "$d" \
        >/dev/null 2>&1
    fi
    s=$d/$folder
    "$bin" process "$s" --rig "$s/truth/rig.json" -o "$d/measured" >/dev/null 2>&1
    "$bin" analyse "$s/truth/volume.csv" -o "$d/true" >/dev/null 2>&1
    m=$d/measured/report.json t=$d/true/report.json
    printf "%-16s %4s | %5s / %5s | %5s / %5s | %5s / %5s | %-9s %-9s\n" "$name" "$seed" \
      "$(field "$m" thorax_share_pct)" "$(field "$t" thorax_share_pct)" \
      "$(field "$m" left_share_pct)" "$(field "$t" left_share_pct)" \
      "$(field "$m" taa_deg)" "$(field "$t" taa_deg)" \
      "$(field "$m" label:paradoxical)" "$(field "$m" label:synchronous)"
  done
done
