#!/usr/bin/env bash
# The same objects planned for nine robots: the bundled ARMAR-III (hand-written profile), the real
# PR2, YuMi and TALOS of ../shared/data and the generated robot zoo (tests/data/robot_zoo.h), every
# profile but ARMAR-III's drafted by `bigrasp robot init` with no flag beyond URDF, SRDF and package
# path and used unedited. Per robot: the `robot init` command line and wall time, the `robot check`
# verdict and wall time; per robot and object: valid grasps per second (wall, 2 threads), thread
# time and attempts per valid grasp, the Algorithm 1 funnel (docs/planner.md), the final status; per
# robot: objects done, grasps stored and how many pass `db recheck`. Prints the tables (stdout or
# --out FILE); docs/bench/robots.md is written by scripts/bench.sh (bench/robots/robots.page.sh).
#
# Usage: bench/robots/robots.sh [--grasps N (50)] [--out FILE] [--keep DIR] [--map-samples N]
# Needs build/bigrasp and build/bigrasp_write_zoo (or BIGRASP / WRITE_ZOO=path), sqlite3, python3.
# Every robot gets its default arms reachability map (`reach build`, 32 M samples; --map-samples N
# for fewer), built once into the work folder (--keep DIR reuses it).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
write_zoo=${WRITE_ZOO:-$(dirname "$bigrasp")/bigrasp_write_zoo}
grasps=50
out=/dev/stdout
work=""
map_samples=""
while [ $# -gt 0 ]; do
  case $1 in
    --grasps) grasps=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --keep) work=$2; shift 2 ;;
    --map-samples) map_samples=$2; shift 2 ;;
    *) echo "robots.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
