#include "planner/planner.h"

#include "grasp/palm_candidates.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "collision/collision.h"
#include "collision/scene_collision.h"
#include "core/error.h"
#include "core/pose.h"
#include "geometry/mesh_analysis.h"
#include "grasp/hand_closing.h"
#include "grasp/hand_model.h"
#include "kinematics/manipulability.h"
#include "planner/bimanual_kinematics.h"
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
  closed_body_collide += o.closed_body_collide;
  closing_first = closing_first || o.closing_first;
  optimise_reverted += o.optimise_reverted;
  coa_rejected += o.coa_rejected;
  physics_dropped += o.physics_dropped;
  force_closure += o.force_closure;
  clusters += o.clusters;
  zero_volume += o.zero_volume;
  contact_off_surface += o.contact_off_surface;
  t_total += o.t_total;
  t_ik += o.t_ik;
  t_collision += o.t_collision;
  t_close += o.t_close;
  t_wrench += o.t_wrench;
  t_optimize += o.t_optimize;
  t_cluster += o.t_cluster;
  collision_checks += o.collision_checks;
}

struct PlannerRobot::Impl {
  Impl(std::shared_ptr<const RobotProfile> p, const HandModelOptions& o)
      : profile(std::move(p)),
        hand_options(o),
        chains(BimanualChains::FromProfile(*profile)),
        base_chain(profile->BaseChain()),
        hands{HandModel::Build(*profile, Side::kLeft, o), HandModel::Build(*profile, Side::kRight, o)} {
    // Collision geometry of each hand link with a mesh (index: HandModel link), for the closed
    // hands' overlap test.
    for (int h = 0; h < 2; ++h) {
      hand_geometry[h].resize(hands[h].num_links());
      for (int li : hands[h].collision_links())
        hand_geometry[h][li] = std::make_unique<CollisionGeometry>(CollisionGeometry::FromMesh(hands[h].links()[li].mesh_K));
    }
  }
  std::shared_ptr<const RobotProfile> profile;
  HandModelOptions hand_options;
  BimanualChains chains;
  Chain base_chain;
  HandModel hands[2];
  std::vector<std::unique_ptr<CollisionGeometry>> hand_geometry[2];
};

PlannerRobot::PlannerRobot(std::shared_ptr<const RobotProfile> profile, const HandModelOptions& hand_model)
    : impl_(std::make_unique<const Impl>(std::move(profile), hand_model)) {}
PlannerRobot::~PlannerRobot() = default;
bool PlannerRobot::Fits(const RobotProfile& profile, const HandModelOptions& o) const {
  const HandModelOptions& m = impl_->hand_options;
  return &profile == impl_->profile.get() && m.sample_spacing == o.sample_spacing &&
         m.sample_group_cell == o.sample_group_cell && m.sample_cluster_cell == o.sample_cluster_cell &&
         m.cylinder_segments == o.cylinder_segments && m.sphere_subdivisions == o.sphere_subdivisions &&
         m.seed == o.seed;
}

namespace {
std::shared_ptr<const PlannerRobot> RobotFor(std::shared_ptr<const RobotProfile> profile, const HandModelOptions& o,
                                             std::shared_ptr<const PlannerRobot> given) {
  if (given && given->Fits(*profile, o)) return given;
  return std::make_shared<const PlannerRobot>(std::move(profile), o);
}
}  // namespace

