// End-to-end: Algorithm 1 on a bar-shaped object for the bundled robot, with an independent
// re-check of every planned grasp, and determinism across thread counts.
#include "planner/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "collision/scene_collision.h"
#include "core/pose.h"
#include "geometry/primitives.h"
#include "grasp/wrench_space.h"
#include "kinematics/manipulability.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"
#include "planner/planner_test_util.h"
#include "planner/reference_scene.h"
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
    map = std::make_shared<const ReachMap>(BuildRobotReachMap(*profile, ReachChainKind::kArms, ro));
    candidates = cands;
    context = std::make_unique<PlannerContext>(profile, object, std::move(cands), map, PlannerOptions{});
  }
  std::shared_ptr<const ReachMap> map;
  std::vector<GraspCandidate> candidates;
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

// A grasp is stored only with every contact on the object and on its link as FK of the final joints
// poses it (PlannerOptions::stored_contact_tolerance, what the re-check asks): with a tolerance no
// patch centre meets, every grasp that reached the end is dropped and counted.
TEST(Planner, GraspsWhoseContactsLieOffTheirLinksAreDropped) {
  const Fixture& f = Shared();
  PlannerOptions strict;
  strict.stored_contact_tolerance = 1e-9;
  const PlannerContext context(f.profile, f.object, f.candidates, f.map, strict);
  RunOptions ro;
  ro.seed = 17;
  ro.target_grasps = 3;
  ro.threads = 1;
  ro.max_attempts = 6;
  int stored = 0;
  ro.on_attempt = [&](const AttemptResult& r) {
    stored += r.grasp.has_value();
    return true;
  };
  const RunSummary strict_run = RunPlanner(context, ro);
  EXPECT_EQ(stored, 0);
  EXPECT_GT(strict_run.stats.contact_off_surface, 0);
  // With the default the same attempts store grasps and drop none for their contacts.
  stored = 0;
  const RunSummary run = RunPlanner(*f.context, ro);
  EXPECT_GT(stored, 0);
  EXPECT_EQ(run.stats.contact_off_surface, 0);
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

// ---- collisions re-checked through a code path of their own --------------------------------------
// testing::ReferenceScene (tests/planner/reference_scene.*): the URDF collision primitives as FCL
// shapes built in the test, posed by RobotModel's tree FK (not the planner's chain FK), tested with
// fcl::collide / fcl::distance directly (not collision/), plus a winding-number containment test.

// A contact is the centre of a 0.3 mm deep patch and the finger stops 0.1 mm short of the surface
// (docs/hand_closing.md): 1 mm is the re-check's bound (query/recheck.h, contact_on_link).
constexpr double kContactTol = 1e-3;
// FCL's GJK distance tolerance (fcl::DistanceRequest's default, 1e-6 m) for primitive/triangle pairs.
constexpr double kFclDistanceTol = 1e-6;

const std::vector<BimanualGrasp>& PlannedGrasps() {
  static const std::vector<BimanualGrasp> grasps = Plan(2, 4);
  return grasps;
}

// Every link's pose in O for robot joints q (+ overrides), with the base placed from the left grasp
// frame: X_OB = X_OL X_BL^-1 (the planner's placement: the arms chain starts at L).
std::vector<Pose> LinkPosesInO(const RobotProfile& profile, const VecX& q, const JointOverrides& overrides,
                               const Pose& X_OL) {
  const std::vector<Pose> X_BK = profile.model().ForwardKinematics(q, overrides);
  const Pose X_OB = X_OL * profile.X_BG(Side::kLeft, X_BK).inverse();
  std::vector<Pose> X_OKs(X_BK.size());
  for (size_t k = 0; k < X_BK.size(); ++k) X_OKs[k] = X_OB * X_BK[k];
  return X_OKs;
}

VecX OpenHands(const RobotProfile& profile, const VecX& q_robot) {
  VecX q = q_robot;
  for (Side s : {Side::kLeft, Side::kRight}) profile.SetHandClosure(s, 0.0, &q);
  return q;
}

// The clearance each open hand must keep at the stored configuration. The planner measured
// open_hand_clearance at X_OG on the hand model's tessellated shapes, which lie inside the exact
// primitives by at most TessellationGap; the left hand sits exactly at X_OL, the right one within
// the arms IK tolerance of X_OR, which moves its points by at most tol_position + tol_rotation * r
// (r: the hand's extent about its grasp frame).
std::array<double, 2> RequiredClearance(const PlannerContext& context, const testing::ReferenceScene& ref,
                                        const std::vector<Pose>& X_OKs_open, const Pose& X_OR) {
  const RobotProfile& profile = context.profile();
  const PlannerOptions& opt = context.options();
  std::array<double, 2> out{};
  for (int h = 0; h < 2; ++h) {
    const Side side = h == 0 ? Side::kLeft : Side::kRight;
    double gap = 0, extent = 0;
    for (int k : profile.hand(side).link_indices) {
      if (!ref.HasShapes(k)) continue;
      gap = std::max(gap, ref.TessellationGap(k, opt.hand_model.cylinder_segments, opt.hand_model.sphere_subdivisions));
      extent = std::max(extent, ref.ExtentAbout(k, X_OKs_open[k].inverse() * X_OR.translation()));
    }
    const double ik = h == 0 ? 0.0 : 1.01 * (opt.ik.tol_position + opt.ik.tol_rotation * extent);
    out[h] = opt.open_hand_clearance - gap - ik - kFclDistanceTol;
  }
  return out;
}

bool Contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

std::vector<Pose> Translated(std::vector<Pose> X_OKs, const Vec3& t_O) {
  for (Pose& X : X_OKs) X.pretranslate(t_O);
  return X_OKs;
}

// The first link of a hand (profile order) with a collision shape.
int FirstHandLinkWithShape(const RobotProfile& profile, const testing::ReferenceScene& ref, Side side) {
  for (int k : profile.hand(side).link_indices)
    if (ref.HasShapes(k)) return k;
  return -1;
}

TEST(Planner, EveryGraspPassesTheReferenceSceneCheck) {
  const Fixture& f = Shared();
  const RobotProfile& profile = *f.profile;
  const std::vector<BimanualGrasp>& grasps = PlannedGrasps();
  ASSERT_EQ(grasps.size(), 4u);
  const testing::ReferenceScene ref(profile, f.object);
  for (const BimanualGrasp& g : grasps) {
    SCOPED_TRACE("attempt " + std::to_string(g.attempt));
    // Open hands at the stored arm joints (no overrides: every finger joint at its open value).
    const std::vector<Pose> X_OKs_open = LinkPosesInO(profile, OpenHands(profile, g.q_robot), {}, g.X_OL);
    const std::array<double, 2> clearance = RequiredClearance(*f.context, ref, X_OKs_open, g.X_OR);
    EXPECT_GT(clearance[0], 0.0);
    EXPECT_GT(clearance[1], 0.0);
    const std::vector<std::string> open = ref.OpenHandsProblems(X_OKs_open, clearance);
    EXPECT_TRUE(open.empty()) << Joined(open);
    // Closed hands as stored (mimic joints decoupled by the closing as overrides).
    const std::vector<Pose> X_OKs_closed = LinkPosesInO(profile, g.q_robot, g.joint_overrides, g.X_OL);
    const std::vector<std::string> closed = ref.ClosedHandsProblems(X_OKs_closed, g.contacts, kContactTol);
    EXPECT_TRUE(closed.empty()) << Joined(closed);
  }
}

TEST(Planner, ReferenceSceneCheckFlagsPerturbedGrasps) {
  const Fixture& f = Shared();
  const RobotProfile& profile = *f.profile;
  const RobotModel& model = profile.model();
  const std::vector<BimanualGrasp>& grasps = PlannedGrasps();
  ASSERT_FALSE(grasps.empty());
  const BimanualGrasp& g = grasps.front();
  const testing::ReferenceScene ref(profile, f.object);
  const std::vector<Pose> X_OKs_open = LinkPosesInO(profile, OpenHands(profile, g.q_robot), {}, g.X_OL);
  const std::vector<Pose> X_OKs_closed = LinkPosesInO(profile, g.q_robot, g.joint_overrides, g.X_OL);
  const std::array<double, 2> clearance = RequiredClearance(*f.context, ref, X_OKs_open, g.X_OR);
  ASSERT_TRUE(ref.OpenHandsProblems(X_OKs_open, clearance).empty());
  ASSERT_TRUE(ref.ClosedHandsProblems(X_OKs_closed, g.contacts, kContactTol).empty());
  const int left = FirstHandLinkWithShape(profile, ref, Side::kLeft);
  const int right = FirstHandLinkWithShape(profile, ref, Side::kRight);
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  // A point of the bar's axis (the bar lies along x, |x| <= 0.3 m, radius 3 cm): inside the object.
  auto on_axis = [](const Vec3& p_O) { return Vec3(std::clamp(p_O.x(), -0.25, 0.25), 0, 0); };

  // 1. The whole robot moved so that the centre of a left-hand shape lies on the bar's axis: that
  //    link touches the object or is inside it.
  {
    const Vec3 c_O = X_OKs_open[left] * ref.ShapeCentre(left);
    const std::vector<std::string> p = ref.OpenHandsProblems(Translated(X_OKs_open, on_axis(c_O) - c_O), clearance);
    EXPECT_TRUE(Contains(p, "open hands: " + model.link(left).name + " / object")) << Joined(p);
  }
  // 2. The open hand's clearance rule: asking for a little more than the left hand keeps fails.
  {
    const double d = ref.HandObjectDistance(0, X_OKs_open);
    EXPECT_GE(d, clearance[0]);
    const std::vector<std::string> p = ref.OpenHandsProblems(X_OKs_open, {d + 1e-4, clearance[1]});
    EXPECT_TRUE(Contains(p, "mm from the object")) << Joined(p);
  }
  // 3. Closed hands, a body link (the left elbow) moved onto the bar's axis.
  {
    const int elbow = model.LinkIndex("Elbow_L");
    ASSERT_TRUE(ref.HasShapes(elbow));
    const Vec3 c_O = X_OKs_closed[elbow] * ref.ShapeCentre(elbow);
    const std::vector<std::string> p =
        ref.ClosedHandsProblems(Translated(X_OKs_closed, on_axis(c_O) - c_O), g.contacts, kContactTol);
    EXPECT_TRUE(Contains(p, "closed hands: body link Elbow_L / object")) << Joined(p);
  }
  // 4. Closed hands, the right hand's links moved so that a shape of it has its centre at a left-hand
  //    shape's centre: the two hands touch (a pair of links of different hands).
  {
    std::vector<Pose> X = X_OKs_closed;
    const Vec3 t_O = X_OKs_closed[left] * ref.ShapeCentre(left) - X_OKs_closed[right] * ref.ShapeCentre(right);
    for (int k : profile.hand(Side::kRight).link_indices) X[k].pretranslate(t_O);
    const std::vector<std::string> p = ref.ClosedHandsProblems(X, g.contacts, kContactTol);
    const std::string a = model.link(std::min(left, right)).name, b = model.link(std::max(left, right)).name;
    EXPECT_TRUE(Contains(p, "self-collision: " + a + " / " + b)) << Joined(p);
  }
  // 4b. Two links of ONE hand made to overlap: a self-collision with open hands, allowed with closed
  //     ones (the fingers of one hand close independently, SceneCollision::kHeld).
  {
    int other = -1;
    for (int k : profile.hand(Side::kLeft).link_indices)
      if (k != left && ref.HasShapes(k) && !profile.IsIgnoredPair(left, k)) other = k;
    ASSERT_GE(other, 0);
    const std::string line = "self-collision: " + model.link(std::min(left, other)).name + " / " +
                             model.link(std::max(left, other)).name;
    for (const bool closed : {false, true}) {
      std::vector<Pose> X = closed ? X_OKs_closed : X_OKs_open;
      X[other].pretranslate(X[left] * ref.ShapeCentre(left) - X[other] * ref.ShapeCentre(other));
      const std::vector<std::string> p =
          closed ? ref.ClosedHandsProblems(X, g.contacts, kContactTol) : ref.OpenHandsProblems(X, clearance);
      EXPECT_EQ(Contains(p, line), !closed) << (closed ? "closed: " : "open: ") << Joined(p);
    }
  }
  // 5. The robot moved 0.5 m away (more than any finger link is long): no contact is on its link.
  {
    const std::vector<std::string> p =
        ref.ClosedHandsProblems(Translated(X_OKs_closed, Vec3(0, 0, 0.5)), g.contacts, kContactTol);
    int far = 0;
    for (const std::string& l : p) far += l.find("mm from its link") != std::string::npos;
    EXPECT_EQ(far, static_cast<int>(g.contacts.size())) << Joined(p);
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
