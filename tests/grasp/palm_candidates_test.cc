// Palm candidates and the palm's contact model (grasp/palm_candidates.h): which surface points a
// box and a cylinder too big for one hand offer, the palm-first placement of the bundled hand, and
// the wrench-space answer the issue states: two palms on opposite faces of a box through its centre
// of mass are in force closure with mu 0.5, palms on adjacent faces are not.
#include "grasp/palm_candidates.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "geometry/primitives.h"
#include "grasp/hand_closing.h"
#include "grasp/hand_collision.h"
#include "grasp/hand_model.h"
#include "grasp/wrench_space.h"
#include "kinematics/robot_profile.h"
#include "raycast/ray_scene.h"

namespace bigrasp {
namespace {

const RobotProfile& Armar() {
  static const RobotProfile p = RobotProfile::Load(BIGRASP_SOURCE_DIR "/data/robots/armar3/armar3.json");
  return p;
}

PalmCandidateOptions BigHandOptions() {
  PalmCandidateOptions o;
  o.min_width = 0.12;  // thicker than two 6 cm grasp radii
  return o;
}

TEST(PalmCandidates, BoxFacesGiveCandidatesPointingInwardAwayFromEdges) {
  const TriangleMesh box = MakeBox(Vec3(0.4, 0.3, 0.2));
  const RayScene scene(box);
  PalmCandidateStats st;
  const auto cands = ComputePalmCandidates(box, scene, BigHandOptions(), &st);
  ASSERT_GT(cands.size(), 0u);
  EXPECT_EQ(st.candidates, static_cast<int>(cands.size()));
  std::map<int, int> per_axis;
  for (const auto& c : cands) {
    EXPECT_EQ(c.type, GraspCandidate::kPalm);
    // On a face, approach = -outward normal = a coordinate axis pointing inwards.
    const Vec3 a = c.approach_O;
    int axis = 0;
    a.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(a[axis]), 1.0, 1e-9);
    EXPECT_LT(a[axis] * c.p_OG[axis], 0) << "approach points into the box";
    ++per_axis[axis];
    // Not at an edge: at least ~flat_radius from the face's border (the disc is filled).
    for (int k = 0; k < 3; ++k) {
      if (k == axis) continue;
      const double half = Vec3(0.4, 0.3, 0.2)[k] / 2;
      EXPECT_LT(std::abs(c.p_OG[k]), half - 0.5 * BigHandOptions().flat_radius) << "near an edge";
    }
    EXPECT_NEAR(c.orientation_O.dot(c.approach_O), 0.0, 1e-9);
  }
  // Every face pair is at least min_width thick: all three axes give candidates.
  EXPECT_EQ(per_axis.size(), 3u);
}

TEST(PalmCandidates, ThinPartsGiveNoneACylinderMantleGivesSome) {
  // 8 cm thick: a hand can wrap it (min_width 12 cm), no palm candidate on the big faces.
  const TriangleMesh slab = MakeBox(Vec3(0.4, 0.4, 0.08));
  const RayScene s1(slab);
  for (const auto& c : ComputePalmCandidates(slab, s1, BigHandOptions()))
    EXPECT_LT(std::abs(c.approach_O.z()), 0.5) << "a palm on the thin direction";
  // A 30 cm cylinder: candidates on the mantle (gently curved), approach radial.
  const TriangleMesh cyl = MakeCylinder(0.15, 0.4, 64);
  const RayScene s2(cyl);
  const auto cands = ComputePalmCandidates(cyl, s2, BigHandOptions());
  int mantle = 0;
  for (const auto& c : cands)
    if (std::abs(c.approach_O.z()) < 1e-6) ++mantle;
  EXPECT_GT(mantle, 0);
}

// Palm contacts at the four corners of a square patch on face +x (normal n) and, opposed, -x or,
// adjacent, +y.
std::vector<Contact> Patch(const Vec3& centre, const Vec3& n, const Vec3& u, double half) {
  const Vec3 v = n.cross(u);
  std::vector<Contact> out;
  for (double a : {-half, half})
    for (double b : {-half, half}) {
      Contact c;
      c.p_O = centre + a * u + b * v;
      c.n_O = n;
      out.push_back(c);
    }
  return out;
}

TEST(PalmContacts, OpposingPalmsAreForceClosureAdjacentAreNot) {
  WrenchSpaceOptions wo;
  wo.mu = 0.5;
  wo.compute_volume = false;
  const Vec3 com = Vec3::Zero();
  const double rho = 0.25;  // torque scale ~ the box's half diagonal
  std::vector<Contact> opposed = Patch(Vec3(0.2, 0, 0), Vec3::UnitX(), Vec3::UnitY(), 0.03);
  for (const Contact& c : Patch(Vec3(-0.2, 0, 0), -Vec3::UnitX(), Vec3::UnitY(), 0.03)) opposed.push_back(c);
  const WrenchSpaceResult fc = EvaluateGraspWrenchSpace(opposed, com, rho, wo, nullptr);
  EXPECT_TRUE(fc.force_closure);
  EXPECT_GT(fc.epsilon, 0.0);
  std::vector<Contact> adjacent = Patch(Vec3(0.2, 0, 0), Vec3::UnitX(), Vec3::UnitY(), 0.03);
  for (const Contact& c : Patch(Vec3(0, 0.15, 0), Vec3::UnitY(), Vec3::UnitZ(), 0.03)) adjacent.push_back(c);
  EXPECT_FALSE(EvaluateGraspWrenchSpace(adjacent, com, rho, wo, nullptr).force_closure);
  // A single point per palm (no patch) cannot resist torsion about the line between them.
  std::vector<Contact> points = {opposed[0], opposed[4]};
  points[0].p_O = Vec3(0.2, 0, 0);
  points[1].p_O = Vec3(-0.2, 0, 0);
  EXPECT_FALSE(EvaluateGraspWrenchSpace(points, com, rho, wo, nullptr).force_closure);
}

TEST(PalmPlacement, BundledHandPressesOnABigBox) {
  const RobotProfile& p = Armar();
  const TriangleMesh box = MakeBox(Vec3(0.4, 0.4, 0.4));
  const ClosingObject object(box);
  std::map<std::string, int> why;
  int ok = 0, total = 0;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const HandModel hand = HandModel::Build(p, side);
    const MeshCollider collider(box);
    const PalmSurface palm = PalmSurface::Of(hand, 0.005);
    ASSERT_FALSE(palm.empty());
    for (const auto& c : ComputePalmCandidates(box, object.rays(), BigHandOptions())) {
      ++total;
      const PalmPlacement pp = PlacePalm(hand, palm, object.rays(), collider, c, 0.0);
      ++why[pp.ok ? "ok" : pp.why];
      if (!pp.ok) continue;
      ++ok;
      // The hand's front touches the face within gap + patch depth.
      ASSERT_GE(pp.contacts.size(), 2u);
      for (const Contact& ct : pp.contacts) {
        EXPECT_NEAR(ct.n_O.dot(-c.approach_O), 1.0, 1e-9) << "the face's outward normal";
        EXPECT_NEAR((ct.p_O - c.p_OG).dot(c.approach_O), 0.0, 1e-6) << "on the face";
      }
      EXPECT_GE(pp.patch_extent[0], PalmPlacementOptions{}.min_patch);
    }
  }
  std::string summary;
  for (const auto& [k, n] : why) summary += k + " " + std::to_string(n) + "; ";
  EXPECT_GT(ok, total / 4) << summary;
}

}  // namespace
}  // namespace bigrasp
