#!/usr/bin/env bash
# Issue 31, items 4 and 5: a library-scale run measured end to end on this machine. A library of
# --objects objects (default 1000): the shared and bundled meshes at several scales, read in place,
# and shapes this script generates into OUT/objects (never into the repository): noisy surfaces of
# revolution of ~800 triangles standing in for a scan library (a quarter wound inward, a tenth with
# a missing triangle), boxes, cylinders, rings and boxes with a handle bar. Then, with --grasps G
# (default 100), the bundled ARMAR-III, the default arms map:
#   full    one process, --threads T (default 2), default options (palm candidates on);
#   shards  the same library as --shard 1/2 and --shard 2/2 run at once (1 thread each), then
#           db merge; its db digest must equal full's (the script fails otherwise);
#   nopalm  as full with --no-palm (the paper's medial candidates only).
# Prints OUT/results.txt (the tables: wall time, grasps/s, setup vs planning share, file size, the
# per-object setup profile by mesh size, the projection to 6000 objects x 1500 grasps on 64 cores);
# raw log OUT/library.log.
#
# Usage: bench/library/library.sh --out DIR [--objects N (1000)] [--grasps G (100)] [--threads T (2)]
#          [--arms-map FILE] [--configs "full shards nopalm"] [--table-only] [--max-wait S (300)]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
robot=$top/data/robots/armar3/armar3.json
out=
objects=1000
grasps=100
threads=2
map=
seed=7
max_wait=300
configs="full shards nopalm"
table_only=no
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --objects) objects=$2; shift 2 ;;
    --grasps) grasps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --arms-map) map=$2; shift 2 ;;
    --configs) configs=$2; shift 2 ;;
    --max-wait) max_wait=$2; shift 2 ;;
    --table-only) table_only=yes; shift ;;
    *) echo "library.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
