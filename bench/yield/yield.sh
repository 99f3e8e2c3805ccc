#!/usr/bin/env bash
# Issue 13, item 4: library yield. One library of real scans and shared meshes at several scales
# (10-60 cm largest side) planned twice at --grasps N (default budget): with palm candidates (the
# default) and with --no-palm (the paper's medial candidates only); both databases re-checked with
# `db recheck`. Reports the share of objects with >= N verified grasps (stored grasps that pass the
# re-check) with and without palm candidates, per object status / grasps / verified / reason
# (objects.error), a breakdown by size class, the wall time of each run and the machine.
# Page: docs/bench/yield.md (written from this script's output).
#
# Usage: bench/yield/yield.sh [--out DIR (/tmp/yield)] [--grasps N (10)] [--threads T (2)]
#          [--max-wait S (120): wait up to S s for 1-min load < 1.0, then run anyway (load recorded)]
#          [--configs "palm nopalm": run only these again, keep the rest] [--limit N: smoke test]
#          [--table-only: print the table again from an existing OUT]
# Tip: BIGRASP=/tmp/yield/bigrasp (a private copy of build/bigrasp), so that a rebuild of build/
# during the run cannot change the binary between the two runs.
# Meshes are read in place from ../shared/data/objects and data/objects (never copied); the
# manifest is OUT/library.json. Writes OUT/arms.reach (built once, reused when present),
# OUT/{palm,nopalm}.db, OUT/*.out (plan and recheck output), OUT/yield.log (raw log),
# OUT/results.txt (the tables).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
robot=$top/data/robots/armar3/armar3.json
out=/tmp/yield
grasps=10
threads=2
max_wait=120
seed=7
table_only=no
limit=0
configs="palm nopalm"
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --grasps) grasps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --max-wait) max_wait=$2; shift 2 ;;
    --configs) configs=$2; shift 2 ;;
    --limit) limit=$2; shift 2 ;;
    --table-only) table_only=yes; shift ;;
    *) echo "yield.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
