#include "planner/planner.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "core/error.h"
#include "core/pose.h"
#include "geometry/mesh_analysis.h"
#include "grasp/hand_closing.h"
#include "grasp/hand_model.h"
#include "kinematics/manipulability.h"
#include "planner/bimanual_kinematics.h"
#include "planner/scene_collision.h"
#include "raycast/ray_scene.h"

namespace bigrasp {

Vec3 ObjectCenterOfMass(const TriangleMesh& mesh) {
  const MeshReport report = AnalyzeMesh(mesh);
  Vec3 num = Vec3::Zero();
  double den = 0.0;
  if (report.closed) {  // solid centroid: signed tetrahedra from the origin, per part orientation
    for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
      const Vec3 a = mesh.Corner(t, 0), b = mesh.Corner(t, 1), cc = mesh.Corner(t, 2);
      const double v = a.dot(b.cross(cc)) / 6.0;
      num += v * (a + b + cc) / 4.0;
      den += v;
    }
  }
  if (std::abs(den) < 1e-12) {  // open mesh: area centroid
    num.setZero();
    den = 0.0;
    for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
      const double area = 0.5 * mesh.FaceNormalScaled(t).norm();
      num += area * (mesh.Corner(t, 0) + mesh.Corner(t, 1) + mesh.Corner(t, 2)) / 3.0;
      den += area;
    }
  }
  if (!(std::abs(den) > 0)) Fail("object '", mesh.source, "': zero area; cannot compute a centre of mass");
  return num / den;
}

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

void AttemptStats::Add(const AttemptStats& o) {
  first_draws += o.first_draws;
  reachable += o.reachable;
  pairs += o.pairs;
  ik_solved += o.ik_solved;
  hypotheses += o.hypotheses;
  both_hands_contact += o.both_hands_contact;
  closed_hands_collide += o.closed_hands_collide;
  optimise_reverted += o.optimise_reverted;
  force_closure += o.force_closure;
  clusters += o.clusters;
  zero_volume += o.zero_volume;
  t_total += o.t_total;
  t_ik += o.t_ik;
  t_collision += o.t_collision;
  t_close += o.t_close;
  t_wrench += o.t_wrench;
  t_optimize += o.t_optimize;
  t_cluster += o.t_cluster;
  collision_checks += o.collision_checks;
}

struct PlannerContext::Impl {
  std::shared_ptr<const RobotProfile> profile;
  PlannerOptions options;
  std::vector<GraspCandidate> candidates;
  std::vector<Pose> X_OG[2];
  std::vector<char> usable[2];
  std::shared_ptr<const ReachMap> arms_map;
  BimanualChains chains;
  Chain base_chain;
  HandModel hands[2];
  TriangleMesh object;
  ClosingObject closing;       // Embree scene, feature points and distance bound for hand closing
  MeshCollider hand_collider;  // exact open-hand vs object test
  SceneCollision scene;        // robot vs object, robot vs itself (FCL)
  Vec3 com = Vec3::Zero();
  double rho = 1.0;

  Impl(std::shared_ptr<const RobotProfile> p, const TriangleMesh& obj,
       std::vector<GraspCandidate> cands, std::shared_ptr<const ReachMap> map,
       const PlannerOptions& opt)
      : profile(std::move(p)),
        options(opt),
        candidates(std::move(cands)),
        arms_map(std::move(map)),
        chains(BimanualChains::FromProfile(*profile)),
        base_chain(profile->BaseChain()),
        hands{HandModel::Build(*profile, Side::kLeft), HandModel::Build(*profile, Side::kRight)},
        object(obj),
        closing(obj),
        hand_collider(obj),
        scene(*profile, obj) {
    const int n = static_cast<int>(candidates.size());
    for (int h = 0; h < 2; ++h) {
      const OpenHandClearance clearance(hands[h], closing, obj);
      X_OG[h].resize(n);
      usable[h].assign(n, 0);
      tbb::parallel_for(0, n, [&](int k) {
        for (int i = 0; i <= opt.max_backoffs; ++i) {
          X_OG[h][k] = CandidateGraspFrame(candidates[k], opt.standoff + i * opt.backoff_step, opt.roll);
          if (!HandCollidesOpen(hands[h], hand_collider, X_OG[h][k], &closing.rays()) &&
              clearance.Clear(X_OG[h][k], opt.open_hand_clearance)) {
            usable[h][k] = 1;
            break;
          }
        }
      });
    }
    com = ObjectCenterOfMass(obj);
    rho = 0.0;
    for (const auto& v : obj.vertices) rho = std::max(rho, (v - com).norm());
    if (!(rho > 0)) Fail("plan: object '", obj.source, "' has zero extent");
  }
};