[ -n "$out" ] || { echo "library.sh: --out DIR is required" >&2; exit 1; }
mkdir -p "$out/objects"
out=$(cd "$out" && pwd)
log=$out/library.log
say() { echo "$*" | tee -a "$log"; }
want() { case " $configs " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
fresh() { for f in "$@"; do rm -f "$f" "$f-wal" "$f-shm" "$f.tmp-merge"; done; }

if [ "$table_only" = no ]; then
: > "$log"
say "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
say "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
say "bigrasp: $("$bigrasp" --version 2>/dev/null | head -1 || true)"
say "load at start: $(cut -d' ' -f1-3 /proc/loadavg)"

# --- the real meshes' native sizes (object info), then the manifest ------------------------------
real=("$top/data/objects/vase.obj" "$top/data/objects/bowl.obj" "$top/data/objects/box.obj"
      "$top/data/objects/bicycle.obj" "$shared/objects/vase_aws_collision.dae" "$shared/objects/vase_aws.dae"
      "$shared/objects/cardboard_box.dae" "$shared/objects/grey_tote.dae" "$shared/objects/saucepan.dae"
      "$shared/objects/car_wheel.dae" "$shared/objects/ycb_003_cracker_box.obj"
      "$shared/objects/ycb_006_mustard_bottle.obj" "$shared/objects/bicycle_pybullet.stl")
: > "$out/real.txt"
for m in "${real[@]}"; do
  "$bigrasp" object info "$m" > "$out/info.tmp" 2>&1 || { echo "library.sh: $m does not load" >&2; cat "$out/info.tmp" >&2; exit 1; }
  sz=$(sed -n 's/^bounds (m):.* size \([0-9.]*\) x \([0-9.]*\) x \([0-9.]*\)$/\1 \2 \3/p' "$out/info.tmp")
  echo "$m $sz" >> "$out/real.txt"
done
rm -f "$out/info.tmp"
python3 - "$out" "$objects" "$seed" <<'PY'
import json, math, random, sys
out, total, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rng = random.Random(seed)
lib = []
# Real meshes: the largest side scaled to 22..60 cm (two-hand sizes); the bicycles at their real
# size x 0.7..1.3 (bundled: 1.3 m long; pybullet: 2.77 m, real at 0.62).
targets = [0.22, 0.26, 0.30, 0.36, 0.42, 0.50, 0.56, 0.60]
for line in open(out + "/real.txt"):
    p, a, b, c = line.split()
    base = p.rsplit("/", 1)[1].rsplit(".", 1)[0]
    big = max(float(a), float(b), float(c))
    if "bicycle" in base:
        real = 0.62 if "pybullet" in base else 1.0
        scales = [float("%.4g" % (real * f)) for f in (0.7, 0.85, 1.0, 1.15, 1.3)]
    else:
        scales = [float("%.4g" % (t / big)) for t in targets]
    for s in scales:
        lib.append({"path": p, "name": "%s_s%s" % (base, ("%.4g" % s).replace(".", "p")), "scale": s,
                    "kind": "real"})

def write(path, V, F, note, inward=False, drop=False):
    if drop: F = F[:len(F) // 2] + F[len(F) // 2 + 1:]  # one triangle missing: a small hole
    with open(path, "w") as o:
        o.write("# %s (bench/library/library.sh)\n" % note)
        for v in V: o.write("v %.6f %.6f %.6f\n" % v)
        for t in F: o.write("f %d %d %d\n" % ((t[0] + 1, t[2] + 1, t[1] + 1) if inward else (t[0] + 1, t[1] + 1, t[2] + 1)))

def revolution(profile, n, noise):
    # profile: [(r, z)] bottom to top, r > 0; closed by a centre vertex at each end; outward CCW.
    V, F = [], []
    for r, z in profile:
        for i in range(n):
            a = 2 * math.pi * i / n
            rr = r + rng.gauss(0.0, noise)
            V.append((rr * math.cos(a), rr * math.sin(a), z + rng.gauss(0.0, noise)))
    rings = len(profile)
    for k in range(rings - 1):
        for i in range(n):
            j = (i + 1) % n
            a, b, c, d = k * n + i, k * n + j, (k + 1) * n + j, (k + 1) * n + i
            F += [(a, b, c), (a, c, d)]
    V.append((0.0, 0.0, profile[0][1])); V.append((0.0, 0.0, profile[-1][1]))
    c0, c1 = len(V) - 2, len(V) - 1
    for i in range(n):
        j = (i + 1) % n
        F.append((c0, j, i))
        F.append((c1, (rings - 1) * n + i, (rings - 1) * n + j))
    return V, F

def box(a, b, h, x0=0.0, y0=0.0, z0=0.0):
    V = [(x0 + x, y0 + y, z0 + z) for z in (0, h) for y in (-b / 2, b / 2) for x in (-a / 2, a / 2)]
    F = [(0,2,3),(0,3,1),(4,5,7),(4,7,6),(0,1,5),(0,5,4),(2,6,7),(2,7,3),(0,4,6),(0,6,2),(1,3,7),(1,7,5)]
    return V, F

def torus(R, r, n=24, m=12):
    V, F = [], []
    for i in range(n):
        u = 2 * math.pi * i / n
        for j in range(m):
            w = 2 * math.pi * j / m
            V.append(((R + r * math.cos(w)) * math.cos(u), (R + r * math.cos(w)) * math.sin(u), r + r * math.sin(w)))
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, ((i + 1) % n) * m + j
            c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
            F += [(a, b, c), (a, c, d)]
    return V, F

def bar(x0, x1, y, z, r, n=16):  # a cylinder along x, closed
    V, F = [], []
    for x in (x0, x1):
        for i in range(n):
            a = 2 * math.pi * i / n
            V.append((x, y + r * math.cos(a), z + r * math.sin(a)))
    for i in range(n):
        j = (i + 1) % n
        F += [(i, j, n + j), (i, n + j, n + i)]
    V += [(x0, y, z), (x1, y, z)]
    for i in range(n):
        j = (i + 1) % n
        F += [(2 * n, j, i), (2 * n + 1, n + i, n + j)]
    return V, F

def merge(*parts):
    V, F = [], []
    for pv, pf in parts:
        o = len(V); V += pv; F += [(a + o, b + o, c + o) for a, b, c in pf]
    return V, F

gen = max(total - len(lib), 0)
counts = [("scan", gen * 55 // 100), ("box", gen * 13 // 100), ("cylinder", gen * 13 // 100), ("ring", gen * 9 // 100)]
counts.append(("handle", gen - sum(c for _, c in counts)))
for kind, cnt in counts:
    for i in range(cnt):
        name = "gen_%s_%03d" % (kind, i)
        path = "%s/objects/%s.obj" % (out, name)
        inward = drop = False
        if kind == "scan":
            # A bottle / vase / jar: 12 rings x 32 sides + 2 caps (832 triangles), radial noise 1 mm.
            h = rng.uniform(0.22, 0.60); r0 = rng.uniform(0.05, 0.16)
            belly, neck = rng.uniform(0.9, 1.4), rng.uniform(0.35, 1.0)
            prof = []
            for k in range(13):
                t = k / 12.0
                # a belly up to 70 % of the height, then a shoulder narrowing to the neck
                shape = 1.0 + (belly - 1.0) * math.sin(math.pi * t / 0.7) if t < 0.7 else \
                        1.0 + (neck - 1.0) * (t - 0.7) / 0.3
                prof.append((max(r0 * shape, 0.02), h * t))
            V, F = revolution(prof, 32, 0.001)
            inward, drop = (i % 4 == 3), (i % 10 == 5)
            note = "scan-like revolution h %.3f r %.3f, 1 mm noise%s%s" % (h, r0, ", wound inward" if inward else "", ", one triangle missing" if drop else "")
        elif kind == "box":
            a, b, h = rng.uniform(0.20, 0.60), rng.uniform(0.12, 0.40), rng.uniform(0.10, 0.40)
            V, F = box(a, b, h); note = "box %.3f x %.3f x %.3f" % (a, b, h)
        elif kind == "cylinder":
            r, h = rng.uniform(0.06, 0.20), rng.uniform(0.15, 0.50)
            V, F = revolution([(r, 0.0), (r, h)], 32, 0.0); note = "cylinder r %.3f h %.3f" % (r, h)
        elif kind == "ring":
            R, r = rng.uniform(0.12, 0.25), rng.uniform(0.015, 0.04)
            V, F = torus(R, r); note = "ring R %.3f r %.3f" % (R, r)
        else:
            a, b, h = rng.uniform(0.25, 0.55), rng.uniform(0.15, 0.35), rng.uniform(0.10, 0.30)
            r = rng.uniform(0.012, 0.025)
            V, F = merge(box(a, b, h), bar(-a / 2 + 0.02, a / 2 - 0.02, 0.0, h + 0.05, r),
                         box(0.02, 0.02, 0.06, -a / 2 + 0.04, 0.0, h - 0.005), box(0.02, 0.02, 0.06, a / 2 - 0.04, 0.0, h - 0.005))
            note = "box %.3f x %.3f x %.3f with a handle bar r %.3f on two posts" % (a, b, h, r)
        write(path, V, F, note, inward, drop)
        lib.append({"path": path, "name": name, "scale": 1.0, "kind": kind})
lib = lib[:total]
json.dump([{k: e[k] for k in ("path", "name", "scale")} for e in lib], open(out + "/library.json", "w"), indent=1)
json.dump({e["name"]: e["kind"] for e in lib}, open(out + "/kinds.json", "w"))
kinds = {}
for e in lib: kinds[e["kind"]] = kinds.get(e["kind"], 0) + 1
print("library: %d objects %s" % (len(lib), json.dumps(kinds)))
PY
lib=$out/library.json
say "library: $(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))))" "$lib") objects in $lib"

[ -n "$map" ] || map=$out/armar3_arms.reach
if [ ! -f "$map" ]; then
  say "building the arms map (once): $map"
  "$bigrasp" reach build --robot "$robot" --chain arms -o "$map" 2>/dev/null | tee -a "$log"
fi
common=(--robot "$robot" --objects "$lib" --grasps "$grasps" --arms-map "$map" --seed "$seed")

waited=0
while python3 -c "import sys; sys.exit(0 if float(open('/proc/loadavg').read().split()[0]) >= 1.0 else 1)" \
      && [ "$waited" -lt "$max_wait" ]; do
  sleep 15; waited=$((waited + 15))
done
say "waited ${waited} s for load < 1.0; load now: $(cut -d' ' -f1-3 /proc/loadavg)"

# run NAME CMD...: GNU time into OUT/NAME.time ("wall user sys"), stdout/stderr into OUT/NAME.out
run() {
  local name=$1; shift
  say "== $name (load $(cut -d' ' -f1-3 /proc/loadavg)): $*"
  /usr/bin/time -f "%e %U %S" -o "$out/$name.time" "$@" > "$out/$name.out" 2>&1 || {
    echo "library.sh: $name failed:" >&2; tail -20 "$out/$name.out" >&2; exit 1; }
  say "time $name (wall user sys): $(cat "$out/$name.time"); load after: $(cut -d' ' -f1-3 /proc/loadavg)"
}

if want full; then
  fresh "$out/full.db"
  run full "$bigrasp" plan "${common[@]}" --db "$out/full.db" --threads "$threads"
  "$bigrasp" db digest "$out/full.db" > "$out/full.digest"
fi
if want shards; then
  fresh "$out/shard1.db" "$out/shard2.db" "$out/shards.db"
  cat > "$out/shards.sh" <<SH
"$bigrasp" plan ${common[*]@Q} --shard 1/2 --db "$out/shard1.db" --threads 1 > "$out/shard1.out" 2>&1 & p1=\$!
"$bigrasp" plan ${common[*]@Q} --shard 2/2 --db "$out/shard2.db" --threads 1 > "$out/shard2.out" 2>&1 & p2=\$!
wait \$p1; s1=\$?; wait \$p2; s2=\$?; exit \$((s1 | s2))
SH
  run shards bash "$out/shards.sh"
  run merge "$bigrasp" db merge "$out/shards.db" "$out/shard1.db" "$out/shard2.db"
  "$bigrasp" db digest "$out/shards.db" > "$out/shards.digest"
fi
if want nopalm; then
  fresh "$out/nopalm.db"
  run nopalm "$bigrasp" plan "${common[@]}" --no-palm --db "$out/nopalm.db" --threads "$threads"
fi
for c in full shards; do [ -f "$out/$c.digest" ] && say "digest $c: $(tail -1 "$out/$c.digest")"; done
say "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
fi  # table_only

python3 "$top/bench/library/library_tables.py" "$out" "$grasps" | tee "$out/results.txt"
if [ -f "$out/full.digest" ] && [ -f "$out/shards.digest" ] && \
   ! cmp -s <(tail -1 "$out/full.digest") <(tail -1 "$out/shards.digest"); then
  echo "library.sh: the sharded database's digest differs from the one-process database's" >&2
  exit 1
fi
