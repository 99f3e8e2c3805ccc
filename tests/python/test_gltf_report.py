"""`bigrasp render --gltf` and `db report --html`'s 3D view: every GLB passes the Khronos glTF
validator (npm gltf-validator) and a structural check here (header, chunks, accessors against the
BIN data, the scene against the database); the report page, opened from file:// in headless Chromium
(playwright-core), loads without console errors, draws a non-blank canvas, and clicking a grasp in
the table changes the view (screenshots compared). The npm tools come from tests/web (scripts/test.sh
installs them with npm ci)."""

import json
import os
import struct
import subprocess

import numpy as np
import pytest

import bigrasp
from conftest import ROBOT, SOURCE_DIR, cli_error, run_cli

WEB = os.path.join(SOURCE_DIR, "tests", "web")
HAVE_NODE_TOOLS = os.path.isdir(os.path.join(WEB, "node_modules", "gltf-validator"))


def parse_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert magic == 0x46546C67 and version == 2 and length == len(data)
    jlen, jtype = struct.unpack_from("<II", data, 12)
    assert jtype == 0x4E4F534A and jlen % 4 == 0
    doc = json.loads(data[20:20 + jlen])
    at = 20 + jlen
    blen, btype = struct.unpack_from("<II", data, at)
    assert btype == 0x004E4942 and at + 8 + blen == len(data)
    return doc, data[at + 8:at + 8 + blen]


def check_structure(doc, bin_):
    assert doc["asset"]["version"] == "2.0"
    assert doc["buffers"][0]["byteLength"] <= len(bin_)
    for acc in doc["accessors"]:
        view = doc["bufferViews"][acc["bufferView"]]
        assert acc["componentType"] == 5126 and acc["type"] == "VEC3"
        assert acc["count"] * 12 <= view["byteLength"]
        assert view["byteOffset"] + view["byteLength"] <= len(bin_)
        values = np.frombuffer(bin_, dtype="<f4", count=3 * acc["count"], offset=view["byteOffset"]).reshape(-1, 3)
        assert np.isfinite(values).all()
        if "min" in acc:  # POSITION: min / max are the data's
            np.testing.assert_array_equal(values.min(axis=0), np.array(acc["min"], dtype=np.float32))
            np.testing.assert_array_equal(values.max(axis=0), np.array(acc["max"], dtype=np.float32))
    for m in doc["meshes"]:
        for p in m["primitives"]:
            assert p["attributes"]["POSITION"] < len(doc["accessors"]) and p["material"] < len(doc["materials"])
    # A tree: every node but the root has exactly one parent.
    parents = {}
    for i, n in enumerate(doc["nodes"]):
        for c in n.get("children", []):
            assert c not in parents
            parents[c] = i
    assert set(parents) == set(range(1, len(doc["nodes"])))


def validate(paths):
    r = subprocess.run(["node", os.path.join(WEB, "validate_gltf.js"), *paths], capture_output=True, text=True)
    reports = [json.loads(l) for l in r.stdout.splitlines() if l.startswith("{")]
    assert len(reports) == len(paths), r.stdout + r.stderr
    return reports


@pytest.mark.parametrize("links", ["hands", "arms", "robot"])
def test_render_gltf(fixtures, scratch, links):
    glb = os.path.join(scratch, f"vase_{links}.glb")
    out = run_cli("render", "--db", fixtures["db"], "--robot", ROBOT, "--object", "vase", "--gltf", glb, "--links", links)
    assert "(6 grasps" in out.stdout
    doc, bin_ = parse_glb(glb)
    check_structure(doc, bin_)
    g = bigrasp.Database(fixtures["db"]).grasps(object="vase")
    groups = [n for n in doc["nodes"] if "extras" in n]
    # The grasps, best epsilon first, each group's contact spheres at the stored contacts.
    order = np.argsort(-g.epsilon, kind="stable")
    assert [n["extras"]["grasp_id"] for n in groups] == g.id[order].tolist()
    for n in groups:
        row = g.row(n["extras"]["grasp_id"])
        assert n["extras"]["epsilon"] == g.epsilon[row]
        spheres = [doc["nodes"][c] for c in n["children"] if doc["nodes"][c]["name"].startswith("contact ")]
        s = g.contacts.of(row)
        assert len(spheres) == s.stop - s.start
        for node, p in zip(spheres, g.contacts.p_O[s]):
            np.testing.assert_allclose(node["matrix"][12:15], p, atol=1e-7)
    robot = bigrasp.Robot(ROBOT)
    names = {doc["nodes"][c]["name"] for c in groups[0]["children"]}
    hand = set(robot.hand_links("left") + robot.hand_links("right"))
    if links == "hands":
        assert names - hand == {n for n in names if n.startswith(("contact ", "normal "))}
    else:
        assert len(names - hand) > len([n for n in names if n.startswith(("contact ", "normal "))])
    if HAVE_NODE_TOOLS:
        (report,) = validate([glb])
        assert report["errors"] == 0, report
        assert report["warnings"] == 0, report
    else:
        pytest.skip(f"gltf-validator not installed in {WEB}/node_modules (scripts/test.sh runs npm ci there); "
                    "the structural check passed")


