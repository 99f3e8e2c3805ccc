"""bigrasp.Robot / bigrasp.Chain: FK against the published ARMAR-III frames the C++ tests check
(tests/kinematics/robot_model_test.cc), the stored grasps' closure and manipulabilities, the
Jacobian against finite differences, IK, and errors."""

import math

import numpy as np
import pytest

import bigrasp
from conftest import ROBOT, cli_error, rpy_of

# tests/kinematics/robot_model_test.cc: kTablePositionTol, kTableAxisTol (the table's rounding).
POS_TOL, AXIS_TOL = 6e-5, 1.5e-3


@pytest.fixture(scope="module")
def robot():
    return bigrasp.Robot(ROBOT)


def test_joints_links_and_chains(robot):
    assert robot.name == "armar3"
    assert robot.num_q == 4 + 2 * 7 + 2 * 10 == len(robot.joint_names)
    assert robot.link_names[0] == "Armar3_Base" == robot.base_link
    e = robot.joint_names.index("Elbow_L")
    assert robot.lower[e] == pytest.approx(-122.96 * math.pi / 180, abs=1e-12)
    assert robot.upper[e] == pytest.approx(55 * math.pi / 180, abs=1e-12)
    arms = robot.arms_chain
    assert arms.dof == 14 and arms.from_link == "GCP_L" and arms.to_link == "GCP_R"
    assert robot.base_chain.dof == 4 and robot.base_chain.to_link == robot.center_of_arms_link
    assert robot.arm_chain("left").dof == 7
    assert repr(robot).startswith("<bigrasp.Robot 'armar3': 38 joints, ")
    assert repr(arms) == "<bigrasp.Chain arms (L -> R): GCP_L -> GCP_R, 14 DoF>"


def test_fk_matches_the_published_frames(robot):
    X = robot.fk(robot.zero_q())
    idx = {n: i for i, n in enumerate(robot.link_names)}
    for link, p in (("Center_of_Arms", (0, 0.123, 1.375)), ("Elbow_L", (-0.3122, 0.143, 1.0756)),
                    ("Wrist_2_R", (0.3195, 0.383, 1.0775)), ("GCP_L", (-0.2898, 0.473, 1.111)),
                    ("GCP_R", (0.2898, 0.473, 1.111)), ("Thumb_R_J1", (0.2964, 0.4482, 1.1636))):
        assert np.linalg.norm(X[idx[link], :3, 3] - p) < POS_TOL, link
        np.testing.assert_array_equal(robot.fk(robot.zero_q(), link=link), X[idx[link]])
    R_gcp_l = np.array([[-0.183, 0.707, -0.683], [-0.966, 0, 0.259], [0.183, 0.707, 0.683]]).T  # columns x, y, z
    assert np.abs(X[idx["GCP_L"], :3, :3] - R_gcp_l).max() < AXIS_TOL
    # The grasp frame at the open hands (tests/kinematics/robot_profile_test.cc).
    assert np.linalg.norm(robot.grasp_frame(robot.open_hands_q(), "left")[:3, 3] - (-0.2898, 0.473, 1.111)) < 1e-4
    with pytest.raises(bigrasp.ArgumentError, match="has no link named 'Hand_Z'"):
        robot.fk(robot.zero_q(), link="Hand_Z")
    with pytest.raises(bigrasp.ArgumentError, match="expected 38 numbers"):
        robot.fk(np.zeros(5))


