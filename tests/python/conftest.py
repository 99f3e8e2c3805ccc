"""Fixtures of the Python module's tests (tests/python/, run by ctest: tests/python/CMakeLists.txt).

The databases and maps the tests read are made once per build by the CLI (build/bigrasp) in
TEST_TMPDIR/python_fixtures/, under a file lock: ctest runs the test files as parallel processes.
"""

import fcntl
import json
import os
import subprocess

import pytest

BINARY_DIR = os.environ.get("BIGRASP_BINARY_DIR", "build")
SOURCE_DIR = os.environ.get("BIGRASP_SOURCE_DIR", ".")
SHARED_DATA = os.environ.get("BIGRASP_SHARED_DATA", os.path.join(SOURCE_DIR, "..", "shared", "data"))
TMP = os.environ.get("TEST_TMPDIR", "/tmp")
CLI = os.path.join(BINARY_DIR, "bigrasp")
ROBOT = os.path.join(SOURCE_DIR, "data", "robots", "armar3", "armar3.json")
VASE = os.path.join(SOURCE_DIR, "data", "objects", "vase.obj")
BOX = os.path.join(SOURCE_DIR, "data", "objects", "box.obj")


def run_cli(*args, check=True):
    """Runs build/bigrasp; returns the CompletedProcess (text)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"bigrasp {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


def rpy_of(R):
    """Roll, pitch, yaw of a rotation (R = Rz(yaw) Ry(pitch) Rx(roll)): the CLI's pose text."""
    import math
    return (math.atan2(R[2, 1], R[2, 2]), math.asin(-R[2, 0]), math.atan2(R[1, 0], R[0, 0]))


def pose_text(X):
    """'x y z roll pitch yaw' of a 4 x 4 pose, round-trip exact: what --object-pose reads."""
    return " ".join(f"{v:.17g}" for v in (*X[:3, 3], *rpy_of(X[:3, :3])))


def cli_error(*args):
    """The one error line the CLI prints for a failing command, without its 'bigrasp: error: ' prefix."""
    r = run_cli(*args, check=False)
    assert r.returncode != 0, r.stdout
    lines = [l for l in r.stderr.splitlines() if l.startswith("bigrasp: error: ")]
    assert len(lines) == 1, r.stderr
    return lines[0][len("bigrasp: error: "):]


def _fixture_dir():
    # Keyed by the binary's identity, so a rebuild makes new fixtures.
    st = os.stat(CLI)
    d = os.path.join(TMP, "python_fixtures", f"{st.st_mtime_ns}_{st.st_size}")
    os.makedirs(d, exist_ok=True)
    return d


def _make_fixtures(d):
    db = os.path.join(d, "grasps.db")
    base = os.path.join(d, "base.reach")
    # The vase (6 grasps) and the box (4) of the bundled robot, without the arms map (--no-reach
    # keeps every candidate the kinematics and collision checks pass: no map to build).
    for obj, n in ((VASE, 6), (BOX, 4)):
        run_cli("plan", "--robot", ROBOT, "--object", obj, "--grasps", n, "--db", db, "--threads", 2, "--seed", 3,
                "--no-reach", "--quiet")
    run_cli("reach", "build", "--robot", ROBOT, "--chain", "base", "--samples", 20000, "--cell-size", 0.1,
            "--orientation-divisions", 4, "--threads", 1, "--seed", 1, "-o", base, "--quiet")
    export = os.path.join(d, "export.json")
    with open(export, "w") as f:
        f.write(run_cli("db", "export", db, "--format", "json").stdout)
    return {"dir": d, "db": db, "base_map": base, "export": export}


@pytest.fixture(scope="session")
def fixtures():
    d = _fixture_dir()
    stamp = os.path.join(d, "ready.json")
    with open(os.path.join(d, "lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not os.path.exists(stamp):
            fx = _make_fixtures(d)
            with open(stamp, "w") as f:
                json.dump(fx, f)
        with open(stamp) as f:
            return json.load(f)


@pytest.fixture
def scratch(tmp_path_factory, request):
    """A fresh folder of this test."""
    return str(tmp_path_factory.mktemp(request.node.name[:40]))