struct PlannerContext::Impl {
  // First, so the laps below time the members in their order of construction.
  PhaseTimes times;
  PhaseClock clock{&times};
  std::shared_ptr<const RobotProfile> profile;
  PlannerOptions options;
  std::vector<GraspCandidate> candidates;
  std::vector<Pose> X_OG[2];
  std::vector<char> usable[2];
  std::shared_ptr<const ReachMap> arms_map;
  // The robot's part (shared by the objects of a run) and views of it.
  std::shared_ptr<const PlannerRobot> robot;
  const BimanualChains& chains;
  const Chain& base_chain;
  const HandModel* hands;  // [2]
  // Collision geometry of each hand link with a mesh (index: HandModel link), for the closed
  // hands' overlap test.
  const std::vector<std::unique_ptr<CollisionGeometry>>* hand_geometry;  // [2]
  TriangleMesh object;
  ClosingObject closing;       // Embree scene, feature points and distance bound for hand closing
  MeshCollider hand_collider;  // exact open-hand vs object test
  SceneCollision scene;        // robot vs object, robot vs itself (FCL)
  Vec3 com = Vec3::Zero();
  double rho = 1.0;
  // Each hand closed at each candidate frame, computed on first use by whichever thread needs it
  // (a closing depends on the hand and X_OG only, so every thread would compute the same result).
  mutable std::unique_ptr<std::once_flag[]> closed_once[2];
  mutable std::vector<ClosingResult> closed[2];
  // The closings come before the IK (RunAttempt) when the hands have few usable candidates.
  bool closing_first = false;
  // The object for point distances (stored contacts on the object, stored_contact_tolerance).
  CollisionGeometry object_geometry;
  CollisionGeometry point = CollisionGeometry::Sphere(1e-6);

  // Palm candidates (GraspCandidate::kPalm): the palm's patch contacts at X_OG[h][k] (empty for
  // medial candidates); the closing adds them to the fingers' (grasp/palm_candidates.h).
  std::vector<PalmPlacement> palm[2];

  const ClosingResult& Closed(int h, int k, HandClosingWorkspace* ws) const {
    std::call_once(closed_once[h][k], [&] {
      ClosingResult& r = closed[h][k];
      if (candidates[k].type == GraspCandidate::kPalm) {
        // A press: the open hand is the paddle, its patch the contacts (grasp/palm_candidates.h).
        const PalmPlacement& pp = palm[h][k];
        const VecX v = hands[h].open();
        r.finger_joint_values.assign(v.data(), v.data() + v.size());
        const VecX q = hands[h].JointValues(v);
        r.hand_joint_values.assign(q.data(), q.data() + q.size());
        r.contacts = pp.contacts;
        r.contact_hand_link = pp.contact_hand_link;
        r.queries = 0;
      } else {
        CloseHandFast(hands[h], closing, X_OG[h][k], ws, &r, options.closing);
      }
    });
    return closed[h][k];
  }

  Impl(std::shared_ptr<const RobotProfile> p, const TriangleMesh& obj,
       std::vector<GraspCandidate> cands, std::shared_ptr<const ReachMap> map,
       const PlannerOptions& opt, std::shared_ptr<const PlannerRobot> given)
      : profile(std::move(p)),
        options(opt),
        candidates(std::move(cands)),
        arms_map(std::move(map)),
        robot(RobotFor(profile, opt.hand_model, std::move(given))),
        chains(robot->impl().chains),
        base_chain(robot->impl().base_chain),
        hands(robot->impl().hands),
        hand_geometry(robot->impl().hand_geometry),
        // (a, b) laps the member before, then constructs this one from b
        object((clock.Lap("robot"), obj)),
        closing((clock.Lap("copy"), obj), opt.closing_object),
        hand_collider((clock.Lap("closing"), obj)),
        scene((clock.Lap("collider"), *profile), obj),
        object_geometry((clock.Lap("scene"), CollisionGeometry::FromMesh(obj))) {
    clock.Lap("object_geometry");
    const int n = static_cast<int>(candidates.size());
    for (int h = 0; h < 2; ++h) {
      const OpenHandClearance clearance(hands[h], closing, obj);
      X_OG[h].resize(n);
      usable[h].assign(n, 0);
      palm[h].resize(n);
      const bool any_palm = std::any_of(candidates.begin(), candidates.end(),
                                        [](const GraspCandidate& c) { return c.type == GraspCandidate::kPalm; });
      const PalmSurface palm_surface = any_palm ? PalmSurface::Of(hands[h], opt.palm.point_spacing) : PalmSurface{};
      tbb::parallel_for(0, n, [&](int k) {
        if (candidates[k].type == GraspCandidate::kPalm) {
          palm[h][k] = PlacePalm(hands[h], palm_surface, closing.rays(), hand_collider, candidates[k], opt.roll, opt.palm);
          for (Contact& ct : palm[h][k].contacts) ct.hand = h;
          X_OG[h][k] = palm[h][k].X_OG;
          usable[h][k] = palm[h][k].ok;
          return;
        }
        if (hands[h].num_fingers() == 0) return;  // a palm-only hand cannot close on a medial candidate
        usable[h][k] = PlaceOpenHand(hands[h], hand_collider, closing.rays(), clearance, opt,
                                     [&](double s) { return CandidateGraspFrame(candidates[k], s, opt.roll); },
                                     &X_OG[h][k]);
      });
    }
    clock.Lap("placement");
    for (int h = 0; h < 2; ++h) {
      closed[h].resize(n);
      closed_once[h] = std::make_unique<std::once_flag[]>(static_cast<size_t>(std::max(n, 1)));
    }
    int usable_max = 0;
    for (int h = 0; h < 2; ++h) usable_max = std::max(usable_max, static_cast<int>(std::count(usable[h].begin(), usable[h].end(), 1)));
    closing_first = usable_max <= opt.closing_first_max_candidates;
    com = ObjectCenterOfMass(obj);
    rho = 0.0;
    for (const auto& v : obj.vertices) rho = std::max(rho, (v - com).norm());
    if (!(rho > 0)) Fail("plan: object '", obj.source, "' has zero extent");
    clock.Lap("closed");
  }
};