PlannerContext::PlannerContext(std::shared_ptr<const RobotProfile> profile,
                               const TriangleMesh& object_O, std::vector<GraspCandidate> candidates,
                               std::shared_ptr<const ReachMap> arms_map,
                               const PlannerOptions& options)
    : impl_(std::make_unique<Impl>(std::move(profile), object_O, std::move(candidates),
                                   std::move(arms_map), options)) {}
PlannerContext::~PlannerContext() = default;
const RobotProfile& PlannerContext::profile() const { return *impl_->profile; }
const PlannerOptions& PlannerContext::options() const { return impl_->options; }
const std::vector<GraspCandidate>& PlannerContext::candidates() const { return impl_->candidates; }
const std::vector<Pose>& PlannerContext::candidate_frames(int hand) const { return impl_->X_OG[hand]; }
bool PlannerContext::candidate_usable(int hand, int k) const { return impl_->usable[hand][k] != 0; }
const Vec3& PlannerContext::center_of_mass() const { return impl_->com; }
double PlannerContext::torque_scale() const { return impl_->rho; }
const ReachMap* PlannerContext::arms_map() const { return impl_->arms_map.get(); }
const HandModel& PlannerContext::hand(int h) const { return impl_->hands[h]; }
const ClosingObject& PlannerContext::closing_object() const { return impl_->closing; }

struct PlannerWorkspace::Impl {
  explicit Impl(const PlannerContext::Impl& c)
      : bi(c.chains),
        ws_arms(c.chains.arms),
        ws_base(c.base_chain),
        scene(c.scene),
        close{HandClosingWorkspace(c.hands[0]), HandClosingWorkspace(c.hands[1])} {}
  BimanualWorkspace bi;
  ChainWorkspace ws_arms, ws_base;
  SceneCollisionWorkspace scene;
  HandClosingWorkspace close[2];
  ClosingResult closing[2];
  WrenchSpaceWorkspace wrench;
  std::vector<int> gc2;
  VecX q_base;  // base-chain values (BaseInObject)
};

PlannerWorkspace::PlannerWorkspace(const PlannerContext& context)
    : impl_(std::make_unique<Impl>(context.impl())) {}
PlannerWorkspace::~PlannerWorkspace() = default;

namespace {

// X_OB of the robot base for a configuration whose left grasp frame is at X_OL.
Pose BaseInObject(const PlannerContext::Impl& c, const Pose& X_OL, const VecX& q_robot,
                  PlannerWorkspace::Impl& w) {
  const Pose X_OC = CenterOfArmsInObject(c.chains, X_OL, q_robot, w.bi);
  c.base_chain.FromRobotQ(q_robot, &w.q_base);
  const Pose X_BC = ChainForward(c.base_chain, w.q_base, w.ws_base);
  return X_OC * X_BC.inverse();
}

// Lines 10-11: both hands closed at X_OL / X_OR (w.closing[0 / 1]); *contacts = the union of
// their contacts (Contact::hand 0 = left, 1 = right).
void CloseBothHands(const PlannerContext::Impl& c, const Pose& X_OL, const Pose& X_OR, PlannerWorkspace::Impl& w,
                    std::vector<Contact>* contacts) {
  CloseHandFast(c.hands[0], c.closing, X_OL, &w.close[0], &w.closing[0]);
  CloseHandFast(c.hands[1], c.closing, X_OR, &w.close[1], &w.closing[1]);
  *contacts = w.closing[0].contacts;
  for (Contact ct : w.closing[1].contacts) {
    ct.hand = 1;
    contacts->push_back(ct);
  }
  for (size_t i = 0; i < w.closing[0].contacts.size(); ++i) (*contacts)[i].hand = 0;
}

// Line 12 per hypothesis: force closure and epsilon (no hull volume) about the centre of mass.
WrenchSpaceResult ForceClosure(const PlannerContext::Impl& c, const std::vector<Contact>& contacts,
                               PlannerWorkspace::Impl& w) {
  WrenchSpaceOptions per_hypothesis = c.options.wrench;
  per_hypothesis.compute_volume = false;
  return EvaluateGraspWrenchSpace(contacts, c.com, c.rho, per_hypothesis, &w.wrench);
}

}  // namespace

