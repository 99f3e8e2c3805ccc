#include "medial/candidates.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "core/error.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

MedialOptions Samples(int n) {
  MedialOptions o;
  o.num_samples = n;
  return o;
}

TEST(Candidates, LongCylinderGivesAxisCandidatesAlongItsAxis) {
  // Radius 3 cm, length 40 cm, along x.
  TriangleMesh cyl;
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  cyl.Append(MakeCylinder(0.03, 0.4, 64), X);
  const MedialAxis axis = ComputeMedialAxis(cyl, Samples(20000), 1);
  CandidateStats st;
  const auto cands = ComputeCandidates(axis, CandidateOptions{}, &st);
  int n_axis = 0;
  for (const auto& c : cands) {
    if (c.type != GraspCandidate::kAxis) continue;
    ++n_axis;
    EXPECT_GT(std::abs(c.orientation_O.x()), 0.99) << c.orientation_O.transpose();
    EXPECT_NEAR(c.approach_O.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.approach_O.dot(c.orientation_O), 0.0, 1e-12);
    EXPECT_LT(c.p_OG.tail<2>().norm(), 0.005);  // on the axis
    EXPECT_NEAR(c.radius, 0.03, 0.003);
  }
  EXPECT_GE(n_axis, 16);
  EXPECT_GT(n_axis, static_cast<int>(cands.size()) / 2);
}

TEST(Candidates, ThinBoxGivesPlaneRimCandidatesPointingInwards) {
  const TriangleMesh plate = MakeBox(Vec3(0.3, 0.2, 0.02));
  const MedialAxis axis = ComputeMedialAxis(plate, Samples(20000), 1);
  CandidateStats st;
  const auto cands = ComputeCandidates(axis, CandidateOptions{}, &st);
  int n_rim = 0;
  for (const auto& c : cands) {
    if (c.type != GraspCandidate::kPlaneRim) continue;
    ++n_rim;
    EXPECT_LT(std::abs(c.approach_O.z()), 0.2);    // in the mid-plane
    EXPECT_LT(std::abs(c.orientation_O.z()), 0.2);
    EXPECT_LT(c.p_OG.head<2>().dot(c.approach_O.head<2>()), 0.0);  // from the rim towards the middle
    EXPECT_NEAR(c.p_OG.z(), 0.0, 0.003);
  }
  EXPECT_GE(n_rim, 10);
  EXPECT_GT(n_rim, static_cast<int>(cands.size()) * 3 / 4);
  EXPECT_GT(st.plane_spheres, 0);  // the middle of the plate is "inside a symmetry plane"
}

TEST(Candidates, ThickSpheresGiveNoCandidates) {
  const MedialAxis axis = ComputeMedialAxis(MakeCylinder(0.03, 0.4, 64), Samples(8000), 1);
  CandidateOptions thin_hand;
  thin_hand.max_radius = 0.02;
  CandidateStats st;
  // Only the thin medial sheets near the cap rims remain; nothing on the 3 cm axis.
  for (const auto& c : ComputeCandidates(axis, thin_hand, &st)) {
    EXPECT_LE(c.radius, 0.02);
    EXPECT_GT(std::abs(c.p_OG.z()), 0.2 - 0.03);
  }
  EXPECT_GT(st.too_thick, 0);
}

TEST(Candidates, DeterministicForASeed) {
  const TriangleMesh m = MakeTorus(0.15, 0.03, 64, 24);
  const auto a = ComputeCandidates(ComputeMedialAxis(m, Samples(8000), 9), CandidateOptions{});
  const auto b = ComputeCandidates(ComputeMedialAxis(m, Samples(8000), 9), CandidateOptions{});
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].p_OG, b[i].p_OG);
    EXPECT_EQ(a[i].approach_O, b[i].approach_O);
    EXPECT_EQ(a[i].orientation_O, b[i].orientation_O);
    EXPECT_EQ(a[i].type, b[i].type);
  }
}

TEST(Candidates, SameResultWithOneThread) {
  const TriangleMesh m = MakeCapsule(0.03, 0.3, 32, 8);
  const MedialAxis many = ComputeMedialAxis(m, Samples(6000), 4);
  const auto a = ComputeCandidates(many, CandidateOptions{});
  std::vector<GraspCandidate> b;
  size_t spheres_one = 0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const MedialAxis single = ComputeMedialAxis(m, Samples(6000), 4);
    spheres_one = single.spheres.size();
    b = ComputeCandidates(single, CandidateOptions{});
  }
  EXPECT_EQ(many.spheres.size(), spheres_one);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].p_OG, b[i].p_OG);
    EXPECT_EQ(a[i].approach_O, b[i].approach_O);
  }
}

TEST(Candidates, GraspFrameConvention) {
  GraspCandidate c;
  c.p_OG = Vec3(0.1, 0.2, 0.3);
  c.approach_O = Vec3(0, 0, -1);
  c.orientation_O = Vec3(1, 0, 0);
  const Pose X_OG = CandidateGraspFrame(c, 0.05, 0.0);
  EXPECT_TRUE(X_OG.linear().col(2).isApprox(c.approach_O));
  EXPECT_TRUE(X_OG.linear().col(1).isApprox(c.orientation_O));
  EXPECT_TRUE(X_OG.linear().col(0).isApprox(c.orientation_O.cross(c.approach_O)));
  EXPECT_TRUE(X_OG.translation().isApprox(Vec3(0.1, 0.2, 0.35)));
  EXPECT_NEAR(X_OG.linear().determinant(), 1.0, 1e-12);
  const Pose rolled = CandidateGraspFrame(c, 0.05, M_PI / 2);
  EXPECT_TRUE(rolled.linear().col(2).isApprox(c.approach_O));
  EXPECT_TRUE(rolled.linear().col(0).isApprox(c.orientation_O));  // x -> y after +90 deg about z
}

TEST(Candidates, BadOptionsThrow) {
  const MedialAxis axis = ComputeMedialAxis(MakeBox(Vec3(0.1, 0.1, 0.1)), Samples(1000), 1);
  CandidateOptions o;
  o.rho_axis = 0.5;
  o.rho_plane = 0.4;
  EXPECT_THROW(ComputeCandidates(axis, o), Error);
  o = CandidateOptions{};
  o.axis_directions = 0;
  EXPECT_THROW(ComputeCandidates(axis, o), Error);
}

}  // namespace
}  // namespace bigrasp