PlannerContext::PlannerContext(std::shared_ptr<const RobotProfile> profile,
                               const TriangleMesh& object_O, std::vector<GraspCandidate> candidates,
                               std::shared_ptr<const ReachMap> arms_map,
                               const PlannerOptions& options, std::shared_ptr<const PlannerRobot> robot)
    : impl_(std::make_unique<Impl>(std::move(profile), object_O, std::move(candidates),
                                   std::move(arms_map), options, std::move(robot))) {}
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
const PhaseTimes& PlannerContext::setup_times() const { return impl_->times; }
bool PlannerContext::closing_first() const { return impl_->closing_first; }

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
  WrenchSpaceWorkspace wrench;
  std::vector<Pose> X_GK[2];  // closed hands' link poses in their grasp frames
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

// The largest distance of a contact from the object surface or from the surface of its link posed
// by FK of q_robot (with the closed hands' overrides), m: what the independent re-check measures
// for a stored row (query/recheck.h). Both use the links' collision meshes (LinkCollisionMesh).
double WorstContactOffset(const PlannerContext::Impl& c, const std::vector<Contact>& contacts, const Pose& X_OL,
                          const VecX& q_robot, const JointOverrides& overrides, PlannerWorkspace::Impl& w) {
  const std::vector<Pose> X_BK = c.profile->model().ForwardKinematics(q_robot, overrides);
  const Pose X_OB = BaseInObject(c, X_OL, q_robot, w);
  double worst = 0.0;
  Pose X_p = Pose::Identity();
  for (const Contact& ct : contacts) {
    X_p.translation() = ct.p_O;
    worst = std::max(worst, Distance(c.point, X_p, c.object_geometry, Pose::Identity()) + 1e-6);
    const int h = ct.hand;
    const CollisionGeometry* geometry = nullptr;
    for (int li = 0; li < c.hands[h].num_links() && !geometry; ++li) {
      if (c.hands[h].links()[li].link == ct.link) geometry = c.hand_geometry[h][li].get();
    }
    if (!geometry) return std::numeric_limits<double>::infinity();  // a contact on no hand link
    worst = std::max(worst, Distance(c.point, X_p, *geometry, X_OB * X_BK[ct.link]) + 1e-6);
  }
  return worst;
}

