"""`bigrasp db export --format acronym | bimangrasp | moveit`, read back by the readers their users
have (h5py as ACRONYM's loader reads it, numpy.load, PyYAML) and checked field by field against the
database (the Python module's arrays) and the robot's kinematics."""

import math
import os

import numpy as np
import pytest

import bigrasp
from conftest import ROBOT, cli_error, run_cli

h5py = pytest.importorskip("h5py")
yaml = pytest.importorskip("yaml")


@pytest.fixture(scope="module")
def ref(fixtures):
    db = bigrasp.Database(fixtures["db"])
    return db, {o.name: db.grasps(object=o.name) for o in db.objects}


def export(fixtures, fmt, out, *extra):
    r = run_cli("db", "export", fixtures["db"], "--format", fmt, "--out", out, *extra)
    return r.stdout


def test_acronym_hdf5(fixtures, ref, scratch):
    db, grasps = ref
    out = os.path.join(scratch, "acronym")
    text = export(fixtures, "acronym", out)
    assert "vase: 6 grasps -> " in text and "box: 4 grasps -> " in text
    for name, g in grasps.items():
        path = os.path.join(out, name + ".h5")
        # ACRONYM's own load_grasps / load_mesh (acronym_tools): these keys, these calls.
        data = h5py.File(path, "r")
        T = np.array(data["grasps/transforms"])
        success = np.array(data["grasps/qualities/flex/object_in_gripper"])
        mesh_fname = data["object/file"][()].decode("utf-8")
        mesh_scale = data["object/scale"][()]
        obj = next(o for o in db.objects if o.name == name)
        assert T.shape == (len(g), 4, 4) and T.dtype == np.float64
        np.testing.assert_array_equal(T, g.X_OL)
        np.testing.assert_array_equal(data["grasps/transforms_left"], g.X_OL)
        np.testing.assert_array_equal(data["grasps/transforms_right"], g.X_OR)
        np.testing.assert_array_equal(data["grasps/center_of_arms"], g.X_OC)
        assert success.shape == (len(g),) and success.dtype == np.int64
        np.testing.assert_array_equal(success, g.holds)  # -1: not simulated
        assert mesh_fname == obj.mesh_path and mesh_scale == obj.scale
        np.testing.assert_array_equal(data["grasps/qualities/epsilon"], g.epsilon)
        np.testing.assert_array_equal(data["grasps/joints"], g.joints)
        assert [n.decode() for n in data["grasps/joint_names"]] == g.joint_names
        np.testing.assert_array_equal(data["grasps/ids"], g.id)
        np.testing.assert_array_equal(data["grasps/contacts/grasp"], g.contacts.grasp)
        np.testing.assert_array_equal(data["grasps/contacts/points"], g.contacts.p_O)
        np.testing.assert_array_equal(data["grasps/contacts/normals"], g.contacts.n_O)
        assert [n.decode() for n in data["grasps/contacts/links"]] == g.contacts.links
        assert data["object/name"][()].decode() == name
        assert "metres" in data.attrs["frames"]
    # The same database gives the same bytes (no time stamps in the file).
    again = os.path.join(scratch, "acronym2")
    export(fixtures, "acronym", again, "--object", "vase")
    assert open(os.path.join(out, "vase.h5"), "rb").read() == open(os.path.join(again, "vase.h5"), "rb").read()
    assert sorted(os.listdir(again)) == ["vase.h5"]


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def test_bimangrasp_npz(fixtures, ref, scratch):
    db, grasps = ref
    robot = bigrasp.Robot(ROBOT)
    out = os.path.join(scratch, "biman")
    export(fixtures, "bimangrasp", out, "--robot", ROBOT)
    for name, g in grasps.items():
        d = np.load(os.path.join(out, name + ".npz"))  # no allow_pickle: plain arrays only
        n = len(g)
        assert list(d["object_code"]) == [name]
        np.testing.assert_array_equal(d["grasp_id"], g.id)
        for side, X in (("left", g.X_OL), ("right", g.X_OR)):
            names = list(d[f"qpos_{side}_names"])
            q = d[f"qpos_{side}"]
            assert names[:6] == ["WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz"]
            hand = names[6:]
            assert hand and all(j.startswith(("Index_", "Middle_", "Ring_", "Pinky_", "Thumb_")) for j in hand), hand
            assert all(("_L_" in j) == (side == "left") for j in hand)
            assert q.shape == (n, len(names))
            np.testing.assert_array_equal(d[f"hand_pose_{side}"], X)
            (root,) = list(d[f"root_link_{side}"])
            assert root in robot.hand_links(side)
            for i in range(n):
                # WRJ*: the hand's root link in O, X_OG X_BG^-1 X_Broot by FK of the stored joints.
                joints = g.joint_map(i)
                X_Oroot = X[i] @ np.linalg.inv(robot.grasp_frame(joints, side)) @ robot.fk(joints, link=root)
                np.testing.assert_allclose(d[f"root_pose_{side}"][i], X_Oroot, atol=1e-12)
                np.testing.assert_allclose(q[i, :3], X_Oroot[:3, 3], atol=1e-12)
                np.testing.assert_allclose(rpy_matrix(*q[i, 3:6]), X_Oroot[:3, :3], atol=1e-12)
                assert q[i, 6:].tolist() == [joints[j] for j in hand]
        assert list(d["arm_joint_names"]) == robot.arms_chain.joint_names
        for i in range(n):
            assert d["arm_joints"][i].tolist() == [g.joint_map(i)[j] for j in robot.arms_chain.joint_names]
        np.testing.assert_array_equal(d["scale"], np.full(n, 1.0))
        np.testing.assert_array_equal(d["epsilon"], g.epsilon)
        np.testing.assert_array_equal(d["holds"], g.holds)


