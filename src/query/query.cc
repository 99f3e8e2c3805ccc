// Reachable grasps (paper Sec. V): the probe offsets and poses, the reachability predicate and the
// ranked query RunQuery (R*Tree prefilter or scan), the resting-pose match, and the checks shared
// with the base placement (query_internal.h). The whole-body solve is in whole_body.cc, the base
// placement in base_placement.cc; the API of all three is query.h.
#include "query/query.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "core/strings.h"
#include "query/grasp_summaries.h"
#include "query/query_internal.h"
#include "reach/robot_maps.h"

namespace bigrasp::query {

namespace detail {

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

}  // namespace detail

namespace {

using detail::Clock;
using detail::Since;

constexpr double kUnbounded = 1e12;  // m: "no bound" for the free axes of a box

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

namespace {
// Offset i of probe u within the cluster's extents e (lower bounds stored negative).
double ProbeOffset(const std::array<double, db::kClusterExtents>& e, const Vec6& u, int i) {
  return u[i] * (u[i] >= 0 ? e[2 * i + 1] : -e[2 * i]);
}
}  // namespace

Vec3 ProbeTranslation(const std::array<double, db::kClusterExtents>& e, const Vec6& u) {
  return Vec3(ProbeOffset(e, u, 0), ProbeOffset(e, u, 1), ProbeOffset(e, u, 2));
}

Pose ProbePose(const Pose& X_BC, const std::array<double, db::kClusterExtents>& e, const Vec6& u) {
  Pose X_CP = Pose::Identity();
  X_CP.translation() = ProbeTranslation(e, u);
  X_CP.linear() = RotationExp(Vec3(ProbeOffset(e, u, 3), ProbeOffset(e, u, 4), ProbeOffset(e, u, 5)));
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
    // The probe's position first (X_BC * p_CP): where no cell of the map is reached at that
    // position, Count is 0 whatever the orientation (ReachMap::PositionReached), so neither the
    // rotation nor the lookup is computed. The free-xy count has no such bound.
    if (!o.free_xy && !map.PositionReached(X_BC * ProbeTranslation(extents, probes[k]))) continue;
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

RestPoseSelection SelectRestPoses(const db::GraspDb& db, const Mat3& R_BO, double tolerance,
                                  QueryOptions* options) {
  RestPoseSelection out;
  const std::optional<db::ObjectRecord> obj = db.FindObject(options->object);
  if (!obj) return out;
  const std::vector<db::RestPoseRecord> rest = db.ReadRestPoses(obj->id);
  if (rest.empty()) return out;
  RestPoseMatch nearest;
  const std::vector<RestPoseMatch> m = MatchRestPoses(rest, R_BO, tolerance, &nearest);
  constexpr double kDeg = 180 / M_PI;
  if (m.empty()) {
    out.line = StrPrintf(
        "no resting pose of '%s' matches the object pose (nearest: pose %lld, support normal %.1f deg from "
        "gravity > %.1f deg); using all grasps",
        options->object.c_str(), static_cast<long long>(nearest.pose), nearest.angle * kDeg, tolerance * kDeg);
    return out;
  }
  out.matched = true;
  options->rest_poses = std::vector<int64_t>{};
  std::string list;
  for (const RestPoseMatch& r : m) {
    options->rest_poses->push_back(r.pose);
    list += StrPrintf("%s%lld (%.1f deg)", list.empty() ? "" : ", ", static_cast<long long>(r.pose), r.angle * kDeg);
  }
  out.line = StrPrintf(
      "the object pose rests on pose %lld of '%s' (support normal %.1f deg from gravity); grasps of poses %s and "
      "grasps without a resting pose",
      static_cast<long long>(m.front().pose), options->object.c_str(), m.front().angle * kDeg, list.c_str());
  return out;
}

namespace {
QueryResult RunQueryInSnapshot(const db::GraspDb& db, const RobotProfile& profile, const ReachMap& base_map,
                               const Pose& X_BO, const QueryOptions& o) {
  const auto t0 = Clock::now();
  detail::CheckOptions(o);
  detail::CheckBaseMap(base_map, profile);
  const db::ObjectRecord obj = detail::FindObjectOrFail(db, o.object);
  QueryResult result;
  result.object_id = obj.id;
  const std::vector<Vec6> probes = ProbeOffsets(o.probes, o.probe_seed);

  std::vector<QueryHit> hits;
  auto rest_ok = [&](const detail::GraspSummary& g) {
    return !o.rest_poses || !g.rest_pose ||
           std::find(o.rest_poses->begin(), o.rest_poses->end(), *g.rest_pose) != o.rest_poses->end();
  };
  std::set<int64_t> holding;
  if (o.holds_protocol) {
    const std::vector<db::PhysicsRecord> verdicts = db.ReadPhysics(obj.id, *o.holds_protocol);
    if (verdicts.empty())
      Fail("query '", db.path(), "': object '", obj.name, "' has no physics verdicts under '", *o.holds_protocol,
           "' (run 'bigrasp validate' first)");
    for (const db::PhysicsRecord& v : verdicts)
      if (v.holds) holding.insert(v.grasp_id);
  }
  auto visit = [&](const detail::GraspSummary& g) {
    if (!rest_ok(g)) return;  // planned for another resting pose
    if (o.holds_protocol && !holding.count(g.id)) return;  // not shown to hold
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
  const detail::GraspSummaryReader reader(db);  // the database's own connection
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
      // Cost-based: the R*Tree path reads the id ranges of the object's groups that meet the box,
      // the scan every grasp of the object; the box count stops at the object's count (all the
      // decision needs). Both give the same rows (exact box test).
      const int64_t in_box = reader.CountRtreeBox(obj.id, result.stats.box_O, result.stats.object_grasps);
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
}  // namespace

QueryResult RunQuery(const db::GraspDb& db, const RobotProfile& profile, const ReachMap& base_map,
                     const Pose& X_BO, const QueryOptions& o) {
  QueryResult result;
  // One snapshot: the object's grasp count and the grasps tested agree while a plan appends.
  db.ReadSnapshot([&] { result = RunQueryInSnapshot(db, profile, base_map, X_BO, o); });
  return result;
}

}  // namespace bigrasp::query