// Lines 10-11: the left hand closed at candidate k_left, the right at k_right (cached per
// candidate); *contacts = the union of their contacts (Contact::hand 0 = left, 1 = right).
void CloseBothHands(const PlannerContext::Impl& c, int k_left, int k_right, PlannerWorkspace::Impl& w,
                    const ClosingResult* closed[2], std::vector<Contact>* contacts) {
  closed[0] = &c.Closed(0, k_left, &w.close[0]);
  closed[1] = &c.Closed(1, k_right, &w.close[1]);
  *contacts = closed[0]->contacts;
  for (Contact ct : closed[1]->contacts) {
    ct.hand = 1;
    contacts->push_back(ct);
  }
  for (size_t i = 0; i < closed[0]->contacts.size(); ++i) (*contacts)[i].hand = 0;
}

// True when a link of the closed left hand at X_OL touches a link of the closed right hand at X_OR
// (link pairs the profile ignores excepted): bounding spheres, then FCL.
bool ClosedHandsOverlap(const PlannerContext::Impl& c, const Pose& X_OL, const Pose& X_OR,
                        const ClosingResult* const closed[2], PlannerWorkspace::Impl& w) {
  for (int h = 0; h < 2; ++h) {
    const std::vector<double>& qh = closed[h]->hand_joint_values;
    c.hands[h].LinkPoses(Eigen::Map<const VecX>(qh.data(), static_cast<Eigen::Index>(qh.size())), &w.X_GK[h]);
  }
  const HandModel& left = c.hands[0];
  const HandModel& right = c.hands[1];
  for (int a : left.collision_links()) {
    const HandLink& la = left.links()[a];
    const Pose X_OKa = X_OL * w.X_GK[0][a];
    for (int b : right.collision_links()) {
      const HandLink& lb = right.links()[b];
      const Pose X_OKb = X_OR * w.X_GK[1][b];
      if ((X_OKa.translation() - X_OKb.translation()).norm() > la.bounding_radius + lb.bounding_radius) continue;
      if (c.profile->IsIgnoredPair(la.link, lb.link)) continue;
      if (Collide(*c.hand_geometry[0][a], X_OKa, *c.hand_geometry[1][b], X_OKb)) return true;
    }
  }
  return false;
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
  const ClosingResult* closed[2];
  CloseBothHands(c, k_left, k_right, w, closed, &e.contacts);
  e.closing[0] = *closed[0];
  e.closing[1] = *closed[1];
  e.wrench = ForceClosure(c, e.contacts, w);
  return e;
}

// Line 1: a random candidate whose open hand does not collide with the object (-1: none in
// max_first_draws draws).
int DrawFirstCandidate(const PlannerContext::Impl& c, Rng& rng, AttemptStats* st) {
  const int n = static_cast<int>(c.candidates.size());
  for (int d = 0; d < c.options.max_first_draws; ++d) {
    ++st->first_draws;
    const int k = static_cast<int>(rng.UniformInt(n));
    if (c.usable[0][k]) return k;  // open-hand collision check, precomputed with the back-off
  }
  return -1;
}

// Line 3: the candidates for the right hand that the arms map marks reachable from gc1's frame
// (all without a map), usable by the right hand, into w->gc2.
void RightCandidates(const PlannerContext::Impl& c, int gc1, const Pose& X_OL, PlannerWorkspace::Impl* w) {
  const PlannerOptions& opt = c.options;
  w->gc2.clear();
  if (opt.use_reach_map && c.arms_map) {
    w->gc2 = ReachableCandidates(*c.arms_map, X_OL, c.X_OG[1], opt.reach_query);
  } else {
    for (int k = 0; k < static_cast<int>(c.candidates.size()); ++k) w->gc2.push_back(k);
  }
  w->gc2.erase(std::remove_if(w->gc2.begin(), w->gc2.end(), [&](int k) { return k == gc1 || !c.usable[1][k]; }),
               w->gc2.end());
}

