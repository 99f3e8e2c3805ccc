#!/usr/bin/env bash
# title: Python module: loading grasps into numpy arrays (issue 29)
# Page generator for docs/bench/python.md (protocol: scripts/bench.sh). Plans real grasps of the
# bundled vase, replicates them in SQL into a database of 200 objects x 5000 grasps (1 M), and times
# bigrasp.Database.grasps (bench/python/load_arrays.py) on it.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
db=$WORK_DIR/base.db
big=$WORK_DIR/million.db
objects=$(bench_quick 4 200)
bench_run "$BIGRASP" plan --robot data/robots/armar3/armar3.json --object data/objects/vase.obj --grasps 500 \
  --no-reach --threads 2 --seed 1 --db "$db" --quiet >&2
bench_run bench/python/replicate.sh "$db" "$big" "$objects" 10 >&2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
bench_run env PYTHONPATH="$BUILD_DIR/python" "$py" bench/python/load_arrays.py "$big" "$WORK_DIR/load.json" >&2
"$py" - "$WORK_DIR/load.json" "$big" <<'PY'
import json, os, sys
r = json.load(open(sys.argv[1]))
print("## The database")
print()
print(f"{r['grasps']:,} grasps of {r['objects']} objects ({r['per_object']:,} each), {r['contacts']:,} contacts, "
      f"{r['joints']} joints per grasp; file {os.path.getsize(sys.argv[2]) / 2**20:,.0f} MiB.")
print()
print("## Load times")
print()
print("Wall time of `Database.grasps(...)` (median of the repeats; the whole call: SQLite read, decoding, numpy")
print("arrays), its rate, and the process's peak RSS after it.")
print()
print("| call | grasps | contacts | repeats | median s | min s | grasps / s | peak RSS MiB |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for c in r["calls"]:
    print(f"| `{c['call']}` | {c['grasps']:,} | {c['contacts']:,} | {c['repeats']} | {c['median_s']:.3f} | "
          f"{c['min_s']:.3f} | {c['grasps'] / c['median_s']:,.0f} | {c['rss_mib']:,.0f} |")
print()
one = next(c for c in r["calls"] if c["call"].startswith("db.grasps(object="))
every = next(c for c in r["calls"] if c["call"] == "db.grasps()")
print(f"Targets (issue 29): one object of {one['grasps']:,} grasps under 1 s: **{one['median_s']:.3f} s**; "
      f"{every['grasps']:,} grasps under 30 s: **{every['median_s']:.1f} s**.")
print()
print("## Against reading the rows in Python")
print()
print(f"The same object's rows through Python's own `sqlite3` module (no decoding of the joints and contacts")
print(f"blobs, only fetching the rows): {r['sqlite3_fetch_s']:.3f} s; decoding the joints blob of each row with")
print(f"`numpy.frombuffer` as well: {r['sqlite3_decode_s']:.3f} s.")
PY
