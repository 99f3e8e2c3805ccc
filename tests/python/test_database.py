"""bigrasp.Database: the arrays against `bigrasp db export --format json`, filters, zero copy, records,
and no leak over 1000 opens."""

import json
import os
import resource
import shutil

import numpy as np
import pytest

import bigrasp
from conftest import ROBOT, cli_error, run_cli


def quat_matrix(p):
    """4 x 4 of an exported pose {x, y, z, qw, qx, qy, qz}: the rotation of the normalised quaternion."""
    q = np.array([p["qw"], p["qx"], p["qy"], p["qz"]], dtype=float)
    w, x, y, z = q / np.linalg.norm(q)
    M = np.eye(4)
    M[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                 [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                 [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    M[:3, 3] = (p["x"], p["y"], p["z"])
    return M


def test_arrays_equal_the_json_export(fixtures):
    with open(fixtures["export"]) as f:
        ex = json.load(f)
    assert ex["grasps"], "the fixture database has grasps"
    db = bigrasp.Database(fixtures["db"])
    g = db.grasps()
    assert len(g) == len(ex["grasps"]) == 10
    names = {o["id"]: o["name"] for o in ex["objects"]}
    assert g.object_names == names
    n_contacts = 0
    for i, e in enumerate(ex["grasps"]):  # the export's order is the arrays' order: (run, object, attempt)
        assert (g.id[i], g.run_id[i], g.object_id[i], g.attempt[i]) == (e["id"], e["run_id"], e["object_id"],
                                                                        e["attempt"])
        for arr, key in ((g.X_OL, "left"), (g.X_OR, "right"), (g.X_OC, "coa")):
            np.testing.assert_allclose(arr[i], quat_matrix(e[key]), rtol=0, atol=1e-14)
        assert g.joint_map(i) == e["joints"]  # every joint, exactly
        for k in ("epsilon", "gws_volume", "manip_left", "manip_right", "cluster_volume"):
            assert getattr(g, k)[i] == e[k], k
        assert g.cluster_extents[i].tolist() == e["cluster_extents"]
        assert bigrasp.KINDS[g.left_kind[i]] == e["left_kind"] and bigrasp.KINDS[g.right_kind[i]] == e["right_kind"]
        for k in ("left_candidate", "right_candidate", "rest_pose"):
            assert getattr(g, k)[i] == (-1 if e[k] is None else e[k]), k
        s = g.contacts.of(i)
        assert s.stop - s.start == len(e["contacts"])
        for j, c in zip(range(s.start, s.stop), e["contacts"]):
            assert chr(g.contacts.hand[j]) == c["hand"]
            assert g.contacts.links[g.contacts.link[j]] == c["link"]
            # Stored as float32; the export prints the float32 value as a double: equal exactly.
            assert g.contacts.p_O[j].tolist() == c["p"]
            assert g.contacts.n_O[j].tolist() == c["n"]
        n_contacts += len(e["contacts"])
    assert len(g.contacts) == n_contacts
    assert (g.holds == -1).all() and np.isnan(g.slip_m).all()  # no physics check ran
    assert db.grasp(int(g.id[0]))["joints"] == ex["grasps"][0]["joints"]
    assert db.grasp(10**9) is None


def test_shapes_dtypes_and_zero_copy(fixtures):
    g = bigrasp.Database(fixtures["db"]).grasps(object="vase")
    n = len(g)
    assert n == 6
    assert g.X_OL.shape == (n, 4, 4) and g.X_OL.dtype == np.float64
    assert g.joints.shape == (n, len(g.joint_names))
    assert g.cluster_extents.shape == (n, 12)
    assert g.left_kind.dtype == np.int8 and g.id.dtype == np.int64
    assert g.contacts.p_O.dtype == np.float32 and g.contacts.p_O.shape == (len(g.contacts), 3)
    for a in (g.X_OL, g.joints, g.epsilon, g.contacts.p_O):
        assert a.flags["C_CONTIGUOUS"]
        assert not a.flags["OWNDATA"]  # a view of the C++ buffer (kept alive by its capsule)
    # Homogeneous transforms: orthonormal rotations, last row 0 0 0 1.
    R = g.X_OL[:, :3, :3]
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_array_equal(g.X_OL[:, 3], np.broadcast_to([0, 0, 0, 1], (n, 4)))
    assert g.joint("Elbow_L").shape == (n,)
    with pytest.raises(bigrasp.ArgumentError, match="no joint named 'nope'"):
        g.joint("nope")


def test_filters_match_the_unfiltered_arrays(fixtures):
    db = bigrasp.Database(fixtures["db"])
    every = db.grasps()
    vase = db.grasps(object="vase")
    vase_id = db._db.find_object("vase")["id"]
    np.testing.assert_array_equal(vase.id, every.id[every.object_id == vase_id])
    eps = float(np.median(every.epsilon))
    hi = db.grasps(min_epsilon=eps)
    np.testing.assert_array_equal(hi.id, every.id[every.epsilon >= eps])
    assert 0 < len(hi) < len(every)
    run = int(every.run_id[0])
    np.testing.assert_array_equal(db.grasps(run=run).id, every.id[every.run_id == run])
    no_contacts = db.grasps(contacts=False)
    assert no_contacts.contacts is None
    np.testing.assert_array_equal(no_contacts.joints, every.joints)
    with pytest.raises(bigrasp.QueryError, match="no object named 'teapot'"):
        db.grasps(object="teapot")
    # holds= without any verdict is a mistake, as `query --holds` says.
    with pytest.raises(bigrasp.DatabaseError, match="no physics verdict under protocol 'dexgraspbench'"):
        db.grasps(object="vase", holds=True)
    with pytest.raises(bigrasp.ArgumentError):
        db.grasps(holds="yes")


def test_holds_reads_the_physics_verdicts(fixtures, scratch):
    if "validate" not in run_cli("--help").stdout:
        pytest.skip("this bigrasp has no validate command")
    path = os.path.join(scratch, "v.db")
    shutil.copy(fixtures["db"], path)
    r = run_cli("validate", path, "--robot", ROBOT, "--object", "box", "--mass", "0.1", "--threads", "2", check=False)
    if "built without MuJoCo" in r.stderr:
        pytest.skip("built without MuJoCo")
    assert r.returncode == 0, r.stderr
    db = bigrasp.Database(path)
    box = db.grasps(object="box")
    verdicts = {v["grasp_id"]: v for v in db.physics(object="box", protocol="dexgraspbench")}
    assert len(verdicts) == len(box) == 4
    for i, gid in enumerate(box.id):
        v = verdicts[int(gid)]
        assert box.holds[i] == (1 if v["holds"] else 0)
        assert box.slip_m[i] == v["slip_m"] and box.slip_rad[i] == v["slip_rad"]
    held = db.grasps(object="box", holds=True)
    dropped = db.grasps(object="box", holds=False)
    np.testing.assert_array_equal(held.id, box.id[box.holds == 1])
    np.testing.assert_array_equal(dropped.id, box.id[box.holds == 0])
    assert (db.grasps(object="vase").holds == -1).all()  # the vase was not checked


def test_records_and_reprs(fixtures):
    with open(fixtures["export"]) as f:
        ex = json.load(f)
    with bigrasp.Database(fixtures["db"]) as db:
        objs = db.objects
        assert [(o.id, o.name, o.status, o.scale) for o in objs] == [
            (o["id"], o["name"], o["status"], o["scale"]) for o in ex["objects"]]
        assert {o.name: o.grasps for o in objs} == {"vase": 6, "box": 4}
        assert db.statuses == {"vase": "done", "box": "done"}
        runs = db.runs
        assert [r.id for r in runs] == [r["id"] for r in ex["runs"]]
        assert runs[0].robot == "armar3" and runs[0].seed == 3 and isinstance(runs[0].params, dict)
        assert db.robots[0]["profile"]["name"] == "armar3"
        assert db.schema_version == bigrasp.SCHEMA_VERSION
        assert db.verify() == []
        assert repr(db) == (f"<bigrasp.Database '{fixtures['db']}': schema {bigrasp.SCHEMA_VERSION}, 2 objects, "
                            f"1 run, 10 grasps, {db.info()['contacts']} contacts>")
        assert repr(db.grasps(object="vase")).startswith("<bigrasp.Grasps: 6 grasps of 1 object ('vase'), ")
        assert repr(objs[0]).startswith("<bigrasp.Object 'vase': done, 6 grasps")
        assert repr(runs[0]).startswith(f"<bigrasp.Run {runs[0].id}: robot 'armar3', seed 3")
    assert repr(db).endswith("(closed)>")
    with pytest.raises(bigrasp.DatabaseError, match="the database is closed"):
        db.grasps()


def test_bad_files_raise_the_cli_message(scratch):
    missing = os.path.join(scratch, "missing.db")
    with pytest.raises(bigrasp.DatabaseError) as e:
        bigrasp.Database(missing)
    assert str(e.value) == cli_error("db", "info", missing)
    junk = os.path.join(scratch, "junk.db")
    with open(junk, "wb") as f:
        f.write(b"this is not a database" * 100)
    with pytest.raises(bigrasp.DatabaseError) as e:
        bigrasp.Database(junk)
    assert str(e.value) == cli_error("db", "info", junk)
    assert "file is not a database" in str(e.value)


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def test_no_leak_over_1000_opens(fixtures):
    def cycle():
        db = bigrasp.Database(fixtures["db"])
        g = db.grasps()
        assert len(g) == 10
        db.close()

    for _ in range(200):  # warm up: allocator pools, SQLite's page cache, numpy
        cycle()
    before = rss_kib()
    for _ in range(1000):
        cycle()
    grown = rss_kib() - before
    # A leaked connection or array set is > 100 KiB per cycle (the page cache alone is ~ 2 MiB): 1000
    # of them would be > 100 MiB. 8 MiB allows the allocator's own growth.
    assert grown < 8 * 1024, f"RSS grew by {grown} KiB over 1000 opens"
