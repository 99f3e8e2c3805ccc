#include "query/query.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "geometry/mesh_io.h"
#include "kinematics/ik.h"
#include "planner/bimanual_kinematics.h"
#include "query/grasp_summaries.h"
#include "reach/robot_maps.h"

namespace bigrasp::query {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kUnbounded = 1e12;  // m: "no bound" for the free axes of a box

db::ObjectRecord FindObjectOrFail(const db::GraspDb& db, const std::string& name) {
  std::optional<db::ObjectRecord> obj = db.FindObject(name);  // name is a bound parameter
  if (!obj) Fail("query '", db.path(), "': no object named '", name, "'");
  return *obj;
}

void CheckBaseMap(const ReachMap& map, const RobotProfile& profile) {
  if (map.info().chain != ReachChainName(ReachChainKind::kBase))
    Fail("query: base map is a '", map.info().chain, "' map; expected a 'base' map (bigrasp reach build --chain base)");
  if (map.info().profile_sha256 != RobotReachHash(profile))
    Fail("query: base map was built for another robot profile than '", profile.profile_path(), "'");
}

void CheckOptions(const QueryOptions& o) {
  if (o.probes < 1) Fail("query: probes must be >= 1 (got ", o.probes, ")");
  if (o.top < 0) Fail("query: top must be >= 0 (got ", o.top, ")");
  if (!(o.max_cluster_translation >= 0)) Fail("query: max_cluster_translation must be >= 0");
  if (o.min_epsilon && !std::isfinite(*o.min_epsilon)) Fail("query: min epsilon must be finite");
}

// Axis-aligned bounding box in O of the box b_B (in B) moved by X_OB.
db::Box3 BoxInOtherFrame(const db::Box3& b_B, const Pose& X_OB) {
  db::Box3 out;
  out.min = Vec3::Constant(std::numeric_limits<double>::infinity());
  out.max = -out.min;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p_B((c & 1) ? b_B.max.x() : b_B.min.x(), (c & 2) ? b_B.max.y() : b_B.min.y(),
                   (c & 4) ? b_B.max.z() : b_B.min.z());
    const Vec3 p_O = X_OB * p_B;
    out.min = out.min.cwiseMin(p_O);
    out.max = out.max.cwiseMax(p_O);
  }
  return out;
}

// Interpolated pose between a and b at t in [0, 1] (translation lerp, rotation slerp).
Pose Interpolate(const Pose& a, const Pose& b, double t) {
  Pose X = Pose::Identity();
  X.translation() = (1 - t) * a.translation() + t * b.translation();
  X.linear() = Quat(a.linear()).slerp(t, Quat(b.linear())).toRotationMatrix();
  return X;
}

}  // namespace

std::vector<Vec6> ProbeOffsets(int n, uint64_t seed) {
  std::vector<Vec6> out;
  if (n <= 0) return out;
  out.push_back(Vec6::Zero());
  for (int i = 0; i < 6 && static_cast<int>(out.size()) < n; ++i) {
    for (int s = -1; s <= 1 && static_cast<int>(out.size()) < n; s += 2) {
      Vec6 u = Vec6::Zero();
      u[i] = s;
      out.push_back(u);
    }
  }
  for (int k = static_cast<int>(out.size()); k < n; ++k) {
    Rng rng = Rng::ForStream(seed, static_cast<uint64_t>(k));
    Vec6 u;
    for (int i = 0; i < 6; ++i) u[i] = rng.Normal();
    // Uniform in the 6-ball: direction times radius U^(1/6).
    const double r = std::pow(rng.Uniform(), 1.0 / 6.0);
    const double norm = u.norm();
    out.push_back(norm > 0 ? Vec6(u * (r / norm)) : Vec6::Zero());
  }
  return out;
}

