"""docs/python.md's worked example runs (on the fixture database: two objects, a small base map)."""

import os
import subprocess
import sys

import numpy as np

import bigrasp
from conftest import ROBOT, SOURCE_DIR, pose_text


def test_worked_example_runs(fixtures, scratch):
    robot = bigrasp.Robot(ROBOT)
    g = bigrasp.Database(fixtures["db"]).grasps(object="vase")
    # An object pose the small map reaches: the body at zero holds grasp 0 there (test_online.py).
    X_BO = robot.fk(robot.zero_q(), link=robot.center_of_arms_link) @ np.linalg.inv(g.X_OC[0])
    pose = pose_text(X_BO)
    png = os.path.join(scratch, "eps.png")
    r = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "docs", "examples", "python_worked_example.py"),
                        "--db", fixtures["db"], "--robot", ROBOT, "--base-map", fixtures["base_map"],
                        "--object-pose", pose, "--png", png], capture_output=True, text=True, env=os.environ)
    assert r.returncode == 0, r.stdout + r.stderr
    out = r.stdout
    assert "<bigrasp.Grasps: 10 grasps of 2 objects" in out
    assert "  vase: 6 grasps, epsilon median" in out and "  box: 4 grasps" in out
    assert "  1. grasp " in out and ": solved, hand errors" in out
    assert "arms chain (L -> C -> R):" in out and "Elbow_L" in out
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(png) > 5000
