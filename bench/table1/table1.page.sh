#!/usr/bin/env bash
# title: Table I, reproduced
# Page generator for docs/bench/table1.md (protocol: scripts/bench.sh). Body: bench_table1's tables;
# it also writes PAGE_DIR/table1.png. The paper row each object is compared with is given explicitly.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
map=$(bench_arms_map data/robots/armar3/armar3.json armar3)
bench_run "$BENCH_BIN/bench_table1" --grasps "$(bench_quick 10 100)" --paper-grasps "$(bench_quick 2 10)" \
  --arms-map "$map" --out "$PAGE_DIR" \
  --case "vase (bundled)|$SOURCE_DIR/data/objects/vase.obj|1|vase" \
  --case "bicycle (bundled)|$SOURCE_DIR/data/objects/bicycle.obj|1|bicycle" \
  --case "vase_aws_collision.dae x2|$SHARED_DATA/objects/vase_aws_collision.dae|2|vase" \
  --case "bicycle_pybullet.stl x0.62|$SHARED_DATA/objects/bicycle_pybullet.stl|0.62|bicycle"
