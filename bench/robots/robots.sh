#!/usr/bin/env bash
# The same objects planned for three robots: the bundled ARMAR-III (hand-written profile) and the
# real PR2 and YuMi of ../shared/data (profiles drafted by `bigrasp robot init`, unedited). Per robot
# and object: valid grasps per second (wall, 2 threads), thread time and attempts per valid grasp,
# the Algorithm 1 funnel (docs/planner.md), the final status. Prints the tables (stdout or --out FILE);
# docs/bench/robots.md is written by scripts/bench.sh (bench/robots/robots.page.sh).
#
# Usage: bench/robots/robots.sh [--grasps N (50)] [--out FILE] [--keep DIR]
# Needs build/bigrasp (or BIGRASP=path) and sqlite3. Every robot gets its default arms map
# (`reach build`, 32 M samples), built once into the work folder (--keep DIR reuses it).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
grasps=50
out=/dev/stdout
work=""
while [ $# -gt 0 ]; do
  case $1 in
    --grasps) grasps=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --keep) work=$2; shift 2 ;;
    *) echo "robots.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
if [ -z "$work" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"

cat > "$work/library.json" <<JSON
[{"path": "$top/data/objects/vase.obj", "name": "vase (bundled)"},
 {"path": "$shared/objects/vase_aws_collision.dae", "name": "vase_aws_collision"},
 {"path": "$shared/objects/ycb_006_mustard_bottle.obj", "name": "ycb_mustard_bottle"},
 {"path": "$shared/objects/ycb_003_cracker_box.obj", "name": "ycb_cracker_box"}]
JSON

declare -A profile
profile[armar3]=$top/data/robots/armar3/armar3.json
for r in pr2 yumi; do
  profile[$r]=$work/$r.json
  [ -f "$work/$r.json" ] || "$bigrasp" robot init "$shared/robots/$r/$r.urdf" -o "$work/$r.json" > "$work/$r.init.txt"
done

rows=""
funnel=""
for r in armar3 pr2 yumi; do
  p=${profile[$r]}
  map=$work/$r.arms.reach
  [ -f "$map" ] || "$bigrasp" reach build --robot "$p" --chain arms -o "$map" > "$work/$r.reach.txt"
  db=$work/$r.db
  rm -f "$db" "$db-wal" "$db-shm"
  "$bigrasp" plan --robot "$p" --objects "$work/library.json" --grasps "$grasps" --db "$db" --arms-map "$map" \
    --threads 2 --seed 1 --quiet > "$work/$r.plan.txt" || true
  while IFS='|' read -r name status error attempts valid t_plan wall pairs hyp extra; do
    j() { python3 -c "import json,sys; print(json.loads(sys.argv[1]).get(sys.argv[2], 0))" "$extra" "$1"; }
    both=$(j both_hands_contact); closed=$(j closed_hands_collide); fc=$(j force_closure)
    ik=$(j ik_solved); reach=$(j reachable); zero=$(j zero_volume_clusters)
    clusters=$(python3 -c "print(int(float('$fc')) - int(float('$zero')) if '$fc' else 0)")
    rate=$(python3 -c "print('%.1f' % ($valid / $wall) if $wall > 0 and $valid > 0 else '0')")
    ms=$(python3 -c "print('%.1f' % (1e3 * $t_plan / $valid) if $valid > 0 else '-')")
    apg=$(python3 -c "print('%.1f' % ($attempts / $valid) if $valid > 0 else '-')")
    note=$status
    [ "$status" = "exhausted" ] && note="exhausted: ${error}"
    rows+="| $r | $name | $valid | $rate | $ms | $attempts | $apg | $note |"$'\n'
    order=$(j closing_first); body=$(j closed_body_collide)
    [ "$order" = "True" ] && order="closings first" || order="paper's"
    funnel+="| $r | $name | $order | $attempts | $(python3 -c "print(int(float('$reach')))") | $pairs | $(python3 -c "print(int(float('$closed')))") | $(python3 -c "print(int(float('$both')))") | $(python3 -c "print(int(float('$ik')))") | $(python3 -c "print(int(float('$body')))") | $hyp | $(python3 -c "print(int(float('$fc')))") | $clusters |"$'\n'
  done < <(sqlite3 -separator '|' "$db" "SELECT o.name, o.status, replace(o.error, '|', '/'), s.attempts, s.valid_grasps,
             s.planning_time_s, json_extract(s.extra, '$.wall_time_s'), s.bimanual_candidates, s.bimanual_hypotheses, s.extra
             FROM objects o LEFT JOIN run_object_stats s ON s.object_id = o.id ORDER BY o.id")
done

{
  echo "Run: \`plan --objects\` with $grasps grasps per object, 2 threads, seed 1; $("$bigrasp" --version)."
  echo
  echo "| robot | object | grasps | grasps/s | thread ms/grasp | attempts | attempts/grasp | status |"
  echo "|---|---|---|---|---|---|---|---|"
  printf "%s" "$rows"
  echo
  echo "| robot | object | order | attempts | reachable | pairs tried | hands touch | both hands | IK | body hit | collision-free | force closure | clusters |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  printf "%s" "$funnel"
} > "$out"
[ "$out" = /dev/stdout ] || echo "wrote $out" >&2
