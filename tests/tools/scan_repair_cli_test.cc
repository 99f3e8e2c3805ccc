// Issue 27 through the CLI: an inward-wound copy of a box and of the YCB mustard bottle gives the
// candidates and the `db digest` of the outward mesh; a punched mesh is repaired with an `object
// info` line saying so; a mesh that stays open says why, and its object ends exhausted with that
// reason. The outward twin and the copies are written by the same writer (WriteObj), so their
// vertices are the same floats.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "geometry/primitives.h"
#include "shared_data.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kArmar3 = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";

bool Ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string Dir(const std::string& name) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string d = ::testing::TempDir() + "/scan_repair/" + t->test_suite_name() + "." + t->name() + "/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// stdout of a bigrasp run that must succeed.
std::string RunOk(const std::vector<std::string>& args, const std::string& dir, const std::string& tag) {
  const int st = test::RunBigrasp(args, dir + "/" + tag + ".out", dir + "/" + tag + ".err");
  EXPECT_TRUE(Ok(st)) << tag << ": " << test::Slurp(dir + "/" + tag + ".err");
  return test::Slurp(dir + "/" + tag + ".out");
}

// The lines of `text` that start with `prefix`.
std::string Lines(const std::string& text, const std::string& prefix) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    size_t j = text.find('\n', i);
    if (j == std::string::npos) j = text.size();
    const std::string line = text.substr(i, j - i);
    if (line.rfind(prefix, 0) == 0) out += line + "\n";
    i = j + 1;
  }
  return out;
}

// Plans `mesh` (named "obj") and returns `db digest --no-mesh-file`.
std::string PlanDigest(const std::string& mesh, const std::string& scale, const std::string& dir, const std::string& tag) {
  const std::string db = dir + "/" + tag + ".db";
  RunOk({"plan", "--robot", kArmar3, "--object", mesh, "--name", "obj", "--scale", scale, "--grasps", "4", "--seed", "5",
       "--threads", "2", "--quiet", "--map-samples", "1000000", "--db", db},
      dir, tag + "_plan");
  const std::string recheck = RunOk({"db", "recheck", db, "--robot", kArmar3}, dir, tag + "_recheck");
  EXPECT_NE(recheck.find("4 of 4 grasps pass the re-check"), std::string::npos) << recheck;
  return RunOk({"db", "digest", db, "--no-mesh-file"}, dir, tag + "_digest");
}

// info_in / info_out: lines `object info` prints for the inward copy / the outward twin.
void ExpectInwardCopyPlansLikeTheOriginal(const TriangleMesh& loaded, const std::string& scale, const std::string& dir,
                                          const std::vector<std::string>& info_in,
                                          const std::vector<std::string>& info_out) {
  const std::string out = dir + "/outward.obj", in = dir + "/inward.obj";
  WriteObj(loaded, out);
  WriteObj(ReverseWinding(loaded), in);
  const std::string ii = RunOk({"object", "info", in}, dir, "info_in");
  for (const std::string& l : info_in) EXPECT_NE(ii.find(l), std::string::npos) << "no '" << l << "' in\n" << ii;
  const std::string io = RunOk({"object", "info", out}, dir, "info_out");
  for (const std::string& l : info_out) EXPECT_NE(io.find(l), std::string::npos) << "no '" << l << "' in\n" << io;
  // The same spheres and candidates; and --no-mesh-repair shows that the copy differed.
  const std::string co = RunOk({"object", "candidates", out, "--scale", scale}, dir, "cand_out");
  const std::string ci = RunOk({"object", "candidates", in, "--scale", scale}, dir, "cand_in");
  EXPECT_EQ(Lines(co, "medial axis:") + Lines(co, "candidates:"), Lines(ci, "medial axis:") + Lines(ci, "candidates:"));
  const std::string raw = RunOk({"object", "candidates", in, "--scale", scale, "--no-mesh-repair"}, dir, "cand_raw");
  EXPECT_NE(Lines(co, "medial axis:"), Lines(raw, "medial axis:")) << "the inward copy was not inward";
  const std::string a = PlanDigest(out, scale, dir, "outward"), b = PlanDigest(in, scale, dir, "inward");
  EXPECT_NE(a.find("obj done 4"), std::string::npos) << a;
  EXPECT_EQ(a, b) << "the inward-wound copy planned different grasps";
}