Pose ProbePose(const Pose& X_BC, const std::array<double, db::kClusterExtents>& e, const Vec6& u) {
  Vec6 d;
  for (int i = 0; i < 6; ++i) d[i] = u[i] * (u[i] >= 0 ? e[2 * i + 1] : -e[2 * i]);
  Pose X_CP = Pose::Identity();
  X_CP.translation() = d.head<3>();
  X_CP.linear() = RotationExp(d.tail<3>());
  return X_BC * X_CP;
}

db::Box3 ReachedPositionBounds(const ReachMap& map) {
  db::Box3 box;
  box.min = Vec3::Constant(1.0);
  box.max = Vec3::Constant(-1.0);
  if (map.num_cells() == 0) return box;
  const ReachGrid& g = map.grid();
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<uint64_t> planes = map.CellsPerPlane(axis);
    int first = -1, last = -1;
    for (int i = 0; i < static_cast<int>(planes.size()); ++i) {
      if (planes[i] == 0) continue;
      if (first < 0) first = i;
      last = i;
    }
    // Cell i covers [lower + i * cell, lower + (i + 1) * cell); a margin covers rounding.
    const double margin = 1e-9 + 1e-12 * std::abs(g.lower[axis]);
    box.min[axis] = g.lower[axis] + first * g.cell_size - margin;
    box.max[axis] = g.lower[axis] + (last + 1) * g.cell_size + margin;
  }
  return box;
}

namespace {
// The predicate on the fields it needs (shared by EvaluateGrasp and the lean read path).
bool EvaluateProbes(const ReachMap& map, const Pose& X_BO, const db::PoseRecord& X_OC,
                    const std::array<double, db::kClusterExtents>& extents, const std::vector<Vec6>& probes,
                    const QueryOptions& o, QueryHit* hit) {
  const Pose X_BC = X_BO * X_OC.ToPose();
  hit->X_BC = X_BC;
  hit->reachable_probes = 0;
  hit->best_probe = -1;
  hit->best_count = 0;
  for (int k = 0; k < static_cast<int>(probes.size()); ++k) {
    const Pose X_BP = ProbePose(X_BC, extents, probes[k]);
    const uint32_t count = o.free_xy ? map.CountFreeXY(X_BP) : map.Count(X_BP);
    if (count >= o.min_count && count > 0) ++hit->reachable_probes;
    if (count > hit->best_count) {
      hit->best_count = count;
      hit->best_probe = k;
    }
  }
  return hit->reachable_probes > 0;
}
}  // namespace

bool EvaluateGrasp(const ReachMap& map, const Pose& X_BO, const db::GraspRecord& g,
                   const std::vector<Vec6>& probes, const QueryOptions& o, QueryHit* hit) {
  hit->grasp_id = g.id;
  hit->attempt = g.attempt;
  hit->epsilon = g.epsilon;
  hit->manip_left = g.manip_left;
  hit->manip_right = g.manip_right;
  hit->cluster_volume = g.cluster_volume;
  return EvaluateProbes(map, X_BO, g.X_OC, g.cluster_extents, probes, o, hit);
}

std::vector<RestPoseMatch> MatchRestPoses(const std::vector<db::RestPoseRecord>& poses, const Mat3& R_BO,
                                          double tolerance, RestPoseMatch* nearest) {
  const Vec3 g_O = R_BO.transpose() * Vec3(0, 0, -1);
  std::vector<RestPoseMatch> out;
  if (nearest) *nearest = {-1, 0};
  for (const db::RestPoseRecord& r : poses) {
    const Vec3 n_O = r.X_SO.ToPose().linear().transpose() * Vec3(0, 0, -1);
    const RestPoseMatch m{r.pose, std::acos(std::clamp(n_O.dot(g_O), -1.0, 1.0))};
    if (nearest && (nearest->pose < 0 || m.angle < nearest->angle)) *nearest = m;
    if (m.angle <= tolerance) out.push_back(m);
  }
  std::sort(out.begin(), out.end(), [](const RestPoseMatch& a, const RestPoseMatch& b) {
    return a.angle != b.angle ? a.angle < b.angle : a.pose < b.pose;
  });
  return out;
}

