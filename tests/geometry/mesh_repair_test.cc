// Object mesh repair (issue 27): inward-wound parts and faces turned outward, small holes filled,
// large ones left open as a thin shell; the winding-blind geometry agrees on raw inward copies.
#include "geometry/mesh_repair.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/rng.h"
#include "geometry/distance_bound.h"
#include "geometry/mesh_analysis.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "geometry/winding_number.h"
#include "shared_data.h"

namespace bigrasp {
namespace {

// The same triangles, corner by corner, by position (whatever the vertex numbering).
bool SameGeometry(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.triangles.size() != b.triangles.size()) return false;
  for (size_t i = 0; i < a.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (a.Corner(i, k) != b.Corner(i, k)) return false;
    }
  }
  return true;
}

TriangleMesh Repaired(TriangleMesh m, MeshRepairReport* r = nullptr, const MeshRepairOptions& o = {}) {
  const MeshRepairReport rep = RepairObjectMesh(&m, o);
  if (r != nullptr) *r = rep;
  return m;
}

// The repaired inward copy (parts listed reversed, all when empty) is the repaired original, bit
// for bit; the copy itself differs (so the check can fail).
void ExpectInwardCopyRepairsToTheOriginal(const TriangleMesh& original, const std::vector<int>& parts,
                                          const std::string& what) {
  const TriangleMesh inward = ReverseWinding(original, parts);
  ASSERT_NE(inward.triangles, original.triangles) << what;
  MeshRepairReport ro, ri;
  const TriangleMesh a = Repaired(original, &ro), b = Repaired(inward, &ri);
  EXPECT_EQ(a.vertices, b.vertices) << what;
  EXPECT_TRUE(a.triangles == b.triangles) << what << ": the repaired inward copy differs from the repaired original";
  EXPECT_GT(ri.patches_turned_outward, 0) << what;
  const MeshReport after = AnalyzeMesh(b);
  if (AnalyzeMesh(original).closed) {
    EXPECT_TRUE(after.closed && after.outward) << what;
  }
}

TEST(MeshRepair, OutwardClosedMeshesAreLeftAsTheyAre) {
  for (const TriangleMesh& m : {MakeBox(Vec3(0.3, 0.2, 0.1)), MakeSphere(0.1, 3), MakeTorus(0.2, 0.05)}) {
    MeshRepairReport r;
    EXPECT_TRUE(SameGeometry(Repaired(m, &r), m));
    EXPECT_EQ(r.triangles_reversed, 0);
    EXPECT_EQ(r.holes, 0);
    EXPECT_TRUE(r.closed_after);
    EXPECT_EQ(r.Lines().front(), "orientation: outward as loaded (1 patch, nothing reversed)");
  }
}