TEST(ScanRepairCli, InwardWoundBoxPlansTheGraspsOfTheOutwardBox) {
  ExpectInwardCopyPlansLikeTheOriginal(
      LoadMesh(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj"), "0.6", Dir("box"),
      {"closed:      yes (some part inward)",
       "repair:      orientation: 12 triangles reversed: 1 of 1 patch turned outward, 0 triangles reversed to agree",
       "repaired:    12 triangles, 0 open edges, 0 non-manifold, 0 inconsistently oriented; closed: yes\n"},
      {"closed:      yes\n", "repair:      orientation: outward as loaded (1 patch, nothing reversed)"});
}

TEST(ScanRepairCli, InwardWoundMustardBottlePlansTheGraspsOfTheOutwardOne) {
  BIGRASP_NEEDS_SHARED_DATA();
  // One non-manifold edge, where a 2-triangle fin (no inside) hangs: the fin is wound canonically.
  ExpectInwardCopyPlansLikeTheOriginal(
      LoadMesh(testing::SharedDataDir() + "/objects/ycb_006_mustard_bottle.obj"), "0.9409", Dir("mustard"),
      {"repair:      orientation: 16380 triangles reversed: 1 of 2 patches turned outward",
       "repair:      orientation: 1 flat patch (no inside) wound canonically"},
      {"repair:      orientation: 2 triangles reversed: 0 of 2 patches turned outward",
       "repair:      orientation: 1 flat patch (no inside) wound canonically"});
}

TEST(ScanRepairCli, PunchedMustardBottleIsRepairedAndSaysSo) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string dir = Dir("punched");
  TriangleMesh m = LoadMesh(testing::SharedDataDir() + "/objects/ycb_006_mustard_bottle.obj");
  for (int k = 0; k < 5; ++k) m.triangles.erase(m.triangles.begin() + 1000 + 3000 * k);  // five single faces
  const std::string path = dir + "/punched.obj";
  WriteObj(m, path);
  const std::string info = RunOk({"object", "info", path}, dir, "info");
  EXPECT_NE(info.find("edges:       15 open"), std::string::npos) << info;
  EXPECT_NE(info.find("repair:      holes: 5 found, 5 filled (5 triangles"), std::string::npos) << info;
  EXPECT_NE(info.find("repaired:    16382 triangles, 0 open edges"), std::string::npos) << info;
  // Without filling (--max-hole-fraction 0) the holes stay open and the thin-shell line says why.
  const std::string open = RunOk({"object", "info", path, "--max-hole-fraction", "0"}, dir, "info_open");
  EXPECT_NE(open.find("open after repair: 15 open edges on 5 holes left open"), std::string::npos) << open;
  const std::string digest = PlanDigest(path, "2", dir, "plan");
  EXPECT_NE(digest.find("obj done 4"), std::string::npos) << digest;
}

