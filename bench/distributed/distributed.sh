#!/usr/bin/env bash
# Issue 12 benchmark: one object library planned four ways on this machine, all in one run --
#   (a) one process, 2 threads;
#   (b) mpirun -n 2, 1 thread each (rank 0 writes, 1 planning rank);
#   (c) mpirun -n 3 --oversubscribe, 1 thread each (rank 0 writes, 2 planning ranks);
#   (d) 2 shards (plan --shard K/2, 1 thread each) run concurrently, then db merge (timed apart).
# Wall time and user/sys CPU of each (GNU time), the db digest of each final database (all four
# must agree), rank 0's write time and rate from the mpi runs, the final DB size, and the split of
# one thread's time into per-object setup and attempts (run (b)'s per-object lines + DB stats),
# and the two shards' balance. Tip: point BIGRASP at a private copy of the binary, so that a rebuild
# of build/ during the run cannot mix binaries.
# Then (e) a few objects at --long grasps on one thread: the per-grasp cost at a larger count.
# Page: docs/bench/distributed.md (written from this script's output).
#
# Usage: bench/distributed/distributed.sh [--out DIR (/tmp/bench-dist)] [--grasps N (10)]
#          [--long N (200; 0 = skip e)] [--max-wait S (600): wait up to S s for 1-min load < 1.0]
#          [--table-only: print the table again from an existing OUT] [--limit N: smoke test, N objects]
#          [--configs "a b c d e": run only these again (e.g. one disturbed by other load), keep the rest]
# Needs build/bigrasp built with MPI (or BIGRASP=path), mpirun, sqlite3, python3, GNU time.
# Writes OUT/library.json + OUT/objects/ (generated meshes), OUT/armar3_arms.reach (built once,
# reused when present), OUT/*.db, OUT/distributed.log (raw log), OUT/results.txt (the table).
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$top/../shared/data" && pwd)
bigrasp=${BIGRASP:-$top/build/bigrasp}
robot=$top/data/robots/armar3/armar3.json
out=/tmp/bench-dist
grasps=10
long=200
max_wait=600
seed=7
table_only=no
limit=0
configs="a b c d e"
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --grasps) grasps=$2; shift 2 ;;
    --long) long=$2; shift 2 ;;
    --max-wait) max_wait=$2; shift 2 ;;
    --table-only) table_only=yes; shift ;;
    --limit) limit=$2; shift 2 ;;
    --configs) configs=$2; shift 2 ;;
    *) echo "distributed.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