// Loaded files are numbered by first use already: the repair leaves an outward mesh as loaded bit
// for bit (vertices and indices), so results planned before the repair existed stay the same.
TEST(MeshRepair, OutwardLoadedMeshesKeepTheirNumbering) {
  for (const char* f : {"vase.obj", "box.obj", "bowl.obj", "bicycle.obj"}) {
    const TriangleMesh m = LoadMesh(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/" + f);
    const TriangleMesh r = Repaired(m);
    EXPECT_EQ(r.vertices, m.vertices) << f;
    EXPECT_TRUE(r.triangles == m.triangles) << f;
  }
}

TEST(MeshRepair, AnyVertexOrderGivesTheSameMesh) {
  const TriangleMesh m = Repaired(MakeSphere(0.1, 3));
  TriangleMesh shuffled = m;
  std::vector<int> perm(m.vertices.size());
  for (size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  Rng rng(9);
  for (size_t i = perm.size() - 1; i > 0; --i) std::swap(perm[i], perm[static_cast<size_t>(rng.Uniform() * (i + 1))]);
  for (size_t v = 0; v < perm.size(); ++v) shuffled.vertices[perm[v]] = m.vertices[v];
  for (auto& t : shuffled.triangles) t = Eigen::Vector3i(perm[t[0]], perm[t[1]], perm[t[2]]);
  ASSERT_NE(shuffled.vertices, m.vertices);
  const TriangleMesh back = Repaired(ReverseWinding(shuffled));
  EXPECT_EQ(back.vertices, m.vertices);
  EXPECT_TRUE(back.triangles == m.triangles);
}

TEST(MeshRepair, InwardCopiesOfPrimitivesAndBundledObjectsRepairToTheOriginal) {
  ExpectInwardCopyRepairsToTheOriginal(MakeBox(Vec3(0.066, 0.18, 0.24)), {}, "box");
  ExpectInwardCopyRepairsToTheOriginal(MakeTorus(0.2, 0.05), {}, "torus");
  TriangleMesh two = MakeBox(Vec3(0.2, 0.2, 0.2));
  Pose X = Pose::Identity();
  X.translation() = Vec3(0.15, 0, 0);  // overlapping parts, as the bicycle's
  two.Append(MakeSphere(0.1, 2), X);
  ExpectInwardCopyRepairsToTheOriginal(two, {1}, "box + sphere, sphere reversed");
  ExpectInwardCopyRepairsToTheOriginal(two, {0}, "box + sphere, box reversed");
  for (const char* f : {"vase.obj", "box.obj", "bowl.obj", "bicycle.obj"}) {
    const TriangleMesh m = LoadMesh(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/" + f);
    ExpectInwardCopyRepairsToTheOriginal(m, {}, f);
    int parts = 0;
    TrianglePartIds(m, &parts);
    if (parts > 1) ExpectInwardCopyRepairsToTheOriginal(m, {0, parts - 1}, std::string(f) + " (first and last part)");
  }
}

TEST(MeshRepair, InwardCopiesOfTheSharedScansRepairToTheOriginal) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string dir = testing::SharedDataDir() + "/objects/";
  for (const char* f : {"ycb_003_cracker_box.obj", "ycb_006_mustard_bottle.obj", "vase_aws_collision.dae",
                        "vase_aws.dae", "bicycle_pybullet.stl", "saucepan.dae"}) {
    const TriangleMesh m = LoadMesh(dir + f);
    const TriangleMesh rm = Repaired(m);
    int moved = 0;
    for (size_t v = 0; v < std::min(rm.vertices.size(), m.vertices.size()); ++v) moved += rm.vertices[v] != m.vertices[v];
    // vase_aws.dae's COLLADA meshes are not numbered by first use (it is renumbered; its results
    // change anyway: its two seams are filled). The others keep their numbering, so their results do.
    if (std::string(f) != "vase_aws.dae") {
      EXPECT_EQ(moved, 0) << f << ": loaded numbering is not first use (" << m.vertices.size() << " vertices)";
    }
    ExpectInwardCopyRepairsToTheOriginal(m, {}, f);
    int parts = 0;
    TrianglePartIds(m, &parts);
    std::vector<int> odd;
    for (int p = 1; p < parts; p += 2) odd.push_back(p);
    if (!odd.empty()) ExpectInwardCopyRepairsToTheOriginal(m, odd, std::string(f) + " (odd parts)");
  }
}

TEST(MeshRepair, SingleReversedFacesAgreeWithTheirNeighbours) {
  const TriangleMesh sphere = MakeSphere(0.1, 3);
  TriangleMesh m = sphere;
  int reversed = 0;
  for (size_t i = 1; i < m.triangles.size(); i += 7) {
    std::swap(m.triangles[i][1], m.triangles[i][2]);
    ++reversed;
  }
  EXPECT_GT(AnalyzeMesh(m).inconsistent_edges, 0);
  MeshRepairReport r;
  const TriangleMesh fixed = Repaired(m, &r);
  EXPECT_TRUE(SameGeometry(fixed, sphere));
  EXPECT_EQ(r.reversed_to_agree, reversed);  // triangle 0 (the walk's start) was outward
  EXPECT_EQ(r.triangles_reversed, reversed);
  EXPECT_EQ(r.patches_turned_outward, 0);
  // The same faces on the inward copy: the walk reverses the others, then the patch turns outward.
  const TriangleMesh fixed2 = Repaired(ReverseWinding(m));
  EXPECT_TRUE(SameGeometry(fixed2, sphere));
}

// Removes the triangles of `remove` (indices) from m.
TriangleMesh Without(const TriangleMesh& m, std::vector<int> remove) {
  std::sort(remove.begin(), remove.end());
  TriangleMesh out = m;
  out.triangles.clear();
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    if (!std::binary_search(remove.begin(), remove.end(), static_cast<int>(i))) out.triangles.push_back(m.triangles[i]);
  }
  return out;
}

TEST(MeshRepair, SmallHolesAreFilledWithTheirAreaReported) {
  const TriangleMesh sphere = MakeSphere(0.1, 4);  // 5120 triangles
  // Three single faces and the six faces around one vertex (a hexagonal hole).
  std::vector<int> remove = {10, 2000, 4000};
  const int v = sphere.triangles[3000][0];
  for (size_t i = 0; i < sphere.triangles.size(); ++i) {
    const auto& t = sphere.triangles[i];
    if (t[0] == v || t[1] == v || t[2] == v) remove.push_back(static_cast<int>(i));
  }
  double removed_area = 0;
  for (int i : remove) removed_area += 0.5 * sphere.FaceNormalScaled(i).norm();
  const TriangleMesh punched = Without(sphere, remove);
  ASSERT_EQ(AnalyzeMesh(punched).open_edges, 3 * 3 + static_cast<int>(remove.size()) - 3);
  MeshRepairReport r;
  const TriangleMesh filled = Repaired(punched, &r);
  EXPECT_EQ(r.holes, 4);
  EXPECT_EQ(r.holes_filled, 4);
  EXPECT_EQ(r.holes_open, 0);
  EXPECT_TRUE(r.closed_after);
  EXPECT_TRUE(r.open_reason.empty());
  const MeshReport after = AnalyzeMesh(filled);
  EXPECT_TRUE(after.closed && after.outward);
  // The single faces come back exactly; the hexagon is spanned without its centre vertex (flatter).
  EXPECT_LE(r.filled_area, removed_area * (1 + 1e-9));
  EXPECT_GE(r.filled_area, 0.95 * removed_area);
  EXPECT_NEAR(SignedVolume(filled), SignedVolume(sphere), 1e-3 * SignedVolume(sphere));
  EXPECT_NE(r.Lines()[1].find("holes: 4 found, 4 filled"), std::string::npos) << r.Lines()[1];
  // Punched and wound inward: the same repaired mesh.
  EXPECT_TRUE(Repaired(ReverseWinding(punched)).triangles == filled.triangles);
}

TEST(MeshRepair, LargeHolesStayOpenAsAThinShellWithTheReason) {
  // A glass: a cylinder without its top cap (the mouth is ~ 14 % of the area).
  const TriangleMesh cyl = MakeCylinder(0.04, 0.12, 32);
  std::vector<int> top;
  for (size_t i = 0; i < cyl.triangles.size(); ++i) {
    bool all_top = true;
    for (int k = 0; k < 3; ++k) all_top = all_top && cyl.Corner(i, k).z() > 0.059;
    if (all_top) top.push_back(static_cast<int>(i));
  }
  ASSERT_FALSE(top.empty());
  const TriangleMesh glass = Without(cyl, top);
  MeshRepairReport r;
  const TriangleMesh out = Repaired(glass, &r);
  EXPECT_EQ(r.holes, 1);
  EXPECT_EQ(r.holes_filled, 0);
  EXPECT_EQ(r.holes_open, 1);
  ASSERT_EQ(r.open_loops.size(), 1u);
  EXPECT_EQ(r.open_loops[0].size(), 32u);
  EXPECT_FALSE(r.closed_after);
  EXPECT_NEAR(r.largest_open_hole_area, M_PI * 0.04 * 0.04, 0.05 * M_PI * 0.04 * 0.04);
  EXPECT_NE(r.open_reason.find("thin shell"), std::string::npos) << r.open_reason;
  EXPECT_NE(r.open_reason.find("the fill limit is 1 %"), std::string::npos) << r.open_reason;
  // An open patch still turns outward (capped volume), inward glass included.
  EXPECT_TRUE(Repaired(ReverseWinding(glass)).triangles == out.triangles);
  EXPECT_TRUE(SameGeometry(out, glass));
  // A limit above the mouth's share fills it.
  MeshRepairOptions wide;
  wide.max_hole_area_fraction = 0.5;
  MeshRepairReport rw;
  const TriangleMesh closed = Repaired(glass, &rw, wide);
  EXPECT_TRUE(rw.closed_after);
  EXPECT_TRUE(AnalyzeMesh(closed).outward);
  EXPECT_NEAR(SignedVolume(closed), SignedVolume(cyl), 0.02 * SignedVolume(cyl));
  // No repair: nothing changes.
  MeshRepairOptions none;
  none.orient = false;
  none.max_hole_area_fraction = 0;
  MeshRepairReport rn;
  EXPECT_TRUE(Repaired(ReverseWinding(glass), &rn, none).triangles == ReverseWinding(glass).triangles);
  EXPECT_EQ(rn.open_reason.rfind("open, not repaired (--no-mesh-repair): 32 open edges", 0), 0u) << rn.open_reason;
}

TEST(MeshRepair, AFlatSheetHasNoOutsideAndGetsOneCanonicalWinding) {
  TriangleMesh sheet;
  sheet.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  sheet.triangles = {Eigen::Vector3i(0, 2, 1), Eigen::Vector3i(0, 3, 2)};  // normal -z
  MeshRepairReport r;
  const TriangleMesh a = Repaired(sheet, &r);
  EXPECT_EQ(r.undecided_patches, 1);
  EXPECT_GT(a.FaceNormalScaled(0).z(), 0);  // canonical: first non-zero coordinate positive
  EXPECT_TRUE(Repaired(ReverseWinding(sheet)).triangles == a.triangles);
  EXPECT_NE(r.Lines()[1].find("flat patch"), std::string::npos);
}

// The decisions that must not depend on the winding at all (unsigned distances; the winding
// number's magnitude) agree on a raw inward copy, before any repair.
TEST(MeshRepair, WindingBlindGeometryAgreesOnARawInwardCopy) {
  const TriangleMesh m = LoadMesh(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/vase.obj");
  const TriangleMesh inward = ReverseWinding(m);
  const WindingNumber wa(m), wb(inward);
  DistanceBoundOptions dopt;
  dopt.fine_cell = 0.004;
  const DistanceBoundGrid da(m, dopt), db(inward, dopt);
  Rng rng(5);
  const Eigen::AlignedBox3d box = m.Bounds();
  int inside = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 p = box.min() + Vec3(rng.Uniform(), rng.Uniform(), rng.Uniform()).cwiseProduct(box.sizes());
    const double a = wa.EvaluateExact(p), b = wb.EvaluateExact(p);
    EXPECT_NEAR(a, -b, 1e-9);  // the sign flips: the repair, not the inside test, fixes the winding
    inside += a >= 0.5;
    EXPECT_EQ(da.LowerBound(p), db.LowerBound(p));
  }
  EXPECT_GT(inside, 50);
}

}  // namespace
}  // namespace bigrasp
