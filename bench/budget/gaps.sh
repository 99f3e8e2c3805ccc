#!/usr/bin/env bash
# The measurement behind plan's default budget (--patience, docs/planner.md "Budget"): how many
# attempts in a row find no grasp on real objects. Plans --grasps N per object with no patience
# limit (--patience 0, hard cap --max-attempts), then reads the attempt index of every stored
# grasp (db export csv) and reports per object: attempts, grasps, the attempt success rate p, the
# longest run of attempts without a grasp (max gap) and the chance that a patience of P would stop
# an object of that rate before N grasps, N (1 - p)^P.
#
# Usage: bench/budget/gaps.sh [--robot PROFILE] [--arms-map FILE] [--grasps N] [--patience P] [--out FILE]
# Default: the bundled ARMAR-III, the bundled objects and the objects of ../shared/data, 300 grasps,
# P = 100, the table to stdout (docs/bench/budget.md: bench/budget/budget.page.sh via scripts/bench.sh).
# Needs build/bigrasp (or BIGRASP=path/to/bigrasp).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" 2>/dev/null && pwd || true)
bigrasp=${BIGRASP:-$top/build/bigrasp}
robot=$top/data/robots/armar3/armar3.json
arms_map=""
grasps=300
patience=100
out=/dev/stdout
while [ $# -gt 0 ]; do
  case $1 in
    --robot) robot=$2; shift 2 ;;
    --arms-map) arms_map=$2; shift 2 ;;
    --grasps) grasps=$2; shift 2 ;;
    --patience) patience=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "gaps.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

{
  echo "["
  first=1
  for f in "$top"/data/objects/*.obj; do
    [ $first -eq 1 ] || echo ","
    first=0
    printf '{"path": "%s", "name": "%s"}' "$f" "$(basename "$f" .obj)"
  done
  if [ -n "$shared" ]; then
    for entry in "vase_aws_collision.dae vase_aws_x2 2.0" "bicycle_pybullet.stl bicycle_pybullet_x0.62 0.62" \
                 "cardboard_box.dae cardboard_box 1.0" "grey_tote.dae grey_tote 1.0" "saucepan.dae saucepan 1.0" \
                 "car_wheel.dae car_wheel 1.0" "ycb_003_cracker_box.obj ycb_cracker_box 1.0" \
                 "ycb_006_mustard_bottle.obj ycb_mustard_bottle 1.0"; do
      set -- $entry
      printf ',\n{"path": "%s", "name": "%s", "scale": %s}' "$shared/objects/$1" "$2" "$3"
    done
  fi
  echo "]"
} > "$work/library.json"

map_args=()
if [ -n "$arms_map" ]; then map_args=(--arms-map "$arms_map"); fi
start=$(date +%s)
"$bigrasp" plan --robot "$robot" --objects "$work/library.json" --grasps "$grasps" --db "$work/gaps.db" \
  --threads 2 --seed 1 --patience 0 --max-attempts $((grasps * 20)) --quiet "${map_args[@]}" > "$work/plan.out"
seconds=$(( $(date +%s) - start ))
"$bigrasp" db export "$work/gaps.db" --format csv -o "$work/grasps.csv" >&2
"$bigrasp" db info "$work/gaps.db" > "$work/info.txt"

# Per object: attempts made (the stats line of db info), grasps and gaps from the attempt column.
table=$(awk -F, -v P="$patience" -v N="$grasps" '
  FNR == NR {  # db info: "object ID: NAME [status] ..." and "stats run R object ID: G valid of A attempts; ..."
    if ($0 ~ /^object [0-9]+: /) { split($0, w, " "); id = w[2]; sub(":", "", id); name[id] = w[3]; status[id] = w[4] }
    if ($0 ~ /^stats run /) { split($0, w, " "); id = w[5]; sub(":", "", id); attempts[id] = w[9] }
    next
  }
  FNR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    id = $col["object_id"]; a = $col["attempt"] + 0
    gap = a - (id in last ? last[id] : -1) - 1
    if (gap > maxgap[id]) maxgap[id] = gap
    last[id] = a; n[id]++
  }
  END {
    for (id in name) {
      g = n[id] + 0; A = attempts[id] + 0
      if (g == 0) { printf "| %s | %s | %d | 0 | - | - | - |\n", name[id], status[id], A; continue }
      tail = A - 1 - last[id]  # attempts after the last grasp (a cap can end the run there)
      if (tail > maxgap[id]) maxgap[id] = tail
      p = g / A
      risk = N * exp(P * log(1 - p + 1e-300))
      if (p >= 1) risk = 0
      printf "| %s | %s | %d | %d | %.3f | %d | %.1e |\n", name[id], status[id], A, g, p, maxgap[id], risk
    }
  }' "$work/info.txt" "$work/grasps.csv" | sort)

{
  echo "Run: robot \`${robot#$top/}\`, $grasps grasps per object, \`--patience 0\`, hard cap $((grasps * 20)) attempts,"
  echo "2 threads, seed 1, arms map: ${arms_map:+\`$(basename "$arms_map")\`}${arms_map:-built by plan (default)}; $("$bigrasp" --version); planning took $seconds s."
  echo
  echo "| object | status | attempts | grasps | p | max gap | risk at patience $patience |"
  echo "|---|---|---|---|---|---|---|"
  echo "$table"
} > "$out"
[ "$out" = /dev/stdout ] || echo "wrote $out" >&2