mkdir -p "$out/objects"
out=$(cd "$out" && pwd)
log=$out/distributed.log
say() { echo "$*" | tee -a "$log"; }
want() { case " $configs " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
if [ "$table_only" = no ]; then
[ "$configs" = "a b c d e" ] && : > "$log"  # a partial rerun appends to the log
if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi

# --- machine -------------------------------------------------------------------------------------
say "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
say "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
say "bigrasp: $("$bigrasp" --version 2>/dev/null | head -1 || true) (git $(git -C "$top" rev-parse --short HEAD))"
say "mpirun: $(mpirun --version 2>/dev/null | head -1)"
say "load at start: $(cut -d' ' -f1-3 /proc/loadavg)"

# --- library: generated boxes and cylinders + bundled and YCB objects at several scales ----------
# The generated meshes are written into OUT/objects (the repo is not touched); the bundled objects
# are read from data/objects, the YCB ones from ../shared/data/objects (not copied).
python3 - "$out" "$top/data/objects" "$shared/objects" "$limit" <<'PY'
import json, math, sys
out, bundled, ycb, limit = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
lib = []
def box(path, a, b, h):  # same layout and winding as data/objects/box.obj: resting on z = 0
    v = [(x, y, z) for z in (0, h) for y in (-b / 2, b / 2) for x in (-a / 2, a / 2)]
    f = [(1,3,4),(1,4,2),(5,6,8),(5,8,7),(1,2,6),(1,6,5),(3,7,8),(3,8,4),(1,5,7),(1,7,3),(2,4,8),(2,8,6)]
    with open(path, "w") as o:
        o.write("# generated box %.3f x %.3f x %.3f m (bench/distributed/distributed.sh)\n" % (a, b, h))
        for p in v: o.write("v %.6f %.6f %.6f\n" % p)
        for t in f: o.write("f %d %d %d\n" % t)
def cylinder(path, r, h, n=32):
    with open(path, "w") as o:
        o.write("# generated cylinder r %.3f h %.3f m, %d sides (bench/distributed/distributed.sh)\n" % (r, h, n))
        for z in (0, h):
            for i in range(n):
                a = 2 * math.pi * i / n
                o.write("v %.6f %.6f %.6f\n" % (r * math.cos(a), r * math.sin(a), z))
        o.write("v 0 0 0\nv 0 0 %.6f\n" % h)
        c0, c1 = 2 * n + 1, 2 * n + 2
        for i in range(n):
            j = (i + 1) % n
            b0, b1, t0, t1 = i + 1, j + 1, n + i + 1, n + j + 1
            o.write("f %d %d %d\n" % (c0, b1, b0))      # bottom, facing -z
            o.write("f %d %d %d\n" % (c1, t0, t1))      # top, facing +z
            o.write("f %d %d %d\nf %d %d %d\n" % (b0, b1, t1, b0, t1, t0))  # side, outward
for i in range(32):  # boxes 0.30-0.62 m long, 0.18-0.40 wide, 0.18-0.36 high
    a, b, h = 0.30 + 0.01 * i, 0.18 + 0.22 * ((i * 7) % 32) / 31, 0.18 + 0.18 * ((i * 13) % 32) / 31
    p = "%s/objects/gen_box_%02d.obj" % (out, i); box(p, a, b, h)
    lib.append({"path": p, "name": "gen_box_%02d" % i, "scale": 1.0})
for i in range(32):  # cylinders r 0.08-0.18 m, h 0.20-0.45 m
    r, h = 0.08 + 0.10 * i / 31, 0.20 + 0.25 * ((i * 11) % 32) / 31
    p = "%s/objects/gen_cyl_%02d.obj" % (out, i); cylinder(p, r, h)
    lib.append({"path": p, "name": "gen_cyl_%02d" % i, "scale": 1.0})
scales = [0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3]
for base, where in [("box", bundled), ("bowl", bundled), ("vase", bundled),
                    ("ycb_006_mustard_bottle", ycb), ("ycb_003_cracker_box", ycb)]:
    for s in scales:
        lib.append({"path": "%s/%s.obj" % (where, base), "name": "%s_x%.1f" % (base, s), "scale": s})
for s in [0.7, 0.85, 1.0]:  # the bicycle is the expensive one (2656 candidates at x1.0)
    lib.append({"path": "%s/bicycle.obj" % bundled, "name": "bicycle_x%.2f" % s, "scale": s})
if limit > 0: lib = lib[::max(len(lib) // limit, 1)][:limit]
json.dump(lib, open(out + "/library.json", "w"), indent=1)
print("library: %d objects" % len(lib))
PY
lib=$out/library.json
say "library: $(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))))" "$lib") objects in $lib"

map=$out/armar3_arms.reach
if [ ! -f "$map" ]; then
  say "building the arms map (once): $map"
  "$bigrasp" reach build --robot "$robot" --chain arms -o "$map" 2>/dev/null | tee -a "$log"
fi
common=(--robot "$robot" --objects "$lib" --grasps "$grasps" --arms-map "$map" --seed "$seed" --quiet)

# Wait (up to max_wait s) for the 1-minute load average to drop below 1.0.
waited=0
while python3 -c "import sys; sys.exit(0 if float(open('/proc/loadavg').read().split()[0]) >= 1.0 else 1)" \
      && [ "$waited" -lt "$max_wait" ]; do
  sleep 15; waited=$((waited + 15))
done
say "waited ${waited} s for load < 1.0; load now: $(cut -d' ' -f1-3 /proc/loadavg)"

fresh() { for f in "$@"; do rm -f "$f" "$f-wal" "$f-shm" "$f.tmp-merge"; done; }
# run NAME CMD...: GNU time into OUT/NAME.time ("wall user sys"), stdout/stderr into OUT/NAME.out
run() {
  local name=$1; shift
  say "== $name (load $(cut -d' ' -f1 /proc/loadavg)): $*"
  /usr/bin/time -f "%e %U %S" -o "$out/$name.time" "$@" > "$out/$name.out" 2>&1 || {
    echo "distributed.sh: $name failed:" >&2; tail -20 "$out/$name.out" >&2; exit 1; }
  cat "$out/$name.out" >> "$log"
  say "time $name (wall user sys): $(cat "$out/$name.time")"
}

want a && { fresh "$out/a.db"; run a "$bigrasp" plan "${common[@]}" --db "$out/a.db" --threads 2; }
want b && { fresh "$out/b.db"; run b mpirun -n 2 "$bigrasp" plan "${common[@]}" --db "$out/b.db" --mpi --threads 1; }
want c && { fresh "$out/c.db"; run c mpirun -n 3 --oversubscribe "$bigrasp" plan "${common[@]}" --db "$out/c.db" --mpi --threads 1; }
if want d; then
fresh "$out/shard1.db" "$out/shard2.db" "$out/d.db"
# Both shards under one GNU time (it counts the CPU of both children): a two-line script.
cat > "$out/shards.sh" <<SH
"$bigrasp" plan ${common[*]@Q} --shard 1/2 --db "$out/shard1.db" --threads 1 > "$out/shard1.out" 2>&1 & p1=\$!
"$bigrasp" plan ${common[*]@Q} --shard 2/2 --db "$out/shard2.db" --threads 1 > "$out/shard2.out" 2>&1 & p2=\$!
wait \$p1; s1=\$?; wait \$p2; s2=\$?; exit \$((s1 | s2))
SH
run d_shards bash "$out/shards.sh"
cat "$out/shards.sh" "$out/shard1.out" "$out/shard2.out" >> "$log"
run d_merge "$bigrasp" db merge "$out/d.db" "$out/shard1.db" "$out/shard2.db"
fi

# --- digests -------------------------------------------------------------------------------------
for c in a b c d; do
  "$bigrasp" db digest "$out/$c.db" > "$out/$c.digest"
  say "digest $c: $(tail -1 "$out/$c.digest")"
done
same=yes
for c in b c d; do cmp -s <(tail -1 "$out/a.digest") <(tail -1 "$out/$c.digest") || same=no; done
say "digests identical: $same"

# --- (e) per-grasp cost at a larger count, one thread ---------------------------------------------
if [ "$long" -gt 0 ] && want e; then
  for o in "box:$top/data/objects/box.obj" "vase:$top/data/objects/vase.obj" \
           "ycb_006_mustard_bottle:$shared/objects/ycb_006_mustard_bottle.obj"; do
    n=${o%%:*}; m=${o#*:}
    fresh "$out/long_$n.db"
    for g in "$grasps" "$long"; do
      fresh "$out/long_${n}_$g.db"
      run "long_${n}_$g" "$bigrasp" plan --robot "$robot" --object "$m" --grasps "$g" --arms-map "$map" \
        --seed "$seed" --quiet --threads 1 --db "$out/long_${n}_$g.db"
    done
  done
fi

fi  # table_only

# --- table ---------------------------------------------------------------------------------------
python3 - "$out" "$grasps" "$long" <<'PY' | tee "$out/results.txt" | tee -a "$log"
import json, os, re, sqlite3, sys
out, grasps, long_ = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def tm(n): return [float(x) for x in open("%s/%s.time" % (out, n)).read().split()]
def total(c): return open("%s/%s.digest" % (out, c)).read().strip().splitlines()[-1]
objs, G = int(total("a").split()[1]), int(total("a").split()[2])
def size(db): return sum(os.path.getsize(db + s) for s in ("", "-wal") if os.path.exists(db + s))
rows = [("a", "1 process, 2 threads", 2, 2, "a"), ("b", "mpirun -n 2, 1 thread each", 2, 1, "b"),
        ("c", "mpirun -n 3 --oversubscribe, 1 thread each", 2, 2, "c"),
        ("d", "2 shards concurrently, 1 thread each (+ merge)", 2, 2, "d_shards")]
print("library: %d objects, %d grasps (--grasps %d); digest %s" % (objs, G, grasps, total("a")))
print()
print("| config | planning threads | wall s | user s | sys s | CPU s/grasp | wall x 2 cores / grasp (ms) | grasps/s | digest total |")
print("|---|---|---|---|---|---|---|---|---|")
for key, label, cores, plan_cores, tname in rows:
    w, u, s = tm(tname)
    extra = ""
    if key == "d":
        mw, mu, ms = tm("d_merge")
        extra = " (merge: %.1f s wall, %.1f s user)" % (mw, mu)
    t = total(key).split()
    print("| (%s) %s%s | %d | %.1f | %.1f | %.1f | %.1f ms | %.1f | %.2f | %s %s %s... |" % (
        key, label, extra, plan_cores, w, u, s, 1e3 * (u + s) / G, 1e3 * w * cores / G, G / w, t[1], t[2], t[3][:16]))
print()
for key in ("b", "c"):
    line = [l for l in open("%s/%s.out" % (out, key)) if l.startswith("library (mpi")][-1].strip()
    m = re.search(r"(\d+) grasps written in ([\d.]+) s \(rank 0 busy writing ([\d.]+) s, (\d+) grasps/s", line)
    print("(%s) %s" % (key, line))
    if m:
        n, wall, busy, rate = int(m.group(1)), float(m.group(2)), float(m.group(3)), float(m.group(4))
        print("    rank 0 busy %.2f s of %.1f s (%.2f %%), %.0f grasps/s while writing" % (busy, wall, 100 * busy / wall, rate))
print()
for c in "abcd":
    db = "%s/%s.db" % (out, c)
    if not os.path.exists(db): continue
    print("DB %s: %d bytes (+wal), %.0f bytes/grasp" % (c, size(db), size(db) / G))
# One thread's time split: setup per object (load, medial axis, candidates, closing cache ...) vs
# attempts, from run (b) (one planning rank, 1 thread: its per-object lines and the DB's per-object
# stats); and the balance of the two shards (summed object times, 1 thread each).
def objtimes(files):
    r = {}
    for f in files:
        for l in open("%s/%s" % (out, f)):
            m = re.match(r"planned (\d+) grasps for (\S+) into .* in ([\d.]+) s; (\S+)", l)
            if m: r[m.group(2)] = (int(m.group(1)), float(m.group(3)), m.group(4).rstrip(":"))
    return r
secs = objtimes(["b.out"])
walls = {}
con = sqlite3.connect("%s/b.db" % out)
for name, ex in con.execute("SELECT o.name, s.extra FROM objects o JOIN run_object_stats s ON s.object_id = o.id"):
    walls[name] = json.loads(ex).get("wall_time_s", 0.0)
obj_s = sum(v[1] for v in secs.values()); att_s = sum(walls.values())
status = {}
for v in secs.values(): status[v[2]] = status.get(v[2], 0) + 1
print()
for k in (1, 2):
    t = objtimes(["shard%d.out" % k])
    print("shard %d/2: %d objects, %d grasps, summed object time %.1f s (1 thread)" % (k, len(t), sum(v[0] for v in t.values()), sum(v[1] for v in t.values())))
print("run (b), rank 1, 1 thread: %d objects %s, sum of object times %.1f s = setup %.1f s (%.2f s/object) + attempts %.1f s (%.1f ms/grasp)" % (
    len(secs), status, obj_s, obj_s - att_s, (obj_s - att_s) / max(len(secs), 1), att_s, 1e3 * att_s / G))
groups = {}
for n, v in secs.items():
    g = re.sub(r"_(x[\d.]+|\d\d)$", "", n)
    a = groups.setdefault(g, [0, 0, 0.0, 0.0]); a[0] += 1; a[1] += v[0]; a[2] += v[1]; a[3] += walls.get(n, 0)
print("| base | objects | grasps | object s (1 thread) | setup s/object | attempts ms/grasp |")
print("|---|---|---|---|---|---|")
for g, a in sorted(groups.items()):
    print("| %s | %d | %d | %.1f | %.2f | %.1f |" % (g, a[0], a[1], a[2], (a[2] - a[3]) / a[0], 1e3 * a[3] / max(a[1], 1)))
if long_ > 0:
    print()
    print("process start = process wall - object time (robot, arms map load); setup = object time - attempts' wall;")
    print("DB bytes/grasp (marginal) = (DB size at %d grasps - at %d) / difference in grasps" % (long_, grasps))
    print("| object (1 thread) | grasps | process wall s | process start s | setup s | attempts ms/grasp | DB bytes | DB bytes/grasp (marginal) | status |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n in ("box", "vase", "ycb_006_mustard_bottle"):
        prev = None
        for g in (grasps, long_):
            name = "long_%s_%d" % (n, g)
            w = tm(name)[0]
            l = open("%s/%s.out" % (out, name)).readline()
            m = re.match(r"planned (\d+) grasps for \S+ into .* in ([\d.]+) s; (.*)", l)
            con = sqlite3.connect("%s/%s.db" % (out, name))
            ex = json.loads(con.execute("SELECT extra FROM run_object_stats").fetchone()[0])
            got, osec = int(m.group(1)), float(m.group(2))
            sz = size("%s/%s.db" % (out, name))
            marg = "-" if prev is None or got == prev[0] else "%.0f" % ((sz - prev[1]) / (got - prev[0]))
            prev = (got, sz)
            print("| %s | %d | %.1f | %.1f | %.2f | %.1f | %d | %s | %s |" % (n, got, w, w - osec, osec - ex["wall_time_s"],
                  1e3 * ex["wall_time_s"] / max(got, 1), sz, marg, m.group(3).strip()))
PY
say "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
same=yes
for c in b c d; do cmp -s <(tail -1 "$out/a.digest") <(tail -1 "$out/$c.digest") || same=no; done
[ "$same" = yes ] || { echo "distributed.sh: the four databases differ" >&2; exit 1; }
