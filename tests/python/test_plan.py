"""bigrasp.plan: the CLI's run (same digest), progress events, threads, and Ctrl-C during a plan
(KeyboardInterrupt, objects 'interrupted', a rerun resumes to the uninterrupted database)."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import bigrasp
from conftest import BOX, ROBOT, VASE, run_cli


def digest(db):
    return run_cli("db", "digest", db).stdout.strip()


def test_plan_equals_the_cli_and_reports_progress(scratch):
    py_db, cli_db = os.path.join(scratch, "py.db"), os.path.join(scratch, "cli.db")
    events = []
    s = bigrasp.plan(ROBOT, VASE, py_db, grasps=3, threads=2, seed=5, reach=False, progress=events.append)
    assert (s.done, s.grasps, s.objects) == (1, 3, 1)
    assert s.results[0]["name"] == "vase" and s.results[0]["outcome"] == "done"
    assert s.results[0]["table_one"].startswith("table I:")
    assert [e["kind"] for e in events].count("object") == 1
    assert events[-1]["result"]["grasps"] == 3
    run_cli("plan", "--robot", ROBOT, "--object", VASE, "--grasps", 3, "--threads", 1, "--seed", 5, "--no-reach",
            "--db", cli_db, "--quiet")
    assert digest(py_db) == digest(cli_db)  # the same run: robot, seed, options; any thread count
    # A rerun has nothing left to plan and stores nothing new.
    again = bigrasp.plan(ROBOT, VASE, py_db, grasps=3, threads=2, seed=5, reach=False)
    assert again.done == 1 and again.grasps == 3
    assert digest(py_db) == digest(cli_db)
    assert repr(again).startswith("<bigrasp.PlanSummary: 1 object: 1 done, ")


def test_plan_a_list_of_meshes_as_a_library(scratch):
    db = os.path.join(scratch, "lib.db")
    s = bigrasp.plan(ROBOT, [VASE, BOX], db, grasps=2, threads=2, seed=2, reach=False)
    assert (s.done, s.objects, s.grasps) == (2, 2, 4)
    assert bigrasp.Database(db).statuses == {"vase": "done", "box": "done"}


def test_a_raising_callback_stops_the_plan(scratch):
    db = os.path.join(scratch, "cb.db")

    def cb(event):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        bigrasp.plan(ROBOT, VASE, db, grasps=50, threads=2, reach=False, progress=cb)


SCRIPT = textwrap.dedent("""
    import sys, bigrasp
    robot, objects, db, grasps = sys.argv[1], sys.argv[2].split(","), sys.argv[3], int(sys.argv[4])
    def progress(event):
        print(event["kind"], event["line"], flush=True)
    try:
        s = bigrasp.plan(robot, objects, db, grasps=grasps, threads=2, seed=4, reach=False, progress=progress)
        print("SUMMARY", s.done, s.interrupted, s.not_started, s.grasps, flush=True)
    except KeyboardInterrupt:
        print("INTERRUPTED", flush=True)
        sys.exit(130)
""")


def test_ctrl_c_interrupts_and_a_rerun_resumes(scratch):
    db, ref = os.path.join(scratch, "int.db"), os.path.join(scratch, "ref.db")
    script = os.path.join(scratch, "plan_script.py")
    with open(script, "w") as f:
        f.write(SCRIPT)
    args = [sys.executable, script, ROBOT, f"{VASE},{BOX}", db, "60"]
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ)
    # Ctrl-C once the first object's attempts start ("planning vase: from attempt 0, ...").
    seen = []
    t0 = time.time()
    for line in p.stdout:
        seen.append(line)
        if line.startswith("info planning") or line.startswith("progress"):
            p.send_signal(signal.SIGINT)
            break
        assert time.time() - t0 < 300, "no progress line"
    out, err = p.communicate(timeout=300)
    seen.append(out)
    text = "".join(seen)
    assert p.returncode == 130, text + err
    assert "INTERRUPTED" in text
    statuses = bigrasp.Database(db).statuses
    assert statuses.get("vase") == "interrupted", statuses
    assert "box" not in statuses or statuses["box"] in ("interrupted", "pending")
    done_before = len(bigrasp.Database(db).grasps())
    assert done_before < 120
    # The rerun resumes: both objects done, no duplicate, and the database is the uninterrupted one.
    r = subprocess.run(args, capture_output=True, text=True, env=os.environ, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "SUMMARY 2 0 0 120" in r.stdout
    bigrasp.plan(ROBOT, [VASE, BOX], ref, grasps=60, threads=1, seed=4, reach=False)
    assert digest(db) == digest(ref)
    assert bigrasp.Database(db).verify() == []


MAP_SCRIPT = textwrap.dedent("""
    import sys, bigrasp
    robot, obj, db = sys.argv[1], sys.argv[2], sys.argv[3]
    def progress(event):
        print(event["kind"], event["line"], flush=True)
    try:
        bigrasp.plan(robot, obj, db, grasps=5, threads=2, map_samples=2000000000, progress=progress)
        print("FINISHED", flush=True)
    except KeyboardInterrupt:
        print("INTERRUPTED", flush=True)
        sys.exit(130)
""")


def test_ctrl_c_stops_the_arms_map_build(scratch):
    db = os.path.join(scratch, "map.db")
    script = os.path.join(scratch, "map_script.py")
    with open(script, "w") as f:
        f.write(MAP_SCRIPT)
    p = subprocess.Popen([sys.executable, script, ROBOT, VASE, db], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=os.environ)
    for line in p.stdout:
        if "building the arms reachability map" in line:
            break
    time.sleep(1.0)  # well into the build (2 G samples: minutes)
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert time.time() - t0 < 10, "the build did not stop promptly"
    assert p.returncode == 130 and "INTERRUPTED" in out, out + err  # the worker joined: the build stopped
    # Nothing was planned: no object row (the database may exist, empty of grasps).
    if os.path.exists(db):
        assert bigrasp.Database(db).info()["grasps"] == 0
    # The CLI's plan stops the same way (exit 130, one line).
    from conftest import CLI
    p = subprocess.Popen([CLI, "plan", "--robot", ROBOT, "--object", VASE, "--grasps", "5", "--db", db, "--map-samples",
                          "2000000000"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in p.stderr:
        if "building the arms reachability map" in line:
            break
    time.sleep(1.0)
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert time.time() - t0 < 10 and p.returncode == 130, out + err
    assert "plan: interrupted while building the arms reachability map; nothing planned" in out, out + err