if [ -z "$work" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
work=$(cd "$work" && pwd)

cat > "$work/library.json" <<JSON
[{"path": "$top/data/objects/vase.obj", "name": "vase (bundled)"},
 {"path": "$shared/objects/vase_aws_collision.dae", "name": "vase_aws_collision"},
 {"path": "$shared/objects/ycb_006_mustard_bottle.obj", "name": "ycb_mustard_bottle"},
 {"path": "$shared/objects/ycb_003_cracker_box.obj", "name": "ycb_cracker_box"},
 {"path": "$shared/objects/car_wheel.dae", "name": "car_wheel"}]
JSON

"$write_zoo" "$work/zoo" > /dev/null
talos=$shared/robots/packages/example-robot-data/robots/talos_data
robots=(armar3 pr2 yumi talos zoo_humanoid_srdf zoo_humanoid_rigid zoo_sliding_jaw zoo_geometryless_links zoo_underactuated)
declare -A init_args init_cwd
init_args[pr2]="$shared/robots/pr2/pr2.urdf"
init_args[yumi]="$shared/robots/yumi/yumi.urdf"
# TALOS as a user runs it from ../shared/data/robots: its SRDF, the package path relative to the cwd.
init_args[talos]="$talos/robots/talos_full_v2.urdf --srdf $talos/srdf/talos.srdf --package-path packages"
init_cwd[talos]=$shared/robots
for z in zoo_humanoid_rigid zoo_sliding_jaw zoo_geometryless_links zoo_underactuated; do
  init_args[$z]="$work/zoo/$z.urdf"
done
init_args[zoo_humanoid_srdf]="$work/zoo/zoo_humanoid_srdf.urdf --srdf $work/zoo/zoo_humanoid_srdf.srdf"

secs() { python3 -c "import sys; print('%.1f' % (float(sys.argv[2]) - float(sys.argv[1])))" "$1" "$2"; }
shown() {  # a command line with the work and data folders abbreviated
  local s=$*
  s=${s//$work\/zoo/ZOO}
  s=${s//$shared/SHARED}
  printf '%s' "$s"
}

declare -A profile
profile[armar3]=$top/data/robots/armar3/armar3.json
setup_rows=""
for r in "${robots[@]}"; do
  [ "$r" = armar3 ] && continue
  profile[$r]=$work/$r.json
  # shellcheck disable=SC2086
  t0=$(date +%s.%N)
  (cd "${init_cwd[$r]:-$work}" && "$bigrasp" robot init ${init_args[$r]} -o "$work/$r.json") > "$work/$r.init.txt" 2>&1 ||
    { echo "robots.sh: robot init failed for $r:" >&2; cat "$work/$r.init.txt" >&2; exit 1; }
  t1=$(date +%s.%N)
  verdict=$("$bigrasp" robot check "$work/$r.json" --samples 2000 2>/dev/null | tail -n 1 | sed 's/^robot check: //') || true
  t2=$(date +%s.%N)
  setup_rows+="| $r | \`robot init $(shown "${init_args[$r]}")\`$([ -n "${init_cwd[$r]:-}" ] && echo " (in $(shown "${init_cwd[$r]}"))") | $(secs "$t0" "$t1") | $verdict | $(secs "$t1" "$t2") |"$'\n'
done

rows=""
funnel=""
yield_rows=""
for r in "${robots[@]}"; do
  p=${profile[$r]}
  map=$work/$r.arms.reach
  if [ ! -f "$map" ]; then
    "$bigrasp" reach build --robot "$p" --chain arms ${map_samples:+--samples "$map_samples"} -o "$map" > "$work/$r.reach.txt"
  fi
  db=$work/$r.db
  rm -f "$db" "$db-wal" "$db-shm"
  "$bigrasp" plan --robot "$p" --objects "$work/library.json" --grasps "$grasps" --db "$db" --arms-map "$map" \
    --threads 2 --seed 1 --quiet > "$work/$r.plan.txt" || true
  done_objects=0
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
    [ "$status" = "done" ] && done_objects=$((done_objects + 1))
    rows+="| $r | $name | $valid | $rate | $ms | $attempts | $apg | $note |"$'\n'
    order=$(j closing_first); body=$(j closed_body_collide)
    [ "$order" = "True" ] && order="closings first" || order="paper's"
    funnel+="| $r | $name | $order | $attempts | $(python3 -c "print(int(float('$reach')))") | $pairs | $(python3 -c "print(int(float('$closed')))") | $(python3 -c "print(int(float('$both')))") | $(python3 -c "print(int(float('$ik')))") | $(python3 -c "print(int(float('$body')))") | $hyp | $(python3 -c "print(int(float('$fc')))") | $clusters |"$'\n'
  done < <(sqlite3 -separator '|' "$db" "SELECT o.name, o.status, replace(o.error, '|', '/'), s.attempts, s.valid_grasps,
             s.planning_time_s, json_extract(s.extra, '$.wall_time_s'), s.bimanual_candidates, s.bimanual_hypotheses, s.extra
             FROM objects o LEFT JOIN run_object_stats s ON s.object_id = o.id ORDER BY o.id")
  stored=$(sqlite3 "$db" "SELECT count(*) FROM grasps")
  passed=$("$bigrasp" db recheck "$db" --robot "$p" 2>/dev/null | tail -n 1 | sed -n 's/.*: \([0-9]*\) of [0-9]* grasps pass the re-check.*/\1/p') || true
  yield_rows+="| $r | $done_objects of 5 | $stored | ${passed:-?} of $stored |"$'\n'
done

{
  echo "Run: \`plan --objects\` with $grasps grasps per object, 2 threads, seed 1; $("$bigrasp" --version)."
  echo
  echo "| robot | setup command (no other flag) | robot init s | robot check (2000 samples) | robot check s |"
  echo "|---|---|---|---|---|"
  echo "| armar3 | hand-written \`data/robots/armar3/armar3.json\` | - | $("$bigrasp" robot check "${profile[armar3]}" --samples 2000 2>/dev/null | tail -n 1 | sed 's/^robot check: //') | - |"
  printf "%s" "$setup_rows"
  echo
  echo "| robot | objects done | grasps stored | pass \`db recheck\` |"
  echo "|---|---|---|---|"
  printf "%s" "$yield_rows"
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
