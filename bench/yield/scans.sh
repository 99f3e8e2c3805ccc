#!/usr/bin/env bash
# Issue 27: yield on scans as they come. The shared YCB scans (mustard bottle, cracker box) and the
# 5-part vase hull, each as shipped and as three damaged copies the script writes with
# bench/scan_variants (into OUT/meshes, never into the repository): wound inward (multi-part: the
# odd parts only), punched (6 holes of 4 faces), punched and wound inward; every mesh at the scales
# that make its largest side 14, 18, 22, 30, 36, 42 and 50 cm. Three plans at --grasps N (default
# budget, one seed): with the mesh repair (the default), with --no-mesh-repair (as before issue
# 27), and "mirror": the inward copies alone under their outward twin's name (the attempt seeds
# follow the name), whose per-object `db digest --no-mesh-file` lines must equal the twin's.
# All databases re-checked (`db recheck`). Prints OUT/scans.txt (the tables); raw log OUT/scans.log.
#
# Usage: bench/yield/scans.sh --out DIR [--grasps N (10)] [--threads T (2)] [--arms-map FILE]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
variants=${SCAN_VARIANTS:-$(dirname "$bigrasp")/bench/scan_variants}
robot=$top/data/robots/armar3/armar3.json
out=/tmp/scans
grasps=10
threads=2
map=
seed=7
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --grasps) grasps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --arms-map) map=$2; shift 2 ;;
    *) echo "scans.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
mkdir -p "$out/meshes"
out=$(cd "$out" && pwd)
log=$out/scans.log
: > "$log"
say() { echo "$*" | tee -a "$log"; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
[ -n "$map" ] || map=$out/arms.reach
if [ ! -f "$map" ]; then
  say "building the arms map (once): $map"
  "$bigrasp" reach build --robot "$robot" --chain arms -o "$map" 2>/dev/null | tee -a "$log"
fi
say "date: $(date -u +%Y-%m-%dT%H:%M:%SZ); load at start: $(load)"

# --- the meshes: as shipped + three damaged copies each ------------------------------------------
: > "$out/meshes.txt"   # base variant path
: > "$out/rewritten.txt" # base path
for m in "$shared/objects/ycb_006_mustard_bottle.obj" "$shared/objects/ycb_003_cracker_box.obj" \
         "$shared/objects/vase_aws_collision.dae"; do
  base=$(basename "${m%.*}")
  echo "$base original $m" >> "$out/meshes.txt"
  "$variants" "$m" "$out/meshes" "$base" 6 1 | tee -a "$log" | while read -r p tri rev gone; do
    v=$(basename "${p%.obj}"); v=${v#"$base"_}
    if [ "$v" = rewritten ]; then echo "$base $p" >> "$out/rewritten.txt"; else echo "$base $v $p" >> "$out/meshes.txt"; fi
  done
done
: > "$out/info.txt"
while read -r base v p; do
  "$bigrasp" object info "$p" > "$out/info.tmp" 2>&1 || { echo "scans.sh: $p does not load" >&2; cat "$out/info.tmp" >&2; exit 1; }
  sz=$(sed -n 's/^bounds (m):.* size \([0-9.]*\) x \([0-9.]*\) x \([0-9.]*\)$/\1 \2 \3/p' "$out/info.tmp")
  echo "== $base $v $p $sz" >> "$out/info.txt"
  grep -E '^(triangles|parts|edges|closed|repair|repaired):' "$out/info.tmp" >> "$out/info.txt"
done < "$out/meshes.txt"
rm -f "$out/info.tmp"
cat "$out/info.txt" >> "$log"
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
targets = [0.14, 0.18, 0.22, 0.30, 0.36, 0.42, 0.50]
size = {}
for l in open(out + "/info.txt"):
    if l.startswith("== "):
        _, base, v, p, a, b, c = l.split()
        size[(base, v)] = (p, max(float(a), float(b), float(c)))
lib, mirror = [], []
for (base, v), (p, big) in size.items():
    for t in targets:
        s = float("%.4g" % (t / size[(base, "original")][1]))  # the original's scale for every copy
        name = "%s_%s_%dcm" % (base, v, round(100 * t))
        lib.append({"path": p, "name": name, "scale": s})
        if v in ("inward", "punched_inward"):
            twin = "%s_%s_%dcm" % (base, "original" if v == "inward" else "punched", round(100 * t))
            mirror.append({"path": p, "name": twin, "scale": s})
rewritten = []
for l in open(out + "/rewritten.txt"):
    base, p = l.split()
    for t in targets:
        s = float("%.4g" % (t / size[(base, "original")][1]))
        rewritten.append({"path": p, "name": "%s_original_%dcm" % (base, round(100 * t)), "scale": s})
json.dump(rewritten, open(out + "/rewritten.json", "w"), indent=1)
json.dump(lib, open(out + "/library.json", "w"), indent=1)
json.dump(mirror, open(out + "/mirror.json", "w"), indent=1)
PY
say "library: $(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))))" "$out/library.json") objects; mirror: $(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))))" "$out/mirror.json")"