def test_stored_grasps_close_and_their_manipulabilities(robot, fixtures):
    g = bigrasp.Database(fixtures["db"]).grasps()
    assert g.joint_names == sorted(g.joint_names)  # the database's joint order: sorted names
    for i in range(len(g)):
        joints = g.joint_map(i)
        X_BL = robot.grasp_frame(joints, "left")
        X_BR = robot.grasp_frame(joints, "right")
        # Both hands on their grasp frames: X_BL^-1 X_BR = X_OL^-1 X_OR (the planner's IK tolerance).
        X_LR_fk = np.linalg.inv(X_BL) @ X_BR
        X_LR_db = np.linalg.inv(g.X_OL[i]) @ g.X_OR[i]
        assert np.abs(X_LR_fk[:3, 3] - X_LR_db[:3, 3]).max() < 2e-4
        assert np.abs(X_LR_fk[:3, :3] - X_LR_db[:3, :3]).max() < 2e-3
        # The stored manipulabilities are these arms' Yoshikawa indices at the stored joints.
        q = robot.configuration(joints)
        assert robot.manipulability(q, "left") == pytest.approx(g.manip_left[i], rel=1e-9)
        assert robot.manipulability(q, "right") == pytest.approx(g.manip_right[i], rel=1e-9)
        # The arms chain's FK of the stored arm joints gives the same X_LR.
        arms = robot.arms_chain
        qa = q[arms.q_indices]
        np.testing.assert_allclose(arms.forward(qa), X_LR_fk, atol=1e-12)


def test_jacobian_matches_finite_differences(robot):
    chain = robot.arm_chain("right")
    rng = np.random.default_rng(5)
    q = rng.uniform(chain.lower, chain.upper)
    J = chain.jacobian(q)
    assert J.shape == (6, chain.dof)
    h = 1e-6
    X0 = chain.forward(q)
    for k in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[k] = h
        Xp, Xm = chain.forward(q + dq), chain.forward(q - dq)
        v = (Xp[:3, 3] - Xm[:3, 3]) / (2 * h)
        dR = (Xp[:3, :3] - Xm[:3, :3]) / (2 * h) @ X0[:3, :3].T  # skew(omega)
        w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(J[:3, k], v, atol=1e-7)
        np.testing.assert_allclose(J[3:, k], w, atol=1e-7)
    assert chain.manipulability(q) == pytest.approx(math.sqrt(np.linalg.det(J @ J.T)), rel=1e-9)


def test_ik_reaches_a_pose_and_is_deterministic(robot):
    arms = robot.arms_chain
    rng = np.random.default_rng(7)
    q_true = rng.uniform(arms.lower, arms.upper)
    X = arms.forward(q_true)
    r = robot.ik_arms(X, seed=3)
    assert r["solved"] and r["status"] == "solved", r
    Xs = arms.forward(r["q"])
    assert np.linalg.norm(Xs[:3, 3] - X[:3, 3]) <= 1e-4
    assert (np.all(r["q"] >= arms.lower - 1e-12) and np.all(r["q"] <= arms.upper + 1e-12))
    again = robot.ik_arms(X, seed=3)
    np.testing.assert_array_equal(again["q"], r["q"])
    # 6 numbers (x y z roll pitch yaw) are the same target as the 4 x 4 (the CLI's pose text).
    chain = robot.arm_chain("left")
    q = rng.uniform(chain.lower, chain.upper)
    X = chain.forward(q)
    rpy = rpy_of(X[:3, :3])
    a = chain.ik(X, seed=2)
    b = chain.ik([*X[:3, 3], *rpy], seed=2)
    assert a["solved"] and b["solved"]
    np.testing.assert_allclose(a["q"], b["q"], atol=1e-6)
    unreachable = np.eye(4)
    unreachable[:3, 3] = (5, 5, 5)
    r = chain.ik(unreachable, max_iterations=200)
    assert not r["solved"] and r["status"] == "no_convergence"
    with pytest.raises(bigrasp.ArgumentError, match="not a rigid transform"):
        chain.ik(np.diag([2.0, 1, 1, 1]))


def test_bad_profiles_raise_the_cli_message(scratch):
    import os
    missing = os.path.join(scratch, "missing.json")
    with pytest.raises(bigrasp.RobotError) as e:
        bigrasp.Robot(missing)
    assert str(e.value) == cli_error("robot", "info", missing)
    bad = os.path.join(scratch, "bad.json")
    with open(bad, "w") as f:
        f.write('{"name": "x", "urdf": "nowhere.urdf"}')
    with pytest.raises(bigrasp.RobotError) as e:
        bigrasp.Robot(bad)
    assert str(e.value) == cli_error("robot", "info", bad)
