"""Tables of bench/library/library.sh from its OUT directory (python3 stdlib only).

Usage: python3 bench/library/library_tables.py OUT GRASPS
Reads OUT/{full,shards,merge,nopalm}.time (GNU time "wall user sys"), OUT/*.db (objects, grasps,
run_object_stats.extra: setup_s, triangles, wall_time_s), OUT/kinds.json and OUT/*.digest.
"""
import json
import os
import sqlite3
import statistics
import sys

out, grasps_asked = sys.argv[1], int(sys.argv[2])
kinds = json.load(open(os.path.join(out, "kinds.json")))


def tm(name):
    p = os.path.join(out, name + ".time")
    return [float(x) for x in open(p).read().split()] if os.path.exists(p) else None


def size(db):
    return sum(os.path.getsize(db + s) for s in ("", "-wal") if os.path.exists(db + s))


def read_db(name):
    db = os.path.join(out, name + ".db")
    if not os.path.exists(db):
        return None
    con = sqlite3.connect("file:%s?mode=ro" % db, uri=True)
    objs = {}
    for oid, oname, status in con.execute("SELECT id, name, status FROM objects"):
        objs[oid] = {"name": oname, "status": status, "grasps": 0, "setup": {}, "wall": 0.0, "plan": 0.0,
                     "triangles": None}
    for oid, n in con.execute("SELECT object_id, COUNT(*) FROM grasps GROUP BY object_id"):
        objs[oid]["grasps"] = n
    for oid, plan_s, extra in con.execute("SELECT object_id, planning_time_s, extra FROM run_object_stats"):
        e = json.loads(extra) if extra else {}
        o = objs[oid]
        o["plan"] += plan_s or 0.0
        o["wall"] += e.get("wall_time_s", 0.0)
        o["triangles"] = e.get("triangles", o["triangles"])
        for k, v in e.get("setup_s", {}).items():
            o["setup"][k] = o["setup"].get(k, 0.0) + v
    return {"path": db, "objects": list(objs.values()), "bytes": size(db)}


def pct(xs, q):
    xs = sorted(xs)
    return xs[min(int(q * len(xs)), len(xs) - 1)] if xs else float("nan")


runs = [("full", "one process, 2 threads, default options (palm candidates on)", "full"),
        ("shards", "2 shards at once, 1 thread each, then db merge", "shards"),
        ("nopalm", "one process, 2 threads, --no-palm", "nopalm")]
dbs = {key: read_db(key) for key, _, _ in runs}
full = dbs["full"]
print("## Runs")
print()
print("| run | objects (done / exhausted / failed) | grasps | wall s | user s | sys s | grasps/s (wall) | CPU ms/grasp | file MB | bytes/grasp |")
print("|---|---|---|---|---|---|---|---|---|---|")
for key, label, tname in runs:
    d, t = dbs[key], tm(tname)
    if d is None or t is None:
        continue
    w, u, s = t
    note = ""
    if key == "shards":
        mt = tm("merge")
        if mt:
            note = " (merge %.1f s wall, included)" % mt[0]
            w, u, s = w + mt[0], u + mt[1], s + mt[2]
    st = {}
    for o in d["objects"]:
        st[o["status"]] = st.get(o["status"], 0) + 1
    g = sum(o["grasps"] for o in d["objects"])
    print("| %s: %s%s | %d (%d / %d / %d) | %d | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f | %.0f |" % (
        key, label, note, len(d["objects"]), st.get("done", 0), st.get("exhausted", 0), st.get("failed", 0), g, w, u, s,
        g / w, 1e3 * (u + s) / max(g, 1), d["bytes"] / 1e6, d["bytes"] / max(g, 1)))
for c in ("full", "shards"):
    p = os.path.join(out, c + ".digest")
    if os.path.exists(p):
        print()
        print("`db digest %s.db`: `%s`" % (c, open(p).read().strip().splitlines()[-1]))
if full is None:
    sys.exit(0)

objs = full["objects"]
setup_total = sum(sum(o["setup"].values()) for o in objs)
wall_total = sum(o["wall"] for o in objs)
tf = tm("full")
print()
print("## Where the time goes (run full)")
print()
print("Objects are planned one after another; each object's setup (hash, load, repair, medial axis, candidates, "
      "palm candidates, the planner context: closing object, colliders, open-hand placement of every candidate) "
      "then its attempts on %d threads." % 2)
print()
print("| part | wall s | share of the run's wall |")
print("|---|---|---|")
if tf:
    for label, v in (("per-object setup (sum of extra.setup_s)", setup_total),
                     ("attempts (sum of extra.wall_time_s)", wall_total),
                     ("the rest: process start (robot, arms map), object bookkeeping, database", tf[0] - setup_total - wall_total)):
        print("| %s | %.1f | %.1f %% |" % (label, v, 100 * v / tf[0]))