common=(--robot "$robot" --grasps "$grasps" --arms-map "$map" --seed "$seed" --threads "$threads" --quiet)
for c in repair norepair rewritten mirror; do
  db=$out/$c.db
  rm -f "$db" "$db-wal" "$db-shm"
  lib=$out/library.json; extra=()
  [ "$c" = norepair ] && extra=(--no-mesh-repair)
  [ "$c" = mirror ] && lib=$out/mirror.json
  [ "$c" = rewritten ] && lib=$out/rewritten.json
  say "== $c (load before $(load)): plan --objects $lib ${extra[*]}"
  /usr/bin/time -f "%e %U %S" -o "$out/$c.time" "$bigrasp" plan "${common[@]}" --objects "$lib" "${extra[@]}" \
    --db "$db" > "$out/$c.out" 2>&1 || true   # exit 4 = some object exhausted: counted in the tables
  cat "$out/$c.out" >> "$log"
  say "time $c (wall user sys): $(cat "$out/$c.time"); load after: $(load)"
  "$bigrasp" db recheck "$db" --robot "$robot" > "$out/$c.recheck" 2>&1 || true
  cat "$out/$c.recheck" >> "$log"
  "$bigrasp" db digest "$db" --no-mesh-file > "$out/$c.digest"
done
say "load at end: $(load); date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"

python3 - "$out" "$grasps" <<'PY' | tee "$out/scans.txt" | tee -a "$log"
import json, re, sqlite3, sys
out, G = sys.argv[1], int(sys.argv[2])
lib = json.load(open(out + "/library.json"))
def results(c):
    r = {}
    con = sqlite3.connect("%s/%s.db" % (out, c))
    for oid, name, st, err in con.execute("SELECT id, name, status, error FROM objects"):
        n = con.execute("SELECT COUNT(*) FROM grasps WHERE object_id = ?", (oid,)).fetchone()[0]
        r[name] = {"status": st, "error": err, "grasps": n, "verified": 0}
    for l in open("%s/%s.recheck" % (out, c)):
        m = re.match(r".*: object '(.*)': (\d+) of (\d+) grasps pass the re-check$", l.strip())
        if m and m.group(1) in r: r[m.group(1)]["verified"] = int(m.group(2))
    return r
res = {c: results(c) for c in ("repair", "norepair")}
times = {c: [float(x) for x in open("%s/%s.time" % (out, c)).read().split()] for c in ("repair", "norepair", "rewritten", "mirror")}
def variant(name): return re.match(r"(.*?)_(original|inward|punched|punched_inward)_(\d+)cm$", name).groups()
ycb = [o["name"] for o in lib if variant(o["name"])[0].startswith("ycb_")]
allnames = [o["name"] for o in lib]
print("library: %d objects (%d from the YCB scans), --grasps %d; verified = stored grasps that pass `db recheck`" % (len(lib), len(ycb), G))
print()
print("| run | wall s | user s | YCB scans + copies with >= %d verified | all objects with >= %d verified | grasps | verified |" % (G, G))
print("|---|---|---|---|---|---|---|")
for c, label in (("repair", "mesh repair (default)"), ("norepair", "--no-mesh-repair (as before)")):
    r, t = res[c], times[c]
    ok = lambda ns: sum(1 for n in ns if r.get(n, {}).get("verified", 0) >= G)
    print("| %s | %.1f | %.1f | **%d of %d (%.0f %%)** | %d of %d (%.0f %%) | %d | %d |" % (
        label, t[0], t[1], ok(ycb), len(ycb), 100.0 * ok(ycb) / len(ycb), ok(allnames), len(allnames),
        100.0 * ok(allnames) / len(allnames), sum(v["grasps"] for v in r.values()), sum(v["verified"] for v in r.values())))
