"""Times bigrasp.Database.grasps on a large database (bench/python/python.page.sh).

Usage: load_arrays.py DB OUT.json
"""

import json
import resource
import sqlite3
import statistics
import sys
import time

import numpy as np

import bigrasp

path, out = sys.argv[1], sys.argv[2]


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def timed(label, fn, repeats):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    n_contacts = len(result.contacts) if result.contacts is not None else 0
    print(f"{label}: {len(result)} grasps, median {statistics.median(times):.3f} s", file=sys.stderr)
    return {"call": label, "grasps": len(result), "contacts": n_contacts, "repeats": repeats,
            "median_s": statistics.median(times), "min_s": min(times), "rss_mib": peak_rss_mib()}, result


db = bigrasp.Database(path)
info = db.info()
objects = db.objects
name = objects[len(objects) // 2].name
calls = []
c, g = timed(f"db.grasps(object='{name}')", lambda: db.grasps(object=name), 10)
calls.append(c)
c, _ = timed(f"db.grasps(object='{name}', contacts=False)", lambda: db.grasps(object=name, contacts=False), 10)
calls.append(c)
c, _ = timed("db.grasps(contacts=False)", lambda: db.grasps(contacts=False), 3)
calls.append(c)
c, every = timed("db.grasps()", lambda: db.grasps(), 3)
calls.append(c)
assert len(every) == info["grasps"]

# The same object's rows through Python's sqlite3: fetch only, then with the joints decoded.
con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
oid = db._db.find_object(name)["id"]
q = "SELECT * FROM grasps WHERE object_id = ? ORDER BY run_id, object_id, attempt"
t0 = time.perf_counter()
rows = con.execute(q, (oid,)).fetchall()
fetch_s = time.perf_counter() - t0
t0 = time.perf_counter()
rows = con.execute(q, (oid,)).fetchall()
joints = np.stack([np.frombuffer(r[25], dtype="<f8") for r in rows])
decode_s = time.perf_counter() - t0
np.testing.assert_array_equal(joints, g.joints)  # the module's arrays are these bytes

json.dump({"grasps": info["grasps"], "objects": info["objects"], "per_object": len(g), "contacts": info["contacts"],
           "joints": len(g.joint_names), "calls": calls, "sqlite3_fetch_s": fetch_s, "sqlite3_decode_s": decode_s},
          open(out, "w"), indent=1)
