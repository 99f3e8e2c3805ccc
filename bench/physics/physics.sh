#!/usr/bin/env bash
# The physics check's benchmark (docs/bench/physics.md): plans grasps of ARMAR-III (bundled), PR2
# and YuMi (../shared/data, `robot init` with no flag) on the bundled vase and box and four shared
# objects, without reachability maps (the check needs the grasps, not where the robot stands), then
# runs `bigrasp validate` on each database: the default protocol at the default density
# (200 kg/m^3) and at DexGraspBench's fixed 0.1 kg, the hands-off-5cm control (0.1 kg), and for
# ARMAR-III the full 2 s push (dexgraspbench-full, 0.1 kg) to compare with the early end at rest.
# Writes OUT/<robot>.db, OUT/<robot>.<setting>.txt (validate's output), OUT/rows.tsv (one row per
# verdict: robot, setting, object, grasp id, kinds, epsilon, holds, strict, slip m, slip rad,
# direction, sim s, reason) and OUT/pieces.md (piece_error's table).
# Usage: physics.sh --out DIR [--grasps N]. Needs BIGRASP (build/bigrasp), BENCH_BIN, SHARED_DATA, sqlite3.
set -euo pipefail
out="" grasps=20
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --grasps) grasps=$2; shift 2 ;;
    *) echo "physics.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { echo "physics.sh: --out DIR is required" >&2; exit 2; }
top=$(cd "$(dirname "$0")/../.." && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
bench_bin=${BENCH_BIN:-$(dirname "$bigrasp")/bench}
shared=${SHARED_DATA:-$top/../shared/data}
mkdir -p "$out"
cat > "$out/library.json" <<JSON
[{"path": "$top/data/objects/vase.obj", "name": "vase (bundled)"},
 {"path": "$top/data/objects/box.obj", "name": "box (bundled)"},
 {"path": "$shared/objects/vase_aws_collision.dae", "name": "vase_aws_collision"},
 {"path": "$shared/objects/ycb_006_mustard_bottle.obj", "name": "ycb_mustard_bottle"},
 {"path": "$shared/objects/ycb_003_cracker_box.obj", "name": "ycb_cracker_box"},
 {"path": "$shared/objects/car_wheel.dae", "name": "car_wheel"}]
JSON
"$bench_bin/piece_error" "$top/data/objects/vase.obj" "$top/data/objects/box.obj" "$top/data/objects/bowl.obj" \
  "$shared/objects/vase_aws_collision.dae" "$shared/objects/ycb_006_mustard_bottle.obj" \
  "$shared/objects/ycb_003_cracker_box.obj" "$shared/objects/car_wheel.dae" "$shared/objects/saucepan.dae" \
  2> "$out/pieces.err" | sed "s|$shared/objects/||; s|$top/data/objects/||" > "$out/pieces.md"
declare -A profile
profile[armar3]=$top/data/robots/armar3/armar3.json
for r in pr2 yumi; do
  "$bigrasp" robot init "$shared/robots/$r/$r.urdf" -o "$out/$r.json" > "$out/$r.init.txt" 2>&1
  profile[$r]=$out/$r.json
done
printf 'robot\tsetting\tobject\tgrasp\tleft_kind\tright_kind\tepsilon\tholds\tstrict\tslip_m\tslip_rad\tdirection\tsim_s\treason\n' > "$out/rows.tsv"
for r in armar3 pr2 yumi; do
  db=$out/$r.db
  rm -f "$db" "$db-wal" "$db-shm"
  "$bigrasp" plan --robot "${profile[$r]}" --objects "$out/library.json" --grasps "$grasps" --db "$db" --threads 2 \
    --seed 1 --no-reach --quiet > "$out/$r.plan.txt" 2>&1
  settings=("density200:dexgraspbench:" "mass0.1:dexgraspbench:--mass 0.1" "mass0.1:hands-off-5cm:--mass 0.1")
  [ "$r" = armar3 ] && settings+=("mass0.1:dexgraspbench-full:--mass 0.1")
  for s in "${settings[@]}"; do
    IFS=: read -r setting protocol extra <<< "$s"
    # One database per setting (verdicts are keyed by grasp and protocol, not by mass).
    cp "$db" "$out/$r.$setting.db"
    # shellcheck disable=SC2086
    /usr/bin/time -f "wall %e s" "$bigrasp" validate "$out/$r.$setting.db" --robot "${profile[$r]}" --threads 2 \
      --protocol "$protocol" $extra > "$out/$r.$setting.$protocol.txt" 2>&1
    sqlite3 -separator $'\t' "$out/$r.$setting.db" \
      "SELECT '$r', '$setting', o.name, g.id, g.left_kind, g.right_kind, g.epsilon, p.holds, p.holds_strict, p.slip_m,
              p.slip_rad, p.worst_direction, p.sim_s, p.reason
       FROM physics p JOIN grasps g ON g.id = p.grasp_id JOIN objects o ON o.id = g.object_id
       WHERE p.protocol = '$protocol' ORDER BY g.id" | sed "s/\t/\t/" | awk -v p="$protocol" -F'\t' -v OFS='\t' '{ $2 = $2 "/" p; print }' >> "$out/rows.tsv"
  done
done