// Lines 12-16 for a collision-free hypothesis whose hands both closed: force closure of the union
// of contacts, Algorithm 2, plan --rest's robot-pose check, the manipulability cluster, the stored
// contacts' distances; the grasp, or nullopt when one of them rejects it (counted in *st).
std::optional<BimanualGrasp> FinishHypothesis(const PlannerContext::Impl& c, PlannerWorkspace::Impl& w,
                                              uint64_t attempt, int gc1, int gc2, const Pose& X_OL, const Pose& X_OR,
                                              const ClosingResult* const closed_hands[2],
                                              std::vector<Contact> contacts, VecX q_robot,
                                              const JointOverrides& closed,
                                              const std::function<bool(const VecX&)>& collision_free_body,
                                              AttemptStats* st_out) {
  const PlannerOptions& opt = c.options;
  AttemptStats& st = *st_out;
  auto t1 = Clock::now();
  auto t0 = t1;

  // Line 12: force closure of the union of contacts.
  const WrenchSpaceResult gws = ForceClosure(c, contacts, w);
  t0 = Clock::now();
  st.t_wrench += Seconds(t1, t0);
  if (!gws.force_closure) return std::nullopt;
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

  // plan --rest: the Center of Arms pose must be one the robot reaches (PlannerOptions::accept_coa).
  if (opt.accept_coa && !opt.accept_coa(CenterOfArmsInObject(c.chains, X_OL, q_robot, w.bi))) {
    ++st.coa_rejected;
    return std::nullopt;
  }

  // Line 14: the manipulability cluster.
  ++st.clusters;
  const ManipulabilityCluster cluster = ComputeManipulabilityCluster(
      c.chains, X_OL, X_OR, q_robot, opt.cluster, collision_free_body, w.bi);
  t0 = Clock::now();
  st.t_cluster += Seconds(t1, t0);
  if (!(cluster.volume > 0)) {  // line 15
    ++st.zero_volume;
    return std::nullopt;
  }

  // What is stored is what the re-check accepts: every contact on the object and on its link
  // as FK of the stored joints poses it (a patch centre on a curved link can lie off it).
  if (WorstContactOffset(c, contacts, X_OL, q_robot, closed, w) > opt.stored_contact_tolerance) {
    ++st.contact_off_surface;
    return std::nullopt;
  }

  // Line 16: the result. Fingers as closed on the object.
  BimanualGrasp g;
  g.attempt = attempt;
  g.candidate_left = gc1;
  g.candidate_right = gc2;
  g.palm_left = c.candidates[gc1].type == GraspCandidate::kPalm;
  g.palm_right = c.candidates[gc2].type == GraspCandidate::kPalm;
  g.X_OL = X_OL;
  g.X_OR = X_OR;
  g.X_OC = CenterOfArmsInObject(c.chains, X_OL, q_robot, w.bi);
  g.q_robot = q_robot;  // the fingers as closed
  g.joint_overrides = closed;
  for (int h = 0; h < 2; ++h) {
    const std::vector<double>& qh = closed_hands[h]->hand_joint_values;
    for (size_t j = 0; j < qh.size(); ++j) g.hand_joints.emplace_back(c.hands[h].hand_joints()[j].name, qh[j]);
  }
  // The same verdict and epsilon; with compute_volume also the hull volume (qhull).
  g.wrench = opt.wrench.compute_volume ? EvaluateGraspWrenchSpace(contacts, c.com, c.rho, opt.wrench, &w.wrench) : gws;
  g.contacts = std::move(contacts);
  g.manip_before = before;
  g.manip = ComputeArmManipulability(c.chains, q_robot, w.bi);
  g.cluster = cluster;
  // plan --validate: the physics check (PlannerOptions::accept_grasp).
  if (opt.accept_grasp && !opt.accept_grasp(g)) {
    ++st.physics_dropped;
    return std::nullopt;
  }
  return g;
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
  st.closing_first = c.closing_first;
  const int n = static_cast<int>(c.candidates.size());
  if (n < 2) return out;

  const int gc1 = DrawFirstCandidate(c, rng, &st);  // line 1
  if (gc1 < 0) {
    st.t_total = Seconds(t_start, Clock::now());
    return out;
  }
  const Pose X_OL = c.X_OG[0][gc1];  // line 2
  const Pose X_LO = X_OL.inverse();

  RightCandidates(c, gc1, X_OL, &w);  // line 3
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

    // Lines 8-11. A closing depends only on the hand and its grasp frame, so it is computed once
    // per candidate (cached). With few candidates (c.closing_first) every closing is soon cached
    // and nearly free: the closings then come first and a pair whose hands cannot both touch the
    // object, or whose closed hands touch each other (both hands are fixed to the object), needs
    // no IK. With many candidates most pairs would close hands never closed before, costlier than
    // the IK that rejects most of them: the paper's order (IK, collision, closing) stays. The
    // accepted pairs are the same either way; only the order of the checks differs.
    std::vector<Contact> contacts;
    const ClosingResult* closed_hands[2] = {nullptr, nullptr};
    // Lines 10-11: both hands closed, with contacts on both, the closed hands apart.
    auto close_hands = [&]() {
      const auto t_a = Clock::now();
      CloseBothHands(c, gc1, gc2, w, closed_hands, &contacts);
      bool ok = !closed_hands[0]->contacts.empty() && !closed_hands[1]->contacts.empty();
      if (ok && ClosedHandsOverlap(c, X_OL, X_OR, closed_hands, w)) {
        ++st.closed_hands_collide;
        ok = false;
      }
      st.t_close += Seconds(t_a, Clock::now());
      return ok;
    };
    // Line 8: IK of the arms chain (random restarts from the attempt's stream).
    auto solve_ik = [&]() {
      const auto t_a = Clock::now();
      const IkResult ik = SolveIk(c.chains.arms, X_LO * X_OR, opt.ik, rng, w.ws_arms, &q_arms);
      st.t_ik += Seconds(t_a, Clock::now());
      if (!ik.ok()) return false;
      ++st.ik_solved;
      q_robot = q_open;
      closed.clear();
      c.chains.arms.ToRobotQ(q_arms, &q_robot);
      return true;
    };
    // Line 9: the whole robot with open hands against the object and itself.
    auto open_hands_free = [&]() {
      const auto t_a = Clock::now();
      ++st.collision_checks;
      const bool collides =
          c.scene.InCollision(q_robot, BaseInObject(c, X_OL, q_robot, w), SceneCollision::kAll, w.scene);
      st.t_collision += Seconds(t_a, Clock::now());
      return !collides;
    };
    // With the hands as closed (their joint values in the configuration, mimic joints as
    // overrides): the body against the object and the robot against itself, but for pairs within
    // one hand (SceneCollision::kHeld); closed fingers must not hit the arms, the torso or the
    // other hand. From here on the fingers stay closed.
    auto closed_hands_free = [&]() {
      const auto t_a = Clock::now();
      for (int h = 0; h < 2; ++h) {
        const std::vector<double>& qh = closed_hands[h]->hand_joint_values;
        c.hands[h].SetRobotJoints(Eigen::Map<const VecX>(qh.data(), static_cast<Eigen::Index>(qh.size())), &q_robot,
                                  &closed);
      }
      const bool ok = collision_free_body(q_robot);
      if (!ok) ++st.closed_body_collide;
      st.t_collision += Seconds(t_a, Clock::now());
      return ok;
    };
    if (c.closing_first) {
      if (!close_hands()) continue;
      ++st.both_hands_contact;
      if (!solve_ik() || !open_hands_free() || !closed_hands_free()) continue;
      ++st.hypotheses;
    } else {
      if (!solve_ik() || !open_hands_free()) continue;
      ++st.hypotheses;  // the paper's hypotheses: IK solved and collision free, hands then closed
      if (!close_hands() || !closed_hands_free()) continue;
      ++st.both_hands_contact;
    }
    std::optional<BimanualGrasp> g = FinishHypothesis(c, w, attempt, gc1, gc2, X_OL, X_OR, closed_hands,
                                                      std::move(contacts), q_robot, closed, collision_free_body, &st);
    if (!g) continue;
    out.grasp = std::move(*g);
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
  const Pose X_OB = c.profile->BaseInObject(g.X_OL, X_BK);
  if (c.scene.InCollision(q_open, X_OB, SceneCollision::kAll, w.scene))
    problems.push_back("the robot (open hands) collides with the object or itself");
  return problems;
}

}  // namespace bigrasp