PairEvaluation EvaluateCandidatePair(const PlannerContext& context, int k_left, int k_right,
                                     PlannerWorkspace& workspace) {
  const PlannerContext::Impl& c = context.impl();
  PlannerWorkspace::Impl& w = workspace.impl();
  const int n = static_cast<int>(c.candidates.size());
  if (k_left < 0 || k_left >= n || k_right < 0 || k_right >= n)
    Fail("candidate pair (", k_left, ", ", k_right, ") out of range; the object has ", n, " candidates");
  PairEvaluation e;
  e.X_OL = c.X_OG[0][k_left];
  e.X_OR = c.X_OG[1][k_right];
  e.usable[0] = c.usable[0][k_left] != 0;
  e.usable[1] = c.usable[1][k_right] != 0;
  CloseBothHands(c, e.X_OL, e.X_OR, w, &e.contacts);
  e.closing[0] = w.closing[0];
  e.closing[1] = w.closing[1];
  e.wrench = ForceClosure(c, e.contacts, w);
  return e;
}

AttemptResult RunAttempt(const PlannerContext& context, uint64_t seed, uint64_t attempt,
                         PlannerWorkspace& workspace) {
  const PlannerContext::Impl& c = context.impl();
  PlannerWorkspace::Impl& w = workspace.impl();
  const PlannerOptions& opt = c.options;
  AttemptResult out;
  out.attempt = attempt;
  AttemptStats& st = out.stats;
  const auto t_start = Clock::now();
  Rng rng = Rng::ForStream(seed, attempt);
  const int n = static_cast<int>(c.candidates.size());
  if (n < 2) return out;

  // Line 1: a random candidate whose open hand does not collide with the object.
  int gc1 = -1;
  for (int d = 0; d < opt.max_first_draws; ++d) {
    ++st.first_draws;
    const int k = static_cast<int>(rng.UniformInt(n));
    if (c.usable[0][k]) {  // open-hand collision check, precomputed with the back-off
      gc1 = k;
      break;
    }
  }
  if (gc1 < 0) {
    st.t_total = Seconds(t_start, Clock::now());
    return out;
  }
  const Pose X_OL = c.X_OG[0][gc1];  // line 2
  const Pose X_LO = X_OL.inverse();

  // Line 3: candidates for the right hand that the arms map marks reachable.
  w.gc2.clear();
  if (opt.use_reach_map && c.arms_map) {
    w.gc2 = ReachableCandidates(*c.arms_map, X_OL, c.X_OG[1], opt.reach_query);
  } else {
    for (int k = 0; k < n; ++k) w.gc2.push_back(k);
  }
  w.gc2.erase(std::remove_if(w.gc2.begin(), w.gc2.end(),
                             [&](int k) { return k == gc1 || !c.usable[1][k]; }),
              w.gc2.end());
  st.reachable = static_cast<int>(w.gc2.size());

  VecX q_robot = c.profile->OpenHandsQ();
  VecX q_arms(c.chains.arms.dof());
  const VecX q_open = q_robot;
  // After closing, q_robot holds the closed fingers and `closed` their decoupled mimic joints: the
  // body (the hands hold the object) must stay free of it, and the whole robot free of itself,
  // with the hands as closed.
  JointOverrides closed;
  auto collision_free_body = [&](const VecX& q) {  // hands stay on the object: skip them
    ++st.collision_checks;
    return !c.scene.InCollision(q, closed, BaseInObject(c, X_OL, q, w), SceneCollision::kHeld, w.scene);
  };

  while (!w.gc2.empty() && st.pairs < opt.max_pairs) {  // line 4
    // Lines 5-6: a random remaining candidate, removed.
    const size_t pick = rng.UniformInt(w.gc2.size());
    const int gc2 = w.gc2[pick];
    w.gc2[pick] = w.gc2.back();
    w.gc2.pop_back();
    ++st.pairs;
    const Pose& X_OR = c.X_OG[1][gc2];  // line 7

    // Line 8: IK of the arms chain (random restarts from the attempt's stream).
    auto t0 = Clock::now();
    const IkResult ik = SolveIk(c.chains.arms, X_LO * X_OR, opt.ik, rng, w.ws_arms, &q_arms);
    auto t1 = Clock::now();
    st.t_ik += Seconds(t0, t1);
    if (!ik.ok()) continue;
    ++st.ik_solved;
    q_robot = q_open;
    closed.clear();
    c.chains.arms.ToRobotQ(q_arms, &q_robot);

    // Line 9: the whole robot with open hands against the object and itself.
    ++st.collision_checks;
    const bool collides = c.scene.InCollision(q_robot, BaseInObject(c, X_OL, q_robot, w),
                                              SceneCollision::kAll, w.scene);
    t0 = Clock::now();
    st.t_collision += Seconds(t1, t0);
    if (collides) continue;
    ++st.hypotheses;

    // Lines 10-11: close both hands on the object (Embree ray sweeps).
    std::vector<Contact> contacts;
    CloseBothHands(c, X_OL, X_OR, w, &contacts);
    t1 = Clock::now();
    st.t_close += Seconds(t0, t1);
    if (w.closing[0].contacts.empty() || w.closing[1].contacts.empty()) continue;
    // The closed hands must not hit the body or each other (e.g. the fingertips of two grippers
    // holding a small object side by side). From here on the fingers stay closed.
    for (int h = 0; h < 2; ++h) {
      const std::vector<double>& qh = w.closing[h].hand_joint_values;
      c.hands[h].SetRobotJoints(Eigen::Map<const VecX>(qh.data(), static_cast<Eigen::Index>(qh.size())), &q_robot,
                                &closed);
    }
    if (!collision_free_body(q_robot)) {
      ++st.closed_hands_collide;
      t0 = Clock::now();
      st.t_collision += Seconds(t1, t0);
      continue;
    }
    ++st.both_hands_contact;
    t0 = Clock::now();
    st.t_collision += Seconds(t1, t0);
    t1 = t0;

    // Line 12: force closure of the union of contacts.
    const WrenchSpaceResult gws = ForceClosure(c, contacts, w);
    t0 = Clock::now();
    st.t_wrench += Seconds(t1, t0);
    if (!gws.force_closure) continue;
    ++st.force_closure;

    // Line 13: Algorithm 2. Moves keep the hands on the object; the body must stay free.
    const ArmManipulability before = ComputeArmManipulability(c.chains, q_robot, w.bi);
    const VecX q_unoptimised = q_robot;
    OptimizeManipulability(c.chains, X_OL, X_OR, opt.manip, collision_free_body, w.bi, &q_robot);
    if (q_robot != q_unoptimised) {
      // The robot opens its hands at the grasp before and after holding: the optimised arms must
      // keep the open hands free of the body and each other too (checked once here; the moves
      // were checked with the hands closed). Otherwise the IK solution of line 8 stays.
      VecX q_open_here = q_robot;
      for (int h = 0; h < 2; ++h) c.hands[h].SetRobotOpen(&q_open_here);
      ++st.collision_checks;
      if (c.scene.InCollision(q_open_here, BaseInObject(c, X_OL, q_open_here, w), SceneCollision::kAll, w.scene)) {
        q_robot = q_unoptimised;
        ++st.optimise_reverted;
      }
    }
    t1 = Clock::now();
    st.t_optimize += Seconds(t0, t1);

    // Line 14: the manipulability cluster.
    ++st.clusters;
    const ManipulabilityCluster cluster = ComputeManipulabilityCluster(
        c.chains, X_OL, X_OR, q_robot, opt.cluster, collision_free_body, w.bi);
    t0 = Clock::now();
    st.t_cluster += Seconds(t1, t0);
    if (!(cluster.volume > 0)) {  // line 15
      ++st.zero_volume;
      continue;
    }

    // Line 16: the result. Fingers as closed on the object.
    BimanualGrasp g;
    g.attempt = attempt;
    g.candidate_left = gc1;
    g.candidate_right = gc2;
    g.X_OL = X_OL;
    g.X_OR = X_OR;
    g.X_OC = CenterOfArmsInObject(c.chains, X_OL, q_robot, w.bi);
    g.q_robot = q_robot;  // the fingers as closed
    g.joint_overrides = closed;
    for (int h = 0; h < 2; ++h) {
      const std::vector<double>& qh = w.closing[h].hand_joint_values;
      for (size_t j = 0; j < qh.size(); ++j) g.hand_joints.emplace_back(c.hands[h].hand_joints()[j].name, qh[j]);
    }
    // The same verdict and epsilon; with compute_volume also the hull volume (qhull).
    g.wrench = opt.wrench.compute_volume ? EvaluateGraspWrenchSpace(contacts, c.com, c.rho, opt.wrench, &w.wrench) : gws;
    g.contacts = std::move(contacts);
    g.manip_before = before;
    g.manip = ComputeArmManipulability(c.chains, q_robot, w.bi);
    g.cluster = cluster;
    out.grasp = std::move(g);
    break;
  }
  st.t_total = Seconds(t_start, Clock::now());
  return out;
}