def base(name):  # a real mesh's objects are named MESH_s<scale>
    return name.rsplit("_s", 1)[0]


def cls(o):
    k = kinds.get(o["name"], "?")
    if k == "real":
        return "`%s`" % base(o["name"])
    return "generated %s" % k


groups = {}
for o in objs:
    groups.setdefault(cls(o), []).append(o)
phases = []
for o in objs:
    for k in o["setup"]:
        if k not in phases:
            phases.append(k)
# the phases that matter: the ones with >= 1 % of the setup total
tot = {k: sum(o["setup"].get(k, 0.0) for o in objs) for k in phases}
main = [k for k in phases if tot[k] >= 0.01 * setup_total]
print()
print("## Per-object setup profile (run full)")
print()
print("Wall seconds per object, mean over the class; phases below 1 % of all setup time are summed in 'other'.")
print()
print("| class | objects | triangles (mean) | setup s mean | median | p90 | " + " | ".join(main) + " | other |")
print("|---|---|---|---|---|---|" + "---|" * (len(main) + 1))
for g in sorted(groups):
    os_ = groups[g]
    s = [sum(o["setup"].values()) for o in os_]
    cells = ["%.3f" % statistics.mean(o["setup"].get(k, 0.0) for o in os_) for k in main]
    other = statistics.mean(sum(v for k, v in o["setup"].items() if k not in main) for o in os_)
    print("| %s | %d | %.0f | %.3f | %.3f | %.3f | %s | %.3f |" % (
        g, len(os_), statistics.mean(o["triangles"] or 0 for o in os_), statistics.mean(s), statistics.median(s),
        pct(s, 0.9), " | ".join(cells), other))
print()
print("All phases, summed over the library (s): " + ", ".join("%s %.1f" % (k, tot[k]) for k in phases))

scans = [sum(o["setup"].values()) for o in objs if kinds.get(o["name"]) == "scan"]
big = [sum(o["setup"].values()) for o in objs if o["name"].startswith("ycb_")]
print()
print("Targets (issue 31, item 5): setup <= 0.3 s per 800-triangle scan: the %d generated scans (832 triangles) "
      "take %.3f s mean, %.3f s p90; <= 1 s per 16 k-triangle scan: the %d objects of the two YCB scans (16 k "
      "triangles each) take %.3f s mean, %.3f s p90." % (
          len(scans), statistics.mean(scans) if scans else float("nan"), pct(scans, 0.9), len(big),
          statistics.mean(big) if big else float("nan"), pct(big, 0.9)))

# --- projection ------------------------------------------------------------------------------------
if tf:
    G = sum(o["grasps"] for o in objs)
    n = len(objs)
    cores = 2
    core_s = tf[0] * cores  # what the run held: 2 cores for its wall time
    setup_core = setup_total * cores  # setup ran with both cores held (mostly one busy)
    attempt_core = wall_total * cores
    other_core = core_s - setup_core - attempt_core
    per_obj = (setup_core + other_core) / n
    per_grasp = attempt_core / max(G, 1)
    P_obj, P_g, P_cores = 6000, 1500, 64
    proj = (P_obj * per_obj + P_obj * P_g * per_grasp) / P_cores
    # If each object's setup kept one core busy and the other did attempts (setup overlapped).
    per_obj_1 = (setup_total + (tf[0] - setup_total - wall_total)) / n
    proj_1 = (P_obj * per_obj_1 + P_obj * P_g * per_grasp) / P_cores
    print()
    print("## Projection: 6000 objects x 1500 grasps on 64 cores")
    print()
    print("From run full's core-seconds (wall x 2 cores held): %.2f core-s per object outside the attempts "
          "(setup and bookkeeping), %.1f core-ms per stored grasp in the attempts (at %d grasps per object)." % (
              per_obj, 1e3 * per_grasp, grasps_asked))
    print()
    print("| model | 6000 x 1500 on 64 cores |")
    print("|---|---|")
    print("| core-seconds held (setup on one core of two, as now) | %.2f h |" % (proj / 3600))
    print("| setup on one core while the other plans (not built yet) | %.2f h |" % (proj_1 / 3600))
    print()
    print("Per-grasp cost at 1500 grasps per object is extrapolated from %d; the writer (one rank, >= 100 k inserts "
          "per CPU second, docs/bench/db.md) stores 9 M grasps in ~90 s, not a limit." % grasps_asked)
