#!/usr/bin/env bash
# README command (1): install what is missing, build (Release), and run the main job on the bundled
# robot (ARMAR-III-like) and the bundled vase: reachability maps, grasp candidates, 100 bimanual
# grasps into a grasp database, pictures; then the Python module's worked example (docs/python.md)
# on that database. Outputs go to out/ (OUT=dir to change).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
# The CLI, and the Python module (build/python/bigrasp) when pybind11 is installed (setup.sh installs it).
if grep -q '^BIGRASP_PYTHON:BOOL=ON' build/CMakeCache.txt; then
  cmake --build build -j"$(nproc)" --target bigrasp bigrasp_python
else
  cmake --build build -j"$(nproc)" --target bigrasp
fi
OUT=${OUT:-out}
mkdir -p "$OUT"
ROBOT=data/robots/armar3/armar3.json
OBJECT=data/objects/vase.obj
B=build/bigrasp

$B robot info "$ROBOT"
[ -f "$OUT/armar3_arms.reach" ] || $B reach build --robot "$ROBOT" --chain arms -o "$OUT/armar3_arms.reach"
[ -f "$OUT/armar3_base.reach" ] || $B reach build --robot "$ROBOT" --chain base -o "$OUT/armar3_base.reach"
$B reach slice "$OUT/armar3_arms.reach" --png "$OUT/armar3_arms_slice.png"
$B object candidates "$OBJECT" --png "$OUT/vase_candidates.png"
$B plan --robot "$ROBOT" --object "$OBJECT" --grasps 100 --db "$OUT/armar3_vase.db" \
  --arms-map "$OUT/armar3_arms.reach" --seed 1 --png "$OUT/armar3_vase_grasps.png"
$B db info "$OUT/armar3_vase.db"
$B db verify "$OUT/armar3_vase.db"
$B db recheck "$OUT/armar3_vase.db" --robot "$ROBOT"
if $B query --help >/dev/null 2>&1; then
  $B query "$OUT/armar3_vase.db" --robot "$ROBOT" --object vase --object-pose "0 0.55 0.9 0 0 0" \
    --base-map "$OUT/armar3_base.reach" --top 5 --solve
fi
# The formats other tools read (docs/exports.md): ACRONYM HDF5, BimanGrasp .npz, MoveIt YAML, a GLB.
for fmt in acronym bimangrasp moveit; do
  $B db export "$OUT/armar3_vase.db" --format "$fmt" --robot "$ROBOT" --out "$OUT/exports/$fmt"
done
$B render --db "$OUT/armar3_vase.db" --robot "$ROBOT" --gltf "$OUT/exports/vase.glb" --gltf-grasps 20
# The same database from Python: PYTHONPATH=build/python python3 (docs/python.md).
if [ -d build/python/bigrasp ]; then
  PY=$(sed -n 's/^Python_EXECUTABLE:FILEPATH=//p' build/CMakeCache.txt)
  PYTHONPATH=build/python "${PY:-python3}" docs/examples/python_worked_example.py --db "$OUT/armar3_vase.db" \
    --robot "$ROBOT" --base-map "$OUT/armar3_base.reach" --png "$OUT/epsilon_per_object.png"
fi
echo "main job done: database $OUT/armar3_vase.db, pictures $OUT/*.png"
