#!/usr/bin/env bash
# title: Library yield: palm candidates vs the paper's medial candidates (issue 13, item 4); scans as they come (issue 27)
# Page generator for docs/bench/yield.md (protocol: scripts/bench.sh). Runs bench/yield/yield.sh into
# WORK_DIR and prints the library's meshes (native sizes and scales), the load the script recorded
# and its tables (OUT/results.txt); then bench/yield/scans.sh (the YCB scans and their inward-wound
# and punched copies, with and without the mesh repair) and its tables (OUT/scans/scans.txt).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
out=$WORK_DIR/yield
mkdir -p "$out"
cp "$(bench_arms_map data/robots/armar3/armar3.json armar3)" "$out/arms.reach"
if [ "${QUICK:-0}" = 1 ]; then
  bench_run bench/yield/yield.sh --out "$out" --limit 8 --max-wait 0 >&2
else
  bench_run bench/yield/yield.sh --out "$out" >&2
fi
bench_run bench/yield/scans.sh --out "$out/scans" --arms-map "$out/arms.reach" >&2
echo "## Library"
echo
echo "| mesh | native size (m) | triangles | scales (for 10, 14, 18, 22, 26, 30, 36, 42, 50, 60 cm) |"
echo "|---|---|---|---|"
python3 - "$out" "$SOURCE_DIR" "$SHARED_DATA" <<'PY'
import json, sys
out, src, shared = sys.argv[1:4]
lib = json.load(open(out + "/library.json"))
for line in open(out + "/native.txt"):
    path, a, b, c, tri = line.split()
    scales = [o["scale"] for o in lib if o["path"] == path]
    shown = path.replace(shared, "../shared/data").replace(src + "/", "")
    print("| `%s` | %.4f x %.4f x %.4f | %s | %s |" % (shown, float(a), float(b), float(c), tri,
                                                     ", ".join("%g" % s for s in scales)))
print()
print("%d objects in the library (`OUT/library.json`)." % len(lib))
PY
echo
echo "Load (1/5/15-minute averages) as the script recorded it:"
echo
grep -E '^(waited |== |time |load at )' "$out/yield.log" | sed 's/: \/.*bigrasp plan .*--no-palm.*/: plan --no-palm/; s/: \/.*bigrasp plan .*/: plan/; s/: \/.*bigrasp db recheck.*/: db recheck/; s/^/- /'
echo
echo "## Results"
echo
cat "$out/results.txt"
echo
echo "## Scans as they come: inward-wound and punched copies (issue 27)"
echo
echo "The meshes (\`bigrasp object info\` of each, the \`repair:\` lines say what the load-time repair did):"
echo
echo '```'
cat "$out/scans/info.txt"
echo '```'
echo
cat "$out/scans/scans.txt"