std::vector<std::string> CheckGraspConfiguration(const PlannerContext& context,
                                                 const BimanualGrasp& g) {
  const PlannerContext::Impl& c = context.impl();
  PlannerWorkspace ws(context);
  PlannerWorkspace::Impl& w = ws.impl();
  std::vector<std::string> problems;
  const RobotModel& model = c.profile->model();
  if (!model.WithinLimits(g.q_robot, 1e-9)) problems.push_back("joint values outside the limits");
  // FK through the tree: the relative pose of the two grasp frames and the Center of Arms.
  const auto X_BK = model.ForwardKinematics(g.q_robot);
  const Pose X_BL = c.profile->X_BG(Side::kLeft, X_BK);
  const Pose X_BR = c.profile->X_BG(Side::kRight, X_BK);
  const Pose X_LR = X_BL.inverse() * X_BR;
  const Pose X_LR_stored = g.X_OL.inverse() * g.X_OR;
  const double tol_p = c.options.ik.tol_position * 1.5, tol_r = c.options.ik.tol_rotation * 1.5;
  if (TranslationDistance(X_LR, X_LR_stored) > tol_p || RotationAngle(X_LR, X_LR_stored) > tol_r)
    problems.push_back("FK of the stored joints does not put the right hand where X_OR says");
  const int coa = model.LinkIndex(c.profile->center_of_arms_link());
  const Pose X_OC = g.X_OL * X_BL.inverse() * X_BK[coa];
  if (TranslationDistance(X_OC, g.X_OC) > tol_p || RotationAngle(X_OC, g.X_OC) > tol_r)
    problems.push_back("FK of the stored joints does not put the Center of Arms where X_OC says");
  // Collisions: open hands vs object and the whole robot vs itself.
  VecX q_open = g.q_robot;
  for (int h = 0; h < 2; ++h) c.hands[h].SetRobotOpen(&q_open);
  const Pose X_OB = g.X_OL * X_BL.inverse();
  if (c.scene.InCollision(q_open, X_OB, SceneCollision::kAll, w.scene))
    problems.push_back("the robot (open hands) collides with the object or itself");
  return problems;
}

}  // namespace bigrasp