QueryResult RunQuery(const db::GraspDb& db, const RobotProfile& profile, const ReachMap& base_map,
                     const Pose& X_BO, const QueryOptions& o) {
  const auto t0 = Clock::now();
  CheckOptions(o);
  CheckBaseMap(base_map, profile);
  const db::ObjectRecord obj = FindObjectOrFail(db, o.object);
  QueryResult result;
  result.object_id = obj.id;
  const std::vector<Vec6> probes = ProbeOffsets(o.probes, o.probe_seed);

  std::vector<QueryHit> hits;
  auto rest_ok = [&](const detail::GraspSummary& g) {
    return !o.rest_poses || !g.rest_pose ||
           std::find(o.rest_poses->begin(), o.rest_poses->end(), *g.rest_pose) != o.rest_poses->end();
  };
  auto visit = [&](const detail::GraspSummary& g) {
    if (!rest_ok(g)) return;  // planned for another resting pose
    ++result.stats.candidates;
    QueryHit hit;
    hit.grasp_id = g.id;
    hit.attempt = g.attempt;
    hit.epsilon = g.epsilon;
    hit.manip_left = g.manip_left;
    hit.manip_right = g.manip_right;
    hit.cluster_volume = g.cluster_volume;
    if (EvaluateProbes(base_map, X_BO, g.X_OC, g.cluster_extents, probes, o, &hit)) hits.push_back(hit);
  };
  // The lean read path (only the predicate's and the score's columns), same rows as the db layer's.
  const detail::GraspSummaryReader reader(db.path());
  if (o.use_rtree) {
    db::Box3 box_B = o.base_bounds_B ? *o.base_bounds_B : ReachedPositionBounds(base_map);
    if (o.free_xy) {
      box_B.min.head<2>().setConstant(-kUnbounded);
      box_B.max.head<2>().setConstant(kUnbounded);
    }
    // Every probe position lies within max_cluster_translation of p_BC (|R d| = |d| <= the largest
    // extent), so a grasp whose p_BC is outside the grown box has no probe in a reached cell.
    box_B.min.array() -= o.max_cluster_translation;
    box_B.max.array() += o.max_cluster_translation;
    result.stats.box_O = BoxInOtherFrame(box_B, X_BO.inverse());
    result.stats.object_grasps = o.rest_poses ? reader.CountObjectGrasps(obj.id, o.min_epsilon, *o.rest_poses)
                                              : reader.CountObjectGrasps(obj.id, o.min_epsilon);
    if ((box_B.min.array() <= box_B.max.array()).all() && result.stats.object_grasps > 0) {
      // Cost-based: the R*Tree join touches every entry in the box (of all objects), the scan every
      // grasp of the object; both counts are index-only, and the box count stops at the object's
      // count (all the decision needs). Both give the same rows (exact box test).
      const int64_t in_box = reader.CountRtreeBox(result.stats.box_O, result.stats.object_grasps);
      result.stats.rtree_used = in_box < result.stats.object_grasps;
      if (in_box > 0) reader.ForEach(obj.id, o.min_epsilon, result.stats.box_O, result.stats.rtree_used, visit);
    }
  } else {
    result.stats.box_O.min = Vec3::Constant(-std::numeric_limits<double>::infinity());
    result.stats.box_O.max = Vec3::Constant(std::numeric_limits<double>::infinity());
    reader.ForEach(obj.id, o.min_epsilon, std::nullopt, false, visit);
    result.stats.object_grasps = result.stats.candidates;
  }

  // Score: product of normalised epsilon, min arm manipulability, cluster volume, probe fraction.
  double max_eps = 0, max_manip = 0, max_vol = 0;
  for (const QueryHit& h : hits) {
    max_eps = std::max(max_eps, h.epsilon);
    max_manip = std::max(max_manip, std::min(h.manip_left, h.manip_right));
    max_vol = std::max(max_vol, h.cluster_volume);
  }
  auto ratio = [](double v, double m) { return m > 0 ? std::max(0.0, v) / m : 1.0; };
  for (QueryHit& h : hits) {
    h.score = ratio(h.epsilon, max_eps) * ratio(std::min(h.manip_left, h.manip_right), max_manip) *
              ratio(h.cluster_volume, max_vol) *
              (static_cast<double>(h.reachable_probes) / static_cast<double>(probes.size()));
  }
  std::sort(hits.begin(), hits.end(), [](const QueryHit& a, const QueryHit& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.grasp_id < b.grasp_id;
  });
  result.stats.reachable = static_cast<int64_t>(hits.size());
  if (o.top > 0 && static_cast<int>(hits.size()) > o.top) hits.resize(o.top);
  result.hits = std::move(hits);
  result.stats.seconds = Since(t0);
  return result;
}

