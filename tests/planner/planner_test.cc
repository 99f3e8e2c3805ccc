// End-to-end: Algorithm 1 on a bar-shaped object for the bundled robot, with an independent
// re-check of every planned grasp, and determinism across thread counts.
#include "planner/planner.h"

#include <gtest/gtest.h>

#include "core/pose.h"
#include "geometry/primitives.h"
#include "grasp/wrench_space.h"
#include "kinematics/manipulability.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"
#include "planner/planner_test_util.h"
#include "planner/scene_collision.h"
#include "reach/robot_maps.h"

namespace bigrasp {
namespace {

// A 0.6 m bar of radius 3 cm lying along x: the simplest two-handed object.
TriangleMesh Bar() {
  TriangleMesh m = MakeCylinder(0.03, 0.6, 32);
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  TriangleMesh out;
  out.Append(m, X);
  out.source = "bar";
  return out;
}

struct Fixture {
  std::shared_ptr<const RobotProfile> profile;
  TriangleMesh object;
  std::unique_ptr<PlannerContext> context;
  Fixture() {
    profile = std::make_shared<const RobotProfile>(RobotProfile::Load(testing::Armar3Profile()));
    object = Bar();
    MedialOptions mo;
    mo.num_samples = 6000;
    const MedialAxis axis = ComputeMedialAxis(object, mo, 1);
    CandidateOptions co;
    co.max_radius = profile->hand(Side::kLeft).max_grasp_radius;
    std::vector<GraspCandidate> cands = ComputeCandidates(axis, co);
    RobotReachOptions ro;
    ro.build.samples = 2000000;
    ro.build.seed = 3;
    auto map = std::make_shared<const ReachMap>(BuildRobotReachMap(*profile, ReachChainKind::kArms, ro));
    context = std::make_unique<PlannerContext>(profile, object, std::move(cands), map, PlannerOptions{});
  }
};

Fixture& Shared() {
  static Fixture f;
  return f;
}

std::vector<BimanualGrasp> Plan(int threads, int n) {
  std::vector<BimanualGrasp> out;
  RunOptions ro;
  ro.seed = 17;
  ro.target_grasps = n;
  ro.threads = threads;
  ro.max_attempts = 400;
  ro.on_attempt = [&](const AttemptResult& r) {
    if (r.grasp) out.push_back(*r.grasp);
    return true;
  };
  RunPlanner(*Shared().context, ro);
  return out;
}

TEST(Planner, HasCandidates) { EXPECT_GT(Shared().context->candidates().size(), 20u); }

TEST(Planner, EveryGraspPassesAnIndependentRecheck) {
  const Fixture& f = Shared();
  const RobotProfile& profile = *f.profile;
  const RobotModel& model = profile.model();
  const std::vector<BimanualGrasp> grasps = Plan(2, 4);
  ASSERT_EQ(grasps.size(), 4u) << "the planner found fewer grasps than asked for on a bar";
  SceneCollision scene(profile, f.object);
  SceneCollisionWorkspace sws(scene);
  const PlannerOptions& opt = f.context->options();
  for (const BimanualGrasp& g : grasps) {
    SCOPED_TRACE("attempt " + std::to_string(g.attempt));
    // Joints within limits.
    EXPECT_TRUE(model.WithinLimits(g.q_robot, 1e-9));
    // FK of the stored joints (through the tree, not the chains the planner used) puts the right
    // grasp frame where X_OR says, relative to the left one, within the IK tolerance.
    const auto X_BK = model.ForwardKinematics(g.q_robot);
    const Pose X_BL = profile.X_BG(Side::kLeft, X_BK), X_BR = profile.X_BG(Side::kRight, X_BK);
    const Pose X_OR_fk = g.X_OL * X_BL.inverse() * X_BR;
    EXPECT_LT(TranslationDistance(X_OR_fk, g.X_OR), 1.01 * opt.ik.tol_position);
    EXPECT_LT(RotationAngle(X_OR_fk, g.X_OR), 1.01 * opt.ik.tol_rotation);
    const Pose X_OC_fk = g.X_OL * X_BL.inverse() * X_BK[model.LinkIndex(profile.center_of_arms_link())];
    EXPECT_LT(TranslationDistance(X_OC_fk, g.X_OC), 1e-6);
    // Both grasp frames are single-hand candidates of the object.
    EXPECT_LT(TranslationDistance(g.X_OL, f.context->candidate_frames(0)[g.candidate_left]), 1e-12);
    EXPECT_LT(TranslationDistance(g.X_OR, f.context->candidate_frames(1)[g.candidate_right]), 1e-12);
    EXPECT_TRUE(f.context->candidate_usable(0, g.candidate_left));
    EXPECT_TRUE(f.context->candidate_usable(1, g.candidate_right));
    // No collision at the stored arm configuration with open hands.
    VecX q_open = profile.OpenHandsQ();
    const Chain arms = profile.ArmsChain();
    arms.ToRobotQ(arms.FromRobotQ(g.q_robot), &q_open);
    EXPECT_FALSE(scene.InCollision(q_open, g.X_OL * X_BL.inverse(), SceneCollision::kAll, sws));
    // Epsilon recomputed from the stored contacts with the independent method (the full qhull
    // hull; the planner uses the expanding polytope) matches.
    ASSERT_FALSE(g.contacts.empty());
    WrenchSpaceWorkspace wws;
    WrenchSpaceOptions hull = opt.wrench;
    hull.method = WrenchMethod::kQhull;
    hull.compute_volume = false;
    const WrenchSpaceResult w = EvaluateGraspWrenchSpace(g.contacts, f.context->center_of_mass(),
                                                         f.context->torque_scale(), hull, &wws);
    EXPECT_TRUE(w.force_closure);
    EXPECT_NEAR(w.epsilon, g.wrench.epsilon, 1e-9);
    // Contacts of both hands.
    int left = 0, right = 0;
    for (const Contact& c : g.contacts) (c.hand == 0 ? left : right)++;
    EXPECT_GT(left, 0);
    EXPECT_GT(right, 0);
    // Manipulability as stored, and a positive cluster.
    BimanualChains chains = BimanualChains::FromProfile(profile);
    BimanualWorkspace bws(chains);
    const ArmManipulability m = ComputeArmManipulability(chains, g.q_robot, bws);
    EXPECT_NEAR(m.left, g.manip.left, 1e-12);
    EXPECT_NEAR(m.right, g.manip.right, 1e-12);
    EXPECT_GE(g.manip.left, g.manip_before.left);
    EXPECT_GE(g.manip.right, g.manip_before.right);
    EXPECT_GT(g.cluster.volume, 0.0);
    EXPECT_TRUE(CheckGraspConfiguration(*f.context, g).empty());
  }
}

TEST(Planner, SameSeedSameGraspsWithOneOrTwoThreads) {
  const std::vector<BimanualGrasp> a = Plan(1, 3), b = Plan(2, 3);
  ASSERT_GE(a.size(), 1u) << "two runs without grasps would pass vacuously";
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].attempt, b[i].attempt);
    EXPECT_EQ(a[i].candidate_left, b[i].candidate_left);
    EXPECT_EQ(a[i].candidate_right, b[i].candidate_right);
    EXPECT_EQ((a[i].q_robot - b[i].q_robot).norm(), 0.0);
    EXPECT_EQ(a[i].wrench.epsilon, b[i].wrench.epsilon);
    EXPECT_EQ(a[i].cluster.volume, b[i].cluster.volume);
  }
}

TEST(Planner, CenterOfMassOfPrimitives) {
  TriangleMesh box = MakeBox(Vec3(0.2, 0.4, 0.6));
  TriangleMesh moved;
  moved.Append(box, PoseFromXyzRpy(Vec3(1, 2, 3), Vec3(0.3, 0.2, 0.1)));
  EXPECT_LT((ObjectCenterOfMass(moved) - Vec3(1, 2, 3)).norm(), 1e-12);
}

}  // namespace
}  // namespace bigrasp
