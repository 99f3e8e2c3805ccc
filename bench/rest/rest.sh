#!/usr/bin/env bash
# plan --rest benchmark (docs/bench/rest.md): objects of ../shared/data/objects upright on a table
# 0.7 m in front of the bundled ARMAR-III; 20 grasps each planned without and with --rest (the
# upright stable pose, table heights 0.6:0.9 and the exact table height); the share of stored grasps
# `query --free-xy` (platform free on the floor) finds reachable at table heights 0.6 / 0.75 / 0.9 m.
# Usage: bench/rest/rest.sh [BUILD_DIR] (default build); prints the markdown table.
# Env: BIGRASP (default BUILD_DIR/bigrasp); ARMS_MAP = an arms map to use (default: the first plan
# builds the default one and saves it, the others reuse it). Page: bench/rest/rest.page.sh.
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
bigrasp=${BIGRASP:-$build/bigrasp}
robot=$top/data/robots/armar3/armar3.json
shared=$(cd "$top/../shared/data/objects" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
grasps=20
heights="0.6 0.75 0.9"

"$bigrasp" reach build --robot "$robot" --chain base -o "$work/base.reach" --threads 2 > /dev/null 2>&1
arms_map=${ARMS_MAP:-}
if [ -n "$arms_map" ]; then arms=(--arms-map "$arms_map"); else arms=(--save-arms-map "$work/arms.reach"); fi

# share DB NAME Z_OFFSET H: "reachable/considered" for the object upright with its bottom on a table at H.
share() {
  local z
  z=$(awk -v h="$4" -v o="$3" 'BEGIN { printf "%.4f", h - o }')
  "$bigrasp" query "$1" --object "$2" --object-pose "0.7 0 $z 0 0 0" --base-map "$work/base.reach" \
    --robot "$robot" --free-xy --top 0 2> "$work/q.err" |
    awk '/^object /{ for (i = 1; i <= NF; ++i) { if ($(i+1) ~ /^grasps,/) n = $i; if ($(i+1) ~ /^reachable/) r = $i }
                     printf "%d/%d (%.0f %%)", r, n, n ? 100 * r / n : 0 }'
}

echo "| object | upright pose (prob.) | plan | grasps | time (s) | h = 0.6 | h = 0.75 | h = 0.9 |"
echo "|---|---|---|---|---|---|---|---|"
for entry in "ycb_006_mustard_bottle.obj mustard_bottle" "ycb_003_cracker_box.obj cracker_box" \
             "cardboard_box.dae cardboard_box" "car_wheel.dae car_wheel" "saucepan.dae saucepan"; do
  set -- $entry
  mesh=$shared/$1 name=$2
  # The upright stable pose: support normal (0, 0, -1) in O (the mesh stands as modelled).
  up=$("$bigrasp" object poses "$mesh" --top 100 | awk '$1 ~ /^[0-9]+$/ { n = $6; gsub(/[()]/, "", n); if (n + 0 < -0.99) { print $1 " " $2; exit } }')
  set -- $up
  pose=$1 prob=$2
  zmin=$("$bigrasp" object info "$mesh" | awk '/^bounds/ { gsub(/[(),]/, " "); print $7 }')
  for mode in free rest rest75; do
    db=$work/$name.$mode.db
    case $mode in
      free) extra=() ;;
      rest) extra=(--rest-pose "$pose" --base-map "$work/base.reach") ;;
      rest75) extra=(--rest-pose "$pose" --base-map "$work/base.reach" --rest-height 0.75:0.75) ;;
    esac
    start=$(date +%s.%N)
    "$bigrasp" plan --robot "$robot" --object "$mesh" --name "$name" --grasps $grasps --db "$db" --threads 2 \
      --seed 1 --quiet "${arms[@]}" "${extra[@]}" > "$work/plan.out" 2>&1 || true
    secs=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }')
    [ -n "$arms_map" ] || arms=(--arms-map "$work/arms.reach")
    n=$(awk '/^planned/ { print $2 }' "$work/plan.out")
    label=$mode
    [ "$mode" = free ] && label="without --rest"
    [ "$mode" = rest ] && label="--rest-pose $pose (0.6:0.9)"
    [ "$mode" = rest75 ] && label="--rest-pose $pose --rest-height 0.75:0.75"
    row="| $name | $pose ($prob %) | $label | ${n:-0} | $secs |"
    for h in $heights; do row="$row $(share "$db" "$name" "$zmin" "$h") |"; done
    echo "$row"
  done
done