// ---- whole-body solve -----------------------------------------------------------------------------

const char* SolveStatusName(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kInCollision: return "in_collision";
    case SolveStatus::kNotReached: break;
  }
  return "not_reached";
}

TriangleMesh LoadObjectMesh(const db::ObjectRecord& object, const std::string& override_path) {
  const std::string path = override_path.empty() ? object.mesh_path : override_path;
  if (path.empty())
    Fail("query --solve: object '", object.name, "' has no mesh path in the database; pass --object-mesh PATH",
         " or --no-collision-check");
  MeshLoadOptions lo;
  lo.scale = object.scale > 0 ? object.scale : 1.0;
  try {
    return LoadMesh(path, lo);
  } catch (const Error& e) {
    Fail("query --solve: object '", object.name, "': ", e.what(),
         override_path.empty() ? " (mesh path from the database; pass --object-mesh PATH or --no-collision-check)"
                               : " (--object-mesh)");
  }
}

namespace {

struct SolveContext {
  const RobotProfile& profile;
  BimanualChains chains;
  Chain base;
  BimanualWorkspace bws;
  ChainWorkspace base_ws;
  explicit SolveContext(const RobotProfile& p)
      : profile(p), chains(BimanualChains::FromProfile(p)), base(p.BaseChain()), bws(chains),
        base_ws(base) {}
};

// Moves the arms' Center of Arms from X_OC_from to X_OC_to in steps; *X_OC_reached is the last
// pose the arms could follow. Returns true if the whole path was followed.
bool MoveArmsToward(SolveContext& c, const db::GraspRecord& g, const Pose& X_OC_from,
                    const Pose& X_OC_to, const SolveOptions& o, VecX* q_robot, Pose* X_OC_reached) {
  const Pose X_OL = g.X_OL.ToPose(), X_OR = g.X_OR.ToPose();
  const int n = std::max({1, static_cast<int>(std::ceil(TranslationDistance(X_OC_from, X_OC_to) / o.step_translation)),
                          static_cast<int>(std::ceil(RotationAngle(X_OC_from, X_OC_to) / o.step_rotation))});
  ArmResolveOptions ro;
  *X_OC_reached = X_OC_from;
  for (int i = 1; i <= n; ++i) {
    const Pose X_OC_i = Interpolate(X_OC_from, X_OC_to, static_cast<double>(i) / n);
    if (!ResolveArmsForCenterOfArms(c.chains, X_OL, X_OR, X_OC_i, ro, c.bws, q_robot)) return false;
    *X_OC_reached = X_OC_i;
  }
  return true;
}

void Verify(const SolveContext& c, const db::GraspRecord& g, const Pose& X_BO, const SolveOptions& o,
            WholeBodySolution* s) {
  const RobotModel& model = c.profile.model();
  const std::vector<Pose> X_BK = model.ForwardKinematics(s->q_robot, s->joint_overrides);
  const Pose X_BL = c.profile.X_BG(Side::kLeft, X_BK), X_BR = c.profile.X_BG(Side::kRight, X_BK);
  const Pose X_BL_goal = X_BO * g.X_OL.ToPose(), X_BR_goal = X_BO * g.X_OR.ToPose();
  s->left_position_error = TranslationDistance(X_BL, X_BL_goal);
  s->left_rotation_error = RotationAngle(X_BL, X_BL_goal);
  s->right_position_error = TranslationDistance(X_BR, X_BR_goal);
  s->right_rotation_error = RotationAngle(X_BR, X_BR_goal);
  const Pose X_BC = X_BK[model.LinkIndex(c.profile.center_of_arms_link())];
  const Pose X_BC_stored = X_BO * g.X_OC.ToPose();
  s->coa_shift_position = TranslationDistance(X_BC, X_BC_stored);
  s->coa_shift_rotation = RotationAngle(X_BC, X_BC_stored);
  const bool ok = s->left_position_error <= o.tol_position && s->right_position_error <= o.tol_position &&
                  s->left_rotation_error <= o.tol_rotation && s->right_rotation_error <= o.tol_rotation &&
                  model.WithinLimits(s->q_robot, 1e-9);
  s->status = ok ? SolveStatus::kSolved : SolveStatus::kNotReached;
  s->joints.clear();
  for (int i = 0; i < model.num_q(); ++i) s->joints[model.q_names()[i]] = s->q_robot[i];
  for (const JointOverride& ov : s->joint_overrides) s->joints[model.joint(ov.joint).name] = ov.value;
}

double TotalError(const WholeBodySolution& s) {
  return s.left_position_error + s.right_position_error +
         0.1 * (s.left_rotation_error + s.right_rotation_error);
}

}  // namespace

