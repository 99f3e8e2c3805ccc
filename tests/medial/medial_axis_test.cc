#include "medial/medial_axis.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <algorithm>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "geometry/winding_number.h"

namespace bigrasp {
namespace {

const std::string kObjects = std::string(BIGRASP_SHARED_DATA) + "/objects/";

MedialOptions Samples(int n) {
  MedialOptions o;
  o.num_samples = n;
  return o;
}

TEST(MedialAxis, SphereHasOneBigInscribedSphereAtTheCentre) {
  const double R = 0.1;
  const MedialAxis axis = ComputeMedialAxis(MakeSphere(R, 4), Samples(4000), 1);
  ASSERT_FALSE(axis.spheres.empty());
  const auto biggest = *std::max_element(axis.spheres.begin(), axis.spheres.end(),
                                         [](const MedialSphere& a, const MedialSphere& b) { return a.radius < b.radius; });
  // The icosphere's faces lie up to R (1 - cos(edge/2)) ~ 0.1% inside the true sphere.
  EXPECT_NEAR(biggest.radius, R, 0.02 * R);
  EXPECT_LT(biggest.p_OS.norm(), 0.05 * R);
  // Every sphere with a large object angle is a near-maximal one near the centre.
  for (const auto& s : axis.spheres) {
    if (s.object_angle < 2.0 * M_PI / 3.0) continue;
    EXPECT_LT(s.p_OS.norm(), 0.2 * R);
    EXPECT_GT(s.radius, 0.8 * R);
  }
}

TEST(MedialAxis, SpheresAreInsideAndEmpty) {
  const TriangleMesh box = MakeBox(Vec3(0.3, 0.2, 0.1));
  const MedialAxis axis = ComputeMedialAxis(box, Samples(3000), 2);
  ASSERT_GT(axis.spheres.size(), 100u);
  for (const auto& s : axis.spheres) {
    const Vec3 half(0.15, 0.1, 0.05);
    EXPECT_TRUE((s.p_OS.cwiseAbs().array() <= half.array() + 1e-9).all()) << s.p_OS.transpose();
    // Inscribed: radius at most the distance to the nearest face, up to the sampling: a sphere is
    // only empty of samples, so it may bulge through the surface between samples (near edges) by
    // up to about one sample spacing.
    EXPECT_LE(s.radius, (half - s.p_OS.cwiseAbs()).minCoeff() + axis.sample_spacing);
  }
  // Brute-force check of emptiness on a subset: no sample strictly inside any sphere.
  for (size_t i = 0; i < axis.spheres.size(); i += 97) {
    for (const auto& p : axis.samples) EXPECT_GE((p - axis.spheres[i].p_OS).norm(), axis.spheres[i].radius * (1 - 1e-9));
  }
}

TEST(MedialAxis, SameSeedSameSpheresDifferentSeedDifferent) {
  const TriangleMesh m = MakeTorus(0.2, 0.05, 48, 16);
  const MedialAxis a = ComputeMedialAxis(m, Samples(3000), 5);
  const MedialAxis b = ComputeMedialAxis(m, Samples(3000), 5);
  const MedialAxis c = ComputeMedialAxis(m, Samples(3000), 6);
  ASSERT_EQ(a.spheres.size(), b.spheres.size());
  for (size_t i = 0; i < a.spheres.size(); ++i) {
    EXPECT_EQ(a.spheres[i].p_OS, b.spheres[i].p_OS);
    EXPECT_EQ(a.spheres[i].radius, b.spheres[i].radius);
    EXPECT_EQ(a.spheres[i].object_angle, b.spheres[i].object_angle);
  }
  EXPECT_NE(a.samples[0], c.samples[0]);
}

TEST(MedialAxis, GridMatchesBruteForce) {
  const MedialAxis axis = ComputeMedialAxis(MakeCapsule(0.05, 0.3, 32, 8), Samples(3000), 3);
  std::vector<Vec3> centres;
  for (const auto& s : axis.spheres) centres.push_back(s.p_OS);
  for (size_t q = 0; q < centres.size(); q += 53) {
    for (double r : {0.01, 0.04, 0.2}) {
      std::vector<int> brute;
      for (size_t i = 0; i < centres.size(); ++i) {
        if ((centres[i] - centres[q]).norm() <= r) brute.push_back(static_cast<int>(i));
      }
      EXPECT_EQ(axis.grid.Within(centres[q], r), brute);
    }
  }
}

// The paper's hard case: four closed parts that touch and overlap. No sphere centre with a large
// object angle (the ones that make candidates) may lie outside the union; checked with the exact
// winding number of the whole mesh.
TEST(MedialAxis, BicycleSpheresAreInsideTheUnion) {
  BIGRASP_NEEDS_SHARED_DATA();
  MeshLoadOptions lo;
  lo.scale = 0.62;
  const TriangleMesh bike = LoadMesh(kObjects + "bicycle_pybullet.stl", lo);
  const MedialAxis axis = ComputeMedialAxis(bike, MedialOptions{}, 1);
  EXPECT_GT(axis.buried_samples, 0);  // overlapping parts do bury some samples
  const WindingNumber w(bike);
  int checked = 0;
  for (size_t i = 0; i < axis.spheres.size(); ++i) {
    if (axis.spheres[i].object_angle < 2.0 * M_PI / 3.0 || i % 7 != 0) continue;
    EXPECT_GE(w.EvaluateExact(axis.spheres[i].p_OS), 0.5) << axis.spheres[i].p_OS.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// The open-rimmed vase: spheres exist and lie within its bounding box; with the open rim the winding
// number (not a parity test) decides.
TEST(MedialAxis, OpenRimVaseWorks) {
  BIGRASP_NEEDS_SHARED_DATA();
  const TriangleMesh vase = LoadMesh(kObjects + "vase_aws.dae");
  const MedialAxis axis = ComputeMedialAxis(vase, MedialOptions{}, 1);
  const WindingNumber w(vase);
  int big = 0;
  for (size_t i = 0; i < axis.spheres.size(); i += 11) {
    EXPECT_GE(w.Evaluate(axis.spheres[i].p_OS), 0.5 - 0.05)
        << axis.spheres[i].p_OS.transpose() << " r " << axis.spheres[i].radius << " angle " << axis.spheres[i].object_angle;
    big += axis.spheres[i].object_angle >= 2.0 * M_PI / 3.0;
  }
  EXPECT_GT(big, 20);
}

TEST(MedialAxis, BadInputThrows) {
  EXPECT_THROW(ComputeMedialAxis(MakeBox(Vec3(1, 1, 1)), Samples(3), 1), Error);
  TriangleMesh flat;
  flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(ComputeMedialAxis(flat, Samples(100), 1), Error);
}

}  // namespace
}  // namespace bigrasp