TEST(ScanRepairCli, AMeshLeftOpenSaysWhyAndItsObjectEndsExhaustedWithThatReason) {
  const std::string dir = Dir("sheet");
  TriangleMesh sheet;  // a 2 cm square sheet: no inside, too small for two hands
  sheet.vertices = {Vec3(0, 0, 0), Vec3(0.02, 0, 0), Vec3(0.02, 0.02, 0), Vec3(0, 0.02, 0)};
  sheet.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  const std::string path = dir + "/sheet.obj";
  WriteObj(sheet, path);
  const std::string info = RunOk({"object", "info", path}, dir, "info");
  EXPECT_NE(info.find("repair:      open after repair: 4 open edges on 1 hole left open"), std::string::npos) << info;
  EXPECT_NE(info.find("a thin shell there (inside = generalized winding number >= 0.5)"), std::string::npos) << info;
  const std::string db = dir + "/plan.db";
  const int st = test::RunBigrasp({"plan", "--robot", kArmar3, "--object", path, "--grasps", "2", "--patience", "20",
                                   "--threads", "2", "--map-samples", "1000000", "--db", db},
                                  dir + "/plan.out", dir + "/plan.err");
  ASSERT_TRUE(WIFEXITED(st)) << test::Slurp(dir + "/plan.err");
  EXPECT_EQ(WEXITSTATUS(st), 4) << test::Slurp(dir + "/plan.err");  // exhausted
  const std::string err = test::Slurp(dir + "/plan.err") + test::Slurp(dir + "/plan.out");
  EXPECT_NE(err.find("exhausted"), std::string::npos) << err;
  EXPECT_NE(err.find("; mesh open after repair: 4 open edges"), std::string::npos) << err;
}

// Thin shells (holes over the fill limit): an open glass grasped on its outer wall, an open bowl
// (all its medial spheres thicker than a hand) only through the shell-rim candidates on its rim.
TEST(ScanRepairCli, OpenGlassAndBowlPlanGraspsOnTheirWallsAndRims) {
  const std::string dir = Dir("shells");
  auto without = [](const TriangleMesh& m, auto drop) {
    TriangleMesh out = m;
    out.triangles.clear();
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      if (!drop(m, i)) out.triangles.push_back(m.triangles[i]);
    }
    return out;
  };
  // A glass 20 cm wide, 32 cm high: a cylinder without its top cap.
  const TriangleMesh glass = without(MakeCylinder(0.10, 0.32, 48), [](const TriangleMesh& m, size_t i) {
    return m.Corner(i, 0).z() > 0.159 && m.Corner(i, 1).z() > 0.159 && m.Corner(i, 2).z() > 0.159;
  });
  // A bowl 36 cm wide: the lower half of a sphere (triangles with a corner above z = 0 dropped).
  const TriangleMesh bowl = without(MakeSphere(0.18, 4), [](const TriangleMesh& m, size_t i) {
    return m.Corner(i, 0).z() > 1e-9 || m.Corner(i, 1).z() > 1e-9 || m.Corner(i, 2).z() > 1e-9;
  });
  for (const auto& [name, mesh] : {std::pair<std::string, TriangleMesh>{"glass", glass}, {"bowl", bowl}}) {
    SCOPED_TRACE(name);
    const std::string path = dir + "/" + name + ".obj";
    WriteObj(mesh, path);
    const std::string info = RunOk({"object", "info", path}, dir, name + "_info");
    EXPECT_NE(info.find("on 1 hole left open"), std::string::npos) << info;
    const std::string cand = RunOk({"object", "candidates", path}, dir, name + "_cand");
    const std::string line = Lines(cand, "candidates:");
    EXPECT_NE(line.find("shell-rim (1 open rims)"), std::string::npos) << line;
    EXPECT_EQ(line.find(" 0 shell-rim"), std::string::npos) << line;
    if (name == "bowl") {
      EXPECT_NE(line.find(" 0 axis, 0 plane-rim,"), std::string::npos) << line;
    }
    const std::string db = dir + "/" + name + ".db";
    RunOk({"plan", "--robot", kArmar3, "--object", path, "--grasps", "5", "--seed", "3", "--threads", "2", "--quiet",
           "--map-samples", "1000000", "--db", db},
          dir, name + "_plan");
    const std::string recheck = RunOk({"db", "recheck", db, "--robot", kArmar3}, dir, name + "_recheck");
    EXPECT_NE(recheck.find("5 of 5 grasps pass the re-check"), std::string::npos) << recheck;
  }
}

}  // namespace
}  // namespace bigrasp
