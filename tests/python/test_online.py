"""bigrasp.query / bigrasp.solve against `bigrasp query` / `bigrasp query --solve` on the same inputs."""

import json

import numpy as np
import pytest

import bigrasp
from conftest import ROBOT, cli_error, pose_text, run_cli


@pytest.fixture(scope="module")
def setup(fixtures):
    robot = bigrasp.Robot(ROBOT)
    base = bigrasp.ReachMap(fixtures["base_map"], robot)
    db = bigrasp.Database(fixtures["db"])
    g = db.grasps(object="vase")
    # The object pose at which the body at zero has its Center of Arms at grasp 0's stored X_OC (as
    # tests/tools/query_solve_cli_test.cc): X_BO = X_BC(0) X_OC^-1, through the 6-number text.
    X_BC0 = robot.fk(robot.zero_q(), link=robot.center_of_arms_link)
    X_BO = X_BC0 @ np.linalg.inv(g.X_OC[0])
    return robot, base, db, g, pose_text(X_BO)


def cli_query(fixtures, object_pose, *extra):
    r = run_cli("query", fixtures["db"], "--object", "vase", "--object-pose", object_pose, "--base-map",
                fixtures["base_map"], "--robot", ROBOT, "--format", "json", *extra)
    return json.loads(r.stdout)


@pytest.mark.parametrize("which", ["grasp0", "main_job"])
def test_query_equals_the_cli(fixtures, setup, which):
    robot, base, db, g, text = setup
    if which == "main_job":
        text = "0 0.55 0.9 0 0 0"  # scripts/run_main.sh's object pose
    pose = [float(v) for v in text.split()]
    cli = cli_query(fixtures, text, "--top", "0")
    r = bigrasp.query(db, robot, "vase", pose, base, top=0)
    assert [h["grasp_id"] for h in cli["hits"]] == r.grasp_id.tolist()
    assert [h["score"] for h in cli["hits"]] == r.score.tolist()
    assert [h["reachable_probes"] for h in cli["hits"]] == r.reachable_probes.tolist()
    for h, X in zip(cli["hits"], r.X_BC):
        np.testing.assert_allclose(h["X_BC"]["xyz"], X[:3, 3], atol=1e-12)
    assert cli["stats"]["object_grasps"] == r.stats["object_grasps"] == 6
    assert cli["stats"]["reachable"] == r.stats["reachable"]
    if which == "grasp0":
        assert len(r) >= 1 and 0 < r.score[0] <= 1
    assert repr(r).startswith(f"<bigrasp.QueryResult 'vase': {r.stats['reachable']} of 6 grasps reachable")
    # Paths work as well as loaded objects.
    r2 = bigrasp.query(fixtures["db"], ROBOT, "vase", pose, fixtures["base_map"], top=0)
    np.testing.assert_array_equal(r2.grasp_id, r.grasp_id)


def test_query_in_world_with_a_base_pose(fixtures, setup):
    robot, base, db, g, _ = setup
    cli = cli_query(fixtures, "0.3 0.8 0.9 0 0 0.4", "--base-pose", "0.2 0.1 0.3", "--top", "0")
    r = bigrasp.query(db, robot, "vase", [0.3, 0.8, 0.9, 0, 0, 0.4], base, base_pose=(0.2, 0.1, 0.3), top=0)
    assert [h["grasp_id"] for h in cli["hits"]] == r.grasp_id.tolist()
    assert [h["score"] for h in cli["hits"]] == pytest.approx(r.score.tolist(), rel=1e-12)


def test_solve_equals_the_cli(fixtures, setup):
    robot, base, db, g, text = setup
    gid = int(g.id[0])
    r = run_cli("query", fixtures["db"], "--object", "vase", "--object-pose", text, "--base-map",
                fixtures["base_map"], "--robot", ROBOT, "--solve", "--grasp", gid, check=False)
    cli = json.loads(r.stdout)
    s = bigrasp.solve(db, robot, "vase", [float(v) for v in text.split()], grasp=gid)
    assert s.status.value == cli["status"] == "solved"
    assert s.solved and s.collision_check == "checked" == cli["collision"]["check"]
    assert s.joints == cli["joints"]
    assert s.errors["left_position_m"] == pytest.approx(cli["errors"]["left"]["position_m"], abs=1e-15)
    # Both hands on the grasp by FK of the returned configuration (within the solve's 1 mm).
    X_BO = bigrasp._pose_matrix([float(v) for v in text.split()], "pose")
    X_BL = robot.grasp_frame(s.joints, "left")
    assert np.linalg.norm(X_BL[:3, 3] - (X_BO @ g.X_OL[0])[:3, 3]) <= 1e-3
    assert s.q.shape == (robot.num_q,)
    # grasp=None: the best grasp of the query, as --solve without --grasp.
    best = bigrasp.solve(db, robot, "vase", [float(v) for v in text.split()], base_map=base)
    top = bigrasp.query(db, robot, "vase", [float(v) for v in text.split()], base, top=1)
    assert best.grasp_id == int(top.grasp_id[0])
    assert repr(s).startswith(f"<bigrasp.Solution grasp {gid}: solved, hand errors ")


def test_online_errors_are_the_clis(fixtures, setup):
    robot, base, db, g, text = setup
    with pytest.raises(bigrasp.QueryError) as e:
        bigrasp.query(db, robot, "teapot", [0, 0.55, 0.9, 0, 0, 0], base)
    assert str(e.value) == cli_error("query", fixtures["db"], "--object", "teapot", "--object-pose", "0 0.55 0.9 0 0 0",
                                     "--base-map", fixtures["base_map"], "--robot", ROBOT)
    with pytest.raises(bigrasp.ReachMapError) as e:
        bigrasp.ReachMap(fixtures["base_map"], robot, "arms")
    assert str(e.value).endswith("is a 'base' map; expected a 'arms' map")
    with pytest.raises(bigrasp.ArgumentError, match="expected a 4 x 4 transform or 6 numbers"):
        bigrasp.query(db, robot, "vase", [0, 0, 0], base)
    with pytest.raises(bigrasp.ArgumentError, match="probes must be >= 1"):
        bigrasp.query(db, robot, "vase", [0, 0.55, 0.9, 0, 0, 0], base, probes=0)
    with pytest.raises(bigrasp.QueryError, match="no grasp 999999 of object 'vase'"):
        bigrasp.solve(db, robot, "vase", [0, 0.55, 0.9, 0, 0, 0], grasp=999999)
    with pytest.raises(bigrasp.ArgumentError, match="give grasp=ID, or base_map"):
        bigrasp.solve(db, robot, "vase", [0, 0.55, 0.9, 0, 0, 0])