def test_render_gltf_errors(fixtures, scratch):
    assert cli_error("render", "--db", fixtures["db"], "--robot", ROBOT) == "render: give --png FILE and/or --gltf FILE.glb"
    assert cli_error("render", "--db", fixtures["db"], "--robot", ROBOT, "--gltf", os.path.join(scratch, "x.glb"),
                     "--links", "fingers") == "render: --links 'fingers': expected hands, arms or robot"


def pixels(path):
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)


@pytest.mark.skipif(not HAVE_NODE_TOOLS, reason="playwright-core not installed in tests/web (scripts/test.sh)")
def test_report_3d_view_in_chromium(fixtures, scratch):
    html = os.path.join(scratch, "report")
    out = run_cli("db", "report", fixtures["db"], "--html", html, "--robot", ROBOT).stdout
    assert "2 3D scenes" in out
    for f in ("three.min.js", "GLTFLoader.js", "OrbitControls.js", "report_viewer.js", "vase_3d.glb.js", "box_3d.glb.js"):
        assert os.path.isfile(os.path.join(html, f)), f
    page = open(os.path.join(html, "index.html")).read()
    assert "http://" not in page and "https://" not in page  # nothing from the network
    r = subprocess.run(["node", os.path.join(WEB, "report_3d.js"), html, scratch], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["consoleErrors"] == [] and s["pageErrors"] == [] and s["error"] is None, s
    g = bigrasp.Database(fixtures["db"]).grasps(object="vase")
    order = np.argsort(-g.epsilon, kind="stable")
    assert s["object"] == "vase" and s["grasps"] == g.id[order].tolist()
    assert s["shown"] == s["grasps"][0] and s["shownAfter"] == s["clicked"] == s["grasps"][1]
    before, after = pixels(s["before"]), pixels(s["after"])
    background = before[2, 2]
    drawn = (np.abs(before - background).sum(axis=2) > 30).mean()
    assert drawn > 0.05, f"the canvas is nearly blank ({drawn:.3f} of the pixels drawn)"
    changed = (np.abs(before - after).sum(axis=2) > 30).mean()
    assert changed > 0.002, f"clicking grasp {s['clicked']} changed {changed:.4f} of the pixels"


def test_every_report_glb_validates(fixtures, scratch):
    """The GLBs inside the report's .glb.js files pass the validator too."""
    import base64
    import re
    html = os.path.join(scratch, "report")
    run_cli("db", "report", fixtures["db"], "--html", html, "--robot", ROBOT)
    paths = []
    for stem in ("vase_3d", "box_3d"):
        text = open(os.path.join(html, stem + ".glb.js")).read()
        b64 = re.search(r'\] = "([A-Za-z0-9+/=]+)";', text).group(1)
        path = os.path.join(scratch, stem + ".glb")
        open(path, "wb").write(base64.b64decode(b64))
        doc, bin_ = parse_glb(path)
        check_structure(doc, bin_)
        paths.append(path)
    if not HAVE_NODE_TOOLS:
        pytest.skip("gltf-validator not installed (scripts/test.sh); the structural check passed")
    for report in validate(paths):
        assert report["errors"] == 0, report
