"""The exception classes: hierarchy, and the CLI's one-line message for each kind of bad input."""

import os

import pytest

import bigrasp
from conftest import ROBOT, VASE, cli_error


def test_hierarchy():
    for cls in (bigrasp.DatabaseError, bigrasp.RobotError, bigrasp.MeshError, bigrasp.ReachMapError,
                bigrasp.QueryError, bigrasp.PlanError, bigrasp.ArgumentError, bigrasp.InternalError):
        assert issubclass(cls, bigrasp.Error), cls
    assert issubclass(bigrasp.Error, RuntimeError)
    assert issubclass(bigrasp.StorageError, bigrasp.DatabaseError)
    assert issubclass(bigrasp.ArgumentError, ValueError)
    assert bigrasp.Error.__module__ == "bigrasp" and bigrasp.Error.__doc__


def test_reach_map_errors(scratch):
    robot = bigrasp.Robot(ROBOT)
    missing = os.path.join(scratch, "none.reach")
    with pytest.raises(bigrasp.ReachMapError) as e:
        bigrasp.ReachMap(missing, robot)
    assert str(e.value).startswith(f"load reach map '{missing}'")
    junk = os.path.join(scratch, "junk.reach")
    with open(junk, "wb") as f:
        f.write(b"\0" * 64)
    with pytest.raises(bigrasp.ReachMapError) as e:
        bigrasp.ReachMap(junk, robot)
    assert str(e.value) == cli_error("reach", "info", junk)
    with pytest.raises(bigrasp.ReachMapError, match="unknown chain 'legs'"):
        bigrasp.ReachMap(junk, robot, "legs")


def test_plan_errors_match_the_cli(scratch):
    db = os.path.join(scratch, "p.db")
    missing = os.path.join(scratch, "none.obj")
    with pytest.raises(bigrasp.MeshError) as e:
        bigrasp.plan(ROBOT, missing, db, grasps=1, reach=False)
    assert str(e.value) == cli_error("plan", "--robot", ROBOT, "--object", missing, "--db", db, "--no-reach")
    broken = os.path.join(scratch, "broken.obj")
    with open(broken, "w") as f:
        f.write("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(bigrasp.MeshError) as e:
        bigrasp.plan(ROBOT, broken, db, grasps=1, reach=False)
    assert str(e.value) == cli_error("plan", "--robot", ROBOT, "--object", broken, "--db", db, "--no-reach")
    with pytest.raises(bigrasp.PlanError) as e:
        bigrasp.plan(ROBOT, os.path.join(scratch, "nolib"), db, grasps=1, reach=False)
    assert str(e.value) == cli_error("plan", "--robot", ROBOT, "--objects", os.path.join(scratch, "nolib"), "--db", db,
                                     "--no-reach")
    with pytest.raises(bigrasp.ArgumentError, match="grasps must be >= 1"):
        bigrasp.plan(ROBOT, VASE, db, grasps=0)
    with pytest.raises(bigrasp.ArgumentError, match="progress must be callable"):
        bigrasp.plan(ROBOT, VASE, db, grasps=1, progress=3)
    with pytest.raises(bigrasp.RobotError):
        bigrasp.plan(os.path.join(scratch, "no_robot.json"), VASE, db, grasps=1, reach=False)
    # Nothing was planned by the failing calls but the database may have been created: still sound.
    if os.path.exists(db):
        assert bigrasp.Database(db).verify() == []