WholeBodySolution SolveWholeBody(const RobotProfile& profile, const db::GraspRecord& g,
                                 const Pose& X_BO, const SolveOptions& o, const SceneCollision* collision) {
  if (o.starts < 1) Fail("solve grasp ", g.id, ": starts must be >= 1 (got ", o.starts, ")");
  SolveContext c(profile);
  JointOverrides stored_overrides;  // decoupled mimic finger joints, as stored
  const VecX q_stored =
      profile.ConfigurationFromJoints(g.joints, "solve grasp " + std::to_string(g.id), &stored_overrides);
  bool stored_fingers = true;
  for (Side side : {Side::kLeft, Side::kRight})
    for (const FingerSpec& f : profile.hand(side).fingers)
      for (const std::string& j : f.joints) stored_fingers = stored_fingers && g.joints.count(j) > 0;
  const Pose X_OB = X_BO.inverse();
  const Pose X_OL = g.X_OL.ToPose();
  std::optional<SceneCollisionWorkspace> collision_ws;
  if (collision) collision_ws.emplace(*collision);

  IkOptions ik;
  ik.max_iterations = 400;
  ik.iterations_per_attempt = 80;
  ik.use_start = true;

  // Start poses of the arms' Center of Arms: the stored one, then the cluster's axis end points
  // and a few interior probes (so a body pose outside the stored centre's neighbourhood is found).
  // With a collision scene, a verified but colliding start keeps the search going (another start
  // pose of the arms' C and another base IK stream give another body configuration).
  const std::vector<Vec6> starts = ProbeOffsets(o.starts, o.seed);
  auto rank = [](SolveStatus st) {
    return st == SolveStatus::kSolved ? 2 : st == SolveStatus::kInCollision ? 1 : 0;
  };
  WholeBodySolution best;
  best.grasp_id = g.id;
  bool have_best = false;
  int tried = 0, colliding = 0;
  for (size_t si = 0; si < starts.size(); ++si) {
    ++tried;
    VecX q = q_stored;
    Pose X_OC_arm = CenterOfArmsInObject(c.chains, X_OL, q, c.bws);
    if (si > 0) {
      Vec6 u = 0.7 * starts[si];  // stay inside the cluster
      Pose X_OC_start = ProbePose(X_OC_arm, g.cluster_extents, u);
      Pose reached;
      MoveArmsToward(c, g, X_OC_arm, X_OC_start, o, &q, &reached);
      X_OC_arm = reached;
    }
    VecX q_base = VecX::Zero(c.base.dof());
    Rng rng = Rng::ForStream(o.seed, si);
    int rounds = 0;
    for (; rounds < o.max_rounds; ++rounds) {
      SolveIk(c.base, X_BO * X_OC_arm, ik, rng, c.base_ws, &q_base);
      const Pose X_OC_body = X_OB * ChainForward(c.base, q_base, c.base_ws);
      if (TranslationDistance(X_OC_body, X_OC_arm) < 1e-6 && RotationAngle(X_OC_body, X_OC_arm) < 1e-6) break;
      Pose reached;
      const bool all = MoveArmsToward(c, g, X_OC_arm, X_OC_body, o, &q, &reached);
      const bool moved = TranslationDistance(reached, X_OC_arm) > 1e-9 || RotationAngle(reached, X_OC_arm) > 1e-9;
      X_OC_arm = reached;
      if (all) break;
      if (!moved) break;
      ik.use_start = true;
    }
    WholeBodySolution s;
    s.grasp_id = g.id;
    s.q_robot = q;
    s.joint_overrides = stored_overrides;
    c.base.ToRobotQ(q_base, &s.q_robot);
    s.rounds = rounds + 1;
    Verify(c, g, X_BO, o, &s);
    if (collision && s.status == SolveStatus::kSolved) {
      s.collision_checked = true;
      s.collisions =
          collision->CollidingPairs(s.q_robot, s.joint_overrides, X_OB, SceneCollision::kHeld, *collision_ws);
      if (!s.collisions.empty()) {
        s.status = SolveStatus::kInCollision;
        ++colliding;
      }
    }
    bool better = !have_best || rank(s.status) > rank(best.status);
    if (have_best && s.status == best.status) {
      better = s.status == SolveStatus::kInCollision
                   ? (s.collisions.size() < best.collisions.size() ||
                      (s.collisions.size() == best.collisions.size() && TotalError(s) < TotalError(best)))
                   : TotalError(s) < TotalError(best);
    }
    if (better) {
      best = std::move(s);
      have_best = true;
    }
    if (best.status == SolveStatus::kSolved) break;
  }
  best.stored_fingers = stored_fingers;
  best.starts_tried = tried;
  best.colliding_starts = colliding;
  return best;
}