log=$out/yield.log
say() { echo "$*" | tee -a "$log"; }
want() { case " $configs " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
if [ "$table_only" = no ]; then
[ "$configs" = "palm nopalm" ] && : > "$log"  # a partial rerun appends to the log

# --- machine -------------------------------------------------------------------------------------
say "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
say "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/ {print $2}') GB RAM"
say "bigrasp: $bigrasp (sha256 $(sha256sum "$bigrasp" | cut -c1-16); repo git $(git -C "$top" log -1 --format='%h %s' | cut -c1-80))"
say "load at start: $(load)"

# --- library -------------------------------------------------------------------------------------
# Each mesh's native size from `bigrasp object info` (also checks that it loads), then every mesh at
# the scales that make its largest side 10, 14, 18, 22, 26, 30, 36, 42, 50 and 60 cm.
meshes=("$shared/objects/ycb_006_mustard_bottle.obj" "$shared/objects/ycb_003_cracker_box.obj"
        "$shared/objects/car_wheel.dae" "$shared/objects/cardboard_box.dae" "$shared/objects/grey_tote.dae"
        "$shared/objects/saucepan.dae" "$shared/objects/vase_aws.dae" "$shared/objects/bicycle_pybullet.stl"
        "$top/data/objects/vase.obj" "$top/data/objects/bowl.obj" "$top/data/objects/box.obj")
: > "$out/native.txt"
for m in "${meshes[@]}"; do
  "$bigrasp" object info "$m" > "$out/info.tmp" 2>&1 || { echo "yield.sh: $m does not load:" >&2; cat "$out/info.tmp" >&2; exit 1; }
  sz=$(sed -n 's/^bounds (m):.* size \([0-9.]*\) x \([0-9.]*\) x \([0-9.]*\)$/\1 \2 \3/p' "$out/info.tmp")
  tri=$(sed -n 's/^triangles: *\([0-9]*\).*/\1/p' "$out/info.tmp")
  echo "$m $sz $tri" >> "$out/native.txt"
  say "mesh $m: size $sz m, $tri triangles"
done
rm -f "$out/info.tmp"
python3 - "$out" "$limit" <<'PY'
import json, os, sys
out, limit = sys.argv[1], int(sys.argv[2])
targets = [0.10, 0.14, 0.18, 0.22, 0.26, 0.30, 0.36, 0.42, 0.50, 0.60]  # largest side (m)
lib = []
for line in open(out + "/native.txt"):
    path, a, b, c, tri = line.split()
    base = os.path.splitext(os.path.basename(path))[0]
    big = max(float(a), float(b), float(c))
    for t in targets:
        s = float("%.4g" % (t / big))
        lib.append({"path": path, "name": "%s_%dcm" % (base, round(100 * t)), "scale": s})
if limit > 0: lib = lib[::max(len(lib) // limit, 1)][:limit]
json.dump(lib, open(out + "/library.json", "w"), indent=1)
PY
lib=$out/library.json
say "library: $(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))))" "$lib") objects in $lib"

map=$out/arms.reach
if [ ! -f "$map" ]; then
  say "building the arms map (once): $map"
  "$bigrasp" reach build --robot "$robot" --chain arms -o "$map" 2>/dev/null | tee -a "$log"
fi

# Wait (up to max_wait s) for the 1-minute load average to drop below 1.0.
waited=0
while python3 -c "import sys; sys.exit(0 if float(open('/proc/loadavg').read().split()[0]) >= 1.0 else 1)" \
      && [ "$waited" -lt "$max_wait" ]; do
  sleep 15; waited=$((waited + 15))
done
say "waited ${waited} s for load < 1.0; load now: $(load)"

common=(--robot "$robot" --objects "$lib" --grasps "$grasps" --arms-map "$map" --seed "$seed"
        --threads "$threads" --quiet)
for c in palm nopalm; do
  want "$c" || continue
  db=$out/$c.db
  rm -f "$db" "$db-wal" "$db-shm"
  extra=(); [ "$c" = nopalm ] && extra=(--no-palm)
  say "== $c (load before $(load)): $bigrasp plan ${common[*]} ${extra[*]} --db $db"
  /usr/bin/time -f "%e %U %S" -o "$out/$c.time" "$bigrasp" plan "${common[@]}" "${extra[@]}" --db "$db" \
    > "$out/$c.out" 2>&1 || { echo "yield.sh: plan $c failed:" >&2; tail -20 "$out/$c.out" >&2; exit 1; }
  cat "$out/$c.out" >> "$log"
  say "time $c (wall user sys): $(cat "$out/$c.time"); load after: $(load)"
  say "== recheck $c: $bigrasp db recheck $db --robot $robot"
  # exit 1 = some grasp failed the re-check: counted in the table, not an error of this script
  "$bigrasp" db recheck "$db" --robot "$robot" > "$out/$c.recheck" 2>&1 || true
  cat "$out/$c.recheck" >> "$log"
  "$bigrasp" db report "$db" > "$out/$c.report" 2>&1 || true
  cat "$out/$c.report" >> "$log"
done
say "load at end: $(load); date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
fi  # table_only

# --- tables --------------------------------------------------------------------------------------
python3 - "$out" "$grasps" <<'PY' | tee "$out/results.txt" | tee -a "$log"
import json, os, re, sqlite3, sys
out, G = sys.argv[1], int(sys.argv[2])
lib = json.load(open(out + "/library.json"))
native = {}
for line in open(out + "/native.txt"):
    p, a, b, c, tri = line.split()
    native[p] = max(float(a), float(b), float(c))
def size(o): return native[o["path"]] * o["scale"]
def klass(s):
    for lo, hi, name in ((0, 0.20, "10-18 cm (one hand)"), (0.20, 0.30, "22-26 cm"),
                         (0.30, 0.45, "30-42 cm (two hands)"), (0.45, 9, "50-60 cm (two hands)")):
        if lo <= s < hi: return name  # s rounded to mm: 4-digit scales give 29.99 cm for 30
classes = ["10-18 cm (one hand)", "22-26 cm", "30-42 cm (two hands)", "50-60 cm (two hands)"]
res = {}
for c in ("palm", "nopalm"):
    db = "%s/%s.db" % (out, c)
    if not os.path.exists(db): continue
    r = {}
    con = sqlite3.connect(db)
    for oid, name, st, err in con.execute("SELECT id, name, status, error FROM objects"):
        n = con.execute("SELECT COUNT(*) FROM grasps WHERE object_id = ?", (oid,)).fetchone()[0]
        r[name] = {"status": st, "error": err, "grasps": n, "verified": 0, "s": None}
    for l in open("%s/%s.recheck" % (out, c)):
        m = re.match(r".*: object '(.*)': (\d+) of (\d+) grasps pass the re-check$", l.strip())
        if m and m.group(1) in r: r[m.group(1)]["verified"] = int(m.group(2))
    for l in open("%s/%s.out" % (out, c)):
        m = re.match(r"planned (\d+) grasps for (\S+) into .* in ([\d.]+) s", l)
        if m and m.group(2) in r: r[m.group(2)]["s"] = float(m.group(3))
    t = open("%s/%s.time" % (out, c)).read().split()
    res[c] = (r, [float(x) for x in t])
names = [o["name"] for o in lib]
print("library: %d objects, --grasps %d; verified = stored grasps that pass `db recheck`" % (len(lib), G))
print()
print("| run | wall s | user s | sys s | objects with >= %d verified | done | exhausted | failed | grasps | verified |" % G)
print("|---|---|---|---|---|---|---|---|---|---|")
for c, label in (("palm", "palm candidates (default)"), ("nopalm", "--no-palm (medial only)")):
    if c not in res: continue
    r, t = res[c]
    ok = sum(1 for n in names if n in r and r[n]["verified"] >= G)
    cnt = lambda s: sum(1 for n in names if n in r and r[n]["status"] == s)
    print("| %s | %.1f | %.1f | %.1f | **%d of %d (%.0f %%)** | %d | %d | %d | %d | %d |" % (
        label, t[0], t[1], t[2], ok, len(names), 100.0 * ok / len(names), cnt("done"), cnt("exhausted"),
        cnt("failed"), sum(v["grasps"] for v in r.values()), sum(v["verified"] for v in r.values())))
print()
for c in ("palm", "nopalm"):
    if c not in res: continue
    con = sqlite3.connect("%s/%s.db" % (out, c))
    k = dict(((a, b), n) for a, b, n in con.execute("SELECT left_kind, right_kind, COUNT(*) FROM grasps GROUP BY 1, 2"))
    print("%s: stored grasps by hand kinds (left+right): medial+medial %d, medial+palm %d, palm+medial %d, palm+palm %d" % (
        c, k.get(("medial", "medial"), 0), k.get(("medial", "palm"), 0), k.get(("palm", "medial"), 0), k.get(("palm", "palm"), 0)))
print()
print("By size class (largest side of the scaled mesh): objects with >= %d verified grasps" % G)
print()
print("| size class | objects | palm | --no-palm |")
print("|---|---|---|---|")
for k in classes:
    ns = [o["name"] for o in lib if klass(round(size(o), 3)) == k]
    if not ns: continue
    cell = []
    for c in ("palm", "nopalm"):
        if c not in res: cell.append("-"); continue
        ok = sum(1 for n in ns if n in res[c][0] and res[c][0][n]["verified"] >= G)
        cell.append("%d (%.0f %%)" % (ok, 100.0 * ok / len(ns)))
    print("| %s | %d | %s | %s |" % (k, len(ns), cell[0], cell[1]))
print()
print("By mesh: objects with >= %d verified grasps (of 10 scales)" % G)
print()
print("| mesh | palm | --no-palm |")
print("|---|---|---|")
bases = []
for o in lib:
    b = re.sub(r"_\d+cm$", "", o["name"])
    if b not in bases: bases.append(b)
for b in bases:
    ns = [o["name"] for o in lib if re.sub(r"_\d+cm$", "", o["name"]) == b]
    cell = []
    for c in ("palm", "nopalm"):
        if c not in res: cell.append("-"); continue
        cell.append("%d of %d" % (sum(1 for n in ns if n in res[c][0] and res[c][0][n]["verified"] >= G), len(ns)))
    print("| %s | %s | %s |" % (b, cell[0], cell[1]))
def category(v):  # the reason of an object below G verified grasps, in a few words
    e = v["error"]
    if v["status"] == "failed": return "failed: " + e.split(":")[0]
    if v["status"] == "done" and v["verified"] < G: return "stored grasps fail the re-check"
    if e.startswith("0 grasp candidates") or "fewer than 2" in e: return "0 grasp candidates"
    budget = "patience" if "patience" in e.split(";")[0] else ("max-attempts" if "max-attempts" in e or "hard cap" in e else e.split(";")[0])
    if "touching each other" in e: return budget + ": closed hands touching each other"
    if "found no pair to try" in e: return budget + ": no reachable pair (arms map)"
    parts = e.split(";")
    return budget + ": " + (parts[2].split(":")[0].strip() if len(parts) > 2 else e)
def short(v):
    c = category(v)
    m = re.search(r"(\d+) of \d+ grasps in (\d+) attempts", v["error"])
    if m: c += " (%s grasps in %s attempts)" % (m.group(1), m.group(2))
    if v["status"] == "done" and v["verified"] < G: c = "%d of %d stored grasps fail the re-check" % (v["grasps"] - v["verified"], v["grasps"])
    return c
print()
print("Why objects have fewer than %d verified grasps (count of objects; full reasons: objects.error, OUT/*.out)" % G)
print()
print("| reason | palm | --no-palm |")
print("|---|---|---|")
cats = {}
for c in ("palm", "nopalm"):
    if c not in res: continue
    for n in names:
        v = res[c][0].get(n)
        if v is None: k = "not in the database"
        elif v["verified"] >= G: continue
        else: k = category(v)
        cats.setdefault(k, {}).setdefault(c, 0); cats[k][c] += 1
for k in sorted(cats, key=lambda k: -sum(cats[k].values())):
    print("| %s | %d | %d |" % (k, cats[k].get("palm", 0), cats[k].get("nopalm", 0)))
def cellof(c, n):
    if c not in res or n not in res[c][0]: return "-", ""
    v = res[c][0][n]
    s = "%s %d/%d" % (v["status"], v["grasps"], v["verified"])
    if v["s"] is not None: s += ", %.1f s" % v["s"]
    why = short(v) if v["verified"] < G else ""
    return s, why.replace("|", "/")
print()
print("Per object (status grasps/verified, object time s; reason when < %d verified)" % G)
print()
print("| object | scale | largest side cm | palm | palm reason | --no-palm | --no-palm reason |")
print("|---|---|---|---|---|---|---|")
for o in lib:
    a, ar = cellof("palm", o["name"]); b, br = cellof("nopalm", o["name"])
    print("| %s | %g | %.0f | %s | %s | %s | %s |" % (o["name"], o["scale"], 100 * size(o), a, ar, b, br))
PY
