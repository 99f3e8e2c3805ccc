// Base placement (paper Sec. V, Fig. 7): BasePlacement scores a grid of platform poses (x, y, yaw)
// around the object by the grasps the fixed-base predicate accepts there, and verifies the best ones
// with the whole-body solve (whole_body.cc) and its collision check. API: query.h.
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/pose.h"
#include "query/grasp_summaries.h"
#include "query/query.h"
#include "query/query_internal.h"

namespace bigrasp::query {

using detail::Clock;
using detail::Since;

PlacementResult BasePlacement(const db::GraspDb& db, const RobotProfile& profile,
                              const ReachMap& base_map, const Pose& X_WO,
                              const PlacementOptions& po, const SceneCollision* collision) {
  const auto t0 = Clock::now();
  const QueryOptions& o = po.query;
  detail::CheckOptions(o);
  detail::CheckBaseMap(base_map, profile);
  if (!(po.radius > 0) || !(po.step > 0) || po.radius / po.step > 2000)
    Fail("base placement: need radius > 0 and 0 < step, radius / step <= 2000 (got radius ", po.radius,
         ", step ", po.step, ")");
  if (po.yaws < 1 || po.yaws > 360) Fail("base placement: yaws must be in 1..360 (got ", po.yaws, ")");
  if (po.verify_top < 0) Fail("base placement: verify top must be >= 0 (got ", po.verify_top, ")");
  if (po.grasps_per_placement < 1)
    Fail("base placement: grasps per placement must be >= 1 (got ", po.grasps_per_placement, ")");
  const db::ObjectRecord obj = detail::FindObjectOrFail(db, o.object);
  std::vector<detail::GraspSummary> grasps;
  detail::GraspSummaryReader(db).ForEach(obj.id, o.min_epsilon, std::nullopt, false,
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