// ---- base placement -------------------------------------------------------------------------------

PlacementResult BasePlacement(const db::GraspDb& db, const RobotProfile& profile,
                              const ReachMap& base_map, const Pose& X_WO,
                              const PlacementOptions& po, const SceneCollision* collision) {
  const auto t0 = Clock::now();
  const QueryOptions& o = po.query;
  CheckOptions(o);
  CheckBaseMap(base_map, profile);
  if (!(po.radius > 0) || !(po.step > 0) || po.radius / po.step > 2000)
    Fail("base placement: need radius > 0 and 0 < step, radius / step <= 2000 (got radius ", po.radius,
         ", step ", po.step, ")");
  if (po.yaws < 1 || po.yaws > 360) Fail("base placement: yaws must be in 1..360 (got ", po.yaws, ")");
  if (po.verify_top < 0) Fail("base placement: verify top must be >= 0 (got ", po.verify_top, ")");
  if (po.grasps_per_placement < 1)
    Fail("base placement: grasps per placement must be >= 1 (got ", po.grasps_per_placement, ")");
  const db::ObjectRecord obj = FindObjectOrFail(db, o.object);
  std::vector<detail::GraspSummary> grasps;
  detail::GraspSummaryReader(db.path()).ForEach(obj.id, o.min_epsilon, std::nullopt, false,
                                                [&](const detail::GraspSummary& g) {
                                                  if (!o.rest_poses || !g.rest_pose ||
                                                      std::find(o.rest_poses->begin(), o.rest_poses->end(),
                                                                *g.rest_pose) != o.rest_poses->end())
                                                    grasps.push_back(g);
                                                });
  const std::vector<Vec6> probes = ProbeOffsets(o.probes, o.probe_seed);

  PlacementResult r;
  r.grasps = static_cast<int64_t>(grasps.size());
  r.p_WO = X_WO.translation();
  r.step = po.step;
  const int half = static_cast<int>(std::floor(po.radius / po.step + 1e-9));
  r.nx = r.ny = 2 * half + 1;
  r.x0 = r.p_WO.x() - half * po.step;
  r.y0 = r.p_WO.y() - half * po.step;
  const int ncell = r.nx * r.ny;
  std::vector<std::vector<int>> counts(po.yaws, std::vector<int>(ncell, 0));

  // Horizontal reach of the map: a probe at horizontal distance > reach_xy from the base origin
  // has count 0.
  const db::Box3 bounds = o.base_bounds_B ? *o.base_bounds_B : ReachedPositionBounds(base_map);
  double reach_xy = 0;
  for (int cx = 0; cx < 2; ++cx)
    for (int cy = 0; cy < 2; ++cy)
      reach_xy = std::max(reach_xy, std::hypot(cx ? bounds.max.x() : bounds.min.x(),
                                               cy ? bounds.max.y() : bounds.min.y()));
  const double window = reach_xy + o.max_cluster_translation + po.step;

  QueryOptions free = o;
  free.free_xy = true;
  std::vector<Pose> X_WP(probes.size());
  for (const detail::GraspSummary& g : grasps) {
    const Pose X_WC = X_WO * g.X_OC.ToPose();
    for (size_t k = 0; k < probes.size(); ++k) X_WP[k] = ProbePose(X_WC, g.cluster_extents, probes[k]);
    bool somewhere = false;
    for (int iyaw = 0; iyaw < po.yaws; ++iyaw) {
      const double yaw = 2 * M_PI * iyaw / po.yaws;
      const Mat3 R_BW = RotationFromRpy(0, 0, yaw).transpose();
      // Free-xy prefilter at this yaw: z and orientation in B do not depend on the platform x, y.
      bool any = false;
      for (const Pose& X : X_WP) {
        Pose X_BP = Pose::Identity();
        X_BP.linear() = R_BW * X.linear();
        X_BP.translation() = R_BW * X.translation();
        const uint32_t n = base_map.CountFreeXY(X_BP);
        if (n >= o.min_count && n > 0) { any = true; break; }
      }
      if (!any) continue;
      somewhere = true;
      const int ix0 = std::max(0, static_cast<int>(std::floor((X_WC.translation().x() - window - r.x0) / po.step)));
      const int ix1 = std::min(r.nx - 1, static_cast<int>(std::ceil((X_WC.translation().x() + window - r.x0) / po.step)));
      const int iy0 = std::max(0, static_cast<int>(std::floor((X_WC.translation().y() - window - r.y0) / po.step)));
      const int iy1 = std::min(r.ny - 1, static_cast<int>(std::ceil((X_WC.translation().y() + window - r.y0) / po.step)));
      for (int iy = iy0; iy <= iy1; ++iy) {
        for (int ix = ix0; ix <= ix1; ++ix) {
          const Vec3 p_WB(r.x0 + ix * po.step, r.y0 + iy * po.step, 0.0);
          for (const Pose& X : X_WP) {
            const Vec3 p_BP = R_BW * (X.translation() - p_WB);
            if (!bounds.Contains(p_BP)) continue;  // Count would be 0: skip the lookup
            Pose X_BP = Pose::Identity();
            X_BP.linear() = R_BW * X.linear();
            X_BP.translation() = p_BP;
            const uint32_t n = base_map.Count(X_BP);
            if (n >= o.min_count && n > 0) {
              ++counts[iyaw][ix + r.nx * iy];
              break;
            }
          }
        }
      }
    }
    if (somewhere) ++r.reachable_somewhere;
  }
  r.best_count.assign(ncell, 0);
  std::vector<Placement> all;
  for (int iyaw = 0; iyaw < po.yaws; ++iyaw)
    for (int i = 0; i < ncell; ++i) {
      r.best_count[i] = std::max(r.best_count[i], counts[iyaw][i]);
      if (counts[iyaw][i] > 0) {
        Placement p;
        p.x = r.x0 + (i % r.nx) * po.step;
        p.y = r.y0 + (i / r.nx) * po.step;
        p.yaw = 2 * M_PI * iyaw / po.yaws;
        p.reachable_grasps = counts[iyaw][i];
        all.push_back(std::move(p));
      }
    }
  std::stable_sort(all.begin(), all.end(),
                   [](const Placement& a, const Placement& b) { return a.reachable_grasps > b.reachable_grasps; });
  r.scored_placements = static_cast<int64_t>(all.size());
  if (po.verify_top == 0) {
    if (po.top > 0 && static_cast<int>(all.size()) > po.top) all.resize(po.top);
    r.ranked = std::move(all);
    r.seconds = Since(t0);
    return r;
  }

  // Verification: the count is a necessary condition only (a reached map cell for some probe of
  // the cluster); the whole-body solve with its collision check is the real test, as for --solve.
  const auto tv = Clock::now();
  if (static_cast<int>(all.size()) > po.verify_top) all.resize(po.verify_top);
  QueryOptions qo = o;
  qo.free_xy = false;
  qo.top = po.grasps_per_placement;
  qo.base_bounds_B = bounds;
  auto rank = [](SolveStatus st) {
    return st == SolveStatus::kSolved ? 2 : st == SolveStatus::kInCollision ? 1 : 0;
  };
  for (Placement& p : all) {
    const auto tp = Clock::now();
    p.verified = true;
    const Pose X_WB = PoseFromXyzRpy(Vec3(p.x, p.y, 0), Vec3(0, 0, p.yaw));
    const Pose X_BO = X_WB.inverse() * X_WO;
    // The same predicate (and probes) that counted this placement, so its hits are the counted
    // grasps, best score first.
    const QueryResult q = RunQuery(db, profile, base_map, X_BO, qo);
    for (const QueryHit& h : q.hits) {
      const std::optional<db::GraspRecord> g = db.ReadGrasp(h.grasp_id);
      BIGRASP_CHECK(g.has_value(), "grasp ", h.grasp_id);  // just listed by RunQuery in the same read-only database
      PlacementAttempt a;
      a.grasp_id = h.grasp_id;
      a.score = h.score;
      a.solution = SolveWholeBody(profile, *g, X_BO, po.solve, collision);
      ++r.solves;
      if (p.attempts.empty() || rank(a.solution.status) > rank(p.status)) p.status = a.solution.status;
      p.attempts.push_back(std::move(a));
      if (p.status == SolveStatus::kSolved) break;
    }
    p.verify_seconds = Since(tp);
  }
  r.checked = all;
  for (Placement& p : all)
    if (p.status == SolveStatus::kSolved && (po.top == 0 || static_cast<int>(r.ranked.size()) < po.top))
      r.ranked.push_back(std::move(p));
  r.verify_seconds = Since(tv);
  r.seconds = Since(t0);
  return r;
}

const PlacementAttempt* Placement::Decisive() const {
  if (!verified || attempts.empty()) return nullptr;
  const PlacementAttempt* best = &attempts.front();
  for (const PlacementAttempt& a : attempts) {
    if (a.solution.status == SolveStatus::kSolved) return &a;
    if (a.solution.status == SolveStatus::kInCollision &&
        (best->solution.status != SolveStatus::kInCollision ||
         a.solution.collisions.size() < best->solution.collisions.size()))
      best = &a;
  }
  return best;
}

}  // namespace bigrasp::query