def test_moveit_yaml(fixtures, ref, scratch):
    db, grasps = ref
    robot = bigrasp.Robot(ROBOT)
    out = os.path.join(scratch, "moveit")
    X_BO_text = "0.1 0.6 0.9 0 0 0.3"
    export(fixtures, "moveit", out, "--robot", ROBOT, "--object-pose", X_BO_text)
    X_BO = bigrasp._pose_matrix([float(v) for v in X_BO_text.split()], "pose")
    open_q = robot.open_hands_q()
    for name, g in grasps.items():
        docs = list(yaml.safe_load_all(open(os.path.join(out, name + ".yaml"))))
        assert len(docs) == len(g)
        for i, doc in enumerate(docs):
            joints = g.joint_map(i)
            assert doc["grasp_id"] == g.id[i] and doc["object"] == name and doc["robot"] == "armar3"
            assert doc["arms"]["joint_names"] == robot.arms_chain.joint_names
            assert doc["arms"]["positions"] == [joints[j] for j in robot.arms_chain.joint_names]
            assert [e["id"] for e in doc["grasps"]] == [f"{name}_{g.id[i]}_left", f"{name}_{g.id[i]}_right"]
            for side, entry, X_OG in (("left", doc["grasps"][0], g.X_OL[i]), ("right", doc["grasps"][1], g.X_OR[i])):
                tip = entry["pre_grasp_approach"]["direction"]["header"]["frame_id"]
                assert tip in robot.link_names
                # grasp_pose: the tip link (the end effector's parent) in O, from FK of the stored joints.
                X_BG = robot.grasp_frame(joints, side)
                X_Btip = robot.fk(joints, link=tip)
                X_Otip = X_OG @ np.linalg.inv(X_BG) @ X_Btip
                gp = entry["grasp_pose"]
                assert gp["header"]["frame_id"] == name
                p = gp["pose"]["position"]
                np.testing.assert_allclose([p["x"], p["y"], p["z"]], X_Otip[:3, 3], atol=1e-12)
                o = gp["pose"]["orientation"]
                qx, qy, qz, qw = o["x"], o["y"], o["z"], o["w"]
                R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
                              [2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)],
                              [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)]])
                np.testing.assert_allclose(R, X_Otip[:3, :3], atol=1e-12)
                # Approach: the grasp frame's z in the tip frame; retreat the opposite.
                z_tip = (np.linalg.inv(X_Btip) @ X_BG)[:3, 2]
                v = entry["pre_grasp_approach"]["direction"]["vector"]
                np.testing.assert_allclose([v["x"], v["y"], v["z"]], z_tip, atol=1e-12)
                r = entry["post_grasp_retreat"]["direction"]["vector"]
                np.testing.assert_allclose([r["x"], r["y"], r["z"]], -z_tip, atol=1e-12)
                assert entry["pre_grasp_approach"]["desired_distance"] == 0.1
                assert entry["grasp_quality"] == g.epsilon[i]
                assert entry["allowed_touch_objects"] == [name]
                # Postures: the hand's joints; closed = stored, open = the profile's open hand.
                closed = entry["grasp_posture"]
                names = closed["joint_names"]
                assert names == entry["pre_grasp_posture"]["joint_names"]
                assert names and all(("_L_" in j) == (side == "left") for j in names)
                assert closed["points"][0]["positions"] == [joints[j] for j in names]
                opened = entry["pre_grasp_posture"]["points"][0]["positions"]
                for j, v in zip(names, opened):
                    if j in robot.joint_names:  # actuated (mimic joints follow them)
                        assert v == open_q[robot.joint_names.index(j)], j
                # In the base frame: X_BO X_Otip.
                gb = doc["grasp_poses_in_base"][side]
                assert gb["header"]["frame_id"] == robot.base_link
                pb = gb["pose"]["position"]
                np.testing.assert_allclose([pb["x"], pb["y"], pb["z"]], (X_BO @ X_Otip)[:3, 3], atol=1e-12)


def test_export_errors(fixtures, scratch):
    out = os.path.join(scratch, "e")
    assert cli_error("db", "export", fixtures["db"], "--format", "moveit", "--out", out) == \
        "db export: --format moveit needs --robot PROFILE (which joints are each hand's and arm's)"
    assert cli_error("db", "export", fixtures["db"], "--format", "acronym") == \
        "db export: --format acronym needs --out DIR (one file per object)"
    assert cli_error("db", "export", fixtures["db"], "--format", "acronym", "--out", out, "--object", "teapot") == \
        f"export grasp db '{fixtures['db']}': no object named 'teapot'"
    assert "--object-pose" in cli_error("db", "export", fixtures["db"], "--format", "moveit", "--out", out, "--robot",
                                        ROBOT, "--object-pose", "1 2 3")