print()
print("By mesh and copy: objects with >= %d verified grasps (of 7 scales)" % G)
print()
print("| mesh | copy | mesh repair | --no-mesh-repair |")
print("|---|---|---|---|")
seen = []
for o in lib:
    b, v, _ = variant(o["name"])
    if (b, v) in seen: continue
    seen.append((b, v))
    ns = [n for n in allnames if variant(n)[:2] == (b, v)]
    cells = ["%d of %d" % (sum(1 for n in ns if res[c].get(n, {}).get("verified", 0) >= G), len(ns)) for c in ("repair", "norepair")]
    print("| %s | %s | %s | %s |" % (b, v, cells[0], cells[1]))
def category(v):
    e = v["error"] or ""
    if v["status"] == "done" and v["verified"] < G: return "stored grasps fail the re-check"
    if e.startswith("0 grasp candidates"): k = "0 grasp candidates"
    elif "touching each other" in e: k = "patience: closed hands touching each other"
    elif "collides with the object at every back-off" in e: k = "patience: the open hand collides at every back-off"
    elif "found no pair to try" in e: k = "patience: no reachable pair (arms map)"
    else:
        parts = e.split(";")
        k = parts[0] + (": " + parts[2].split(":")[0].strip() if len(parts) > 2 else "")
    if "mesh open after repair" in e: k += " (mesh open after the repair: thin shell)"
    if "mesh open, not repaired" in e: k += " (mesh open, not repaired)"
    return k
print()
print("Why objects have fewer than %d verified grasps (count of objects; full reasons: objects.error, OUT/*.out)" % G)
print()
print("| reason | mesh repair | --no-mesh-repair |")
print("|---|---|---|")
cats = {}
for c in ("repair", "norepair"):
    for n in allnames:
        v = res[c].get(n)
        if v is None: k = "not in the database"
        elif v["verified"] >= G: continue
        else: k = category(v)
        cats.setdefault(k, {}).setdefault(c, 0); cats[k][c] += 1
for k in sorted(cats, key=lambda k: -sum(cats[k].values())):
    print("| %s | %d | %d |" % (k.replace("|", "/"), cats[k].get("repair", 0), cats[k].get("norepair", 0)))
if not cats: print("| (none) | 0 | 0 |")
# Mirror: the inward copies under their twin's name must give the twin's digest line.
dig = {}
for c in ("repair", "rewritten", "mirror"):
    dig[c] = {}
    for l in open("%s/%s.digest" % (out, c)):
        f = l.split()
        if f[0] != "total": dig[c][f[0]] = l.strip()
# The twin of an inward copy: the punched copy (same writer) in the main run; for the plain inward
# copy, the original rewritten by the same writer (run "rewritten").
twin = lambda n: dig["rewritten"].get(n) if "_original_" in n else dig["repair"].get(n)
same = sum(1 for n, l in dig["mirror"].items() if twin(n) == l)
diff = [n for n, l in dig["mirror"].items() if twin(n) != l]
print()
print("Inward copies planned under their outward twin's name (run \"mirror\", %.1f s wall; the twins: the punched copies "
      "of the main run, and the originals rewritten by the copies' writer, run \"rewritten\", %.1f s): **%d of %d** "
      "objects have the twin's `db digest --no-mesh-file` line (status, grasp count and the SHA-256 of every grasp and "
      "counter)%s" % (times["mirror"][0], times["rewritten"][0], same, len(dig["mirror"]),
                      "" if not diff else "; different: " + ", ".join(diff)))
print()
print("Per object (status grasps/verified; reason when < %d verified)" % G)
print()
print("| object | scale | mesh repair | reason | --no-mesh-repair | reason |")
print("|---|---|---|---|---|---|")
for o in lib:
    cells = []
    for c in ("repair", "norepair"):
        v = res[c].get(o["name"])
        if v is None: cells += ["-", ""]; continue
        cells += ["%s %d/%d" % (v["status"], v["grasps"], v["verified"]), category(v).replace("|", "/") if v["verified"] < G else ""]
    print("| %s | %g | %s | %s | %s | %s |" % (o["name"], o["scale"], *cells))
PY
