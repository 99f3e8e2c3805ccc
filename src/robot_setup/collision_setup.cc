#include "robot_setup/collision_setup.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include "collision/collision.h"
#include "core/rng.h"

namespace bigrasp {

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// A world of every link's shapes (body = link index, group 0) skipping `ignored` pairs.
CollisionWorld MakeWorld(const LinkGeometry& geometry, const std::set<std::pair<int, int>>& ignored) {
  CollisionWorld world;
  for (int k = 0; k < geometry.num_links(); ++k) {
    for (const LinkGeometry::Shape& s : geometry.shapes(k)) world.AddShape(s.geometry, k, 0, s.X_KS);
  }
  for (const auto& p : ignored) world.IgnorePair(p.first, p.second);
  return world;
}

// Colliding link pairs (a < b), sorted, unique.
std::vector<std::pair<int, int>> CollidingPairs(const CollisionWorldState& state) {
  std::vector<std::pair<int, int>> out;
  for (const CollisionPair& p : state.AllCollisions(CollisionFilter::SelfCollision(0))) {
    out.emplace_back(std::min(p.body_a, p.body_b), std::max(p.body_a, p.body_b));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

const char* DisableReasonName(DisableReason reason) {
  switch (reason) {
    case DisableReason::kAdjacent: return "Adjacent";
    case DisableReason::kDefault: return "Default";
    case DisableReason::kAlways: return "Always";
    case DisableReason::kNever: return "Never";
    case DisableReason::kKept: return "Kept";
  }
  return "?";
}

int CollisionSetupResult::Count(DisableReason reason) const {
  return static_cast<int>(std::count_if(pairs.begin(), pairs.end(),
                                        [&](const DisabledLinkPair& p) { return p.reason == reason; }));
}

std::vector<std::pair<int, int>> AdjacentLinkPairs(const RobotModel& model, const LinkGeometry& geometry) {
  const int n = model.num_links();
  // Rigid bodies: links joined by fixed joints.
  std::vector<int> body(n, 0);
  int num_bodies = 1;
  for (int k = 1; k < n; ++k) {
    const Link& l = model.link(k);
    body[k] = model.joint(l.parent_joint).moves() ? num_bodies++ : body[l.parent_link];
  }
  std::vector<bool> body_geom(num_bodies, false);
  for (int k = 0; k < n; ++k) {
    if (geometry.has_geometry(k)) body_geom[body[k]] = true;
  }
  std::vector<std::vector<int>> body_edges(num_bodies);
  for (const Joint& j : model.joints()) {
    if (!j.moves()) continue;
    body_edges[body[j.parent_link]].push_back(body[j.child_link]);
    body_edges[body[j.child_link]].push_back(body[j.parent_link]);
  }
  // Bodies with geometry reached from each body with geometry through bodies without.
  std::set<std::pair<int, int>> body_adjacent;
  for (int b = 0; b < num_bodies; ++b) {
    if (!body_geom[b]) continue;
    std::vector<bool> seen(num_bodies, false);
    std::vector<int> stack{b};
    seen[b] = true;
    while (!stack.empty()) {
      const int cur = stack.back();
      stack.pop_back();
      for (int nb : body_edges[cur]) {
        if (seen[nb]) continue;
        seen[nb] = true;
        if (body_geom[nb]) {
          body_adjacent.emplace(std::min(b, nb), std::max(b, nb));
        } else {
          stack.push_back(nb);
        }
      }
    }
  }
  std::vector<std::pair<int, int>> out;
  for (int a = 0; a < n; ++a) {
    if (!geometry.has_geometry(a)) continue;
    for (int b = a + 1; b < n; ++b) {
      if (!geometry.has_geometry(b)) continue;
      const int ba = body[a], bb = body[b];
      if (ba == bb || body_adjacent.count({std::min(ba, bb), std::max(ba, bb)})) out.emplace_back(a, b);
    }
  }
  return out;
}

CollisionSetupResult ComputeDisabledPairs(const RobotModel& model, const LinkGeometry& geometry,
                                          const CollisionSetupRobot& robot, const CollisionSetupOptions& options) {
  const std::vector<int>& arm_of_link = robot.arm_of_link;
  auto cross_arm = [&](const std::pair<int, int>& pr) {
    if (arm_of_link.empty()) return false;
    const int a = arm_of_link.at(pr.first), b = arm_of_link.at(pr.second);
    return a >= 0 && b >= 0 && a != b;
  };
  CollisionSetupResult result;
  const int n = model.num_links();
  for (int k = 0; k < n; ++k) result.num_geometry_links += geometry.has_geometry(k);
  result.num_link_pairs = result.num_geometry_links * (result.num_geometry_links - 1) / 2;
  result.num_samples = options.num_samples;

  const Clock::time_point t0 = Clock::now();
  std::map<std::pair<int, int>, DisabledLinkPair> decided;
  for (const auto& [a0, b0] : robot.kept) {
    const int a = std::min(a0, b0), b = std::max(a0, b0);
    if (a != b) decided[{a, b}] = {a, b, DisableReason::kKept, 0.0};
  }
  for (const auto& [a, b] : AdjacentLinkPairs(model, geometry)) {
    if (!decided.count({a, b})) decided[{a, b}] = {a, b, DisableReason::kAdjacent, 0.0};
  }
  // The world skips parent/child pairs only, so each sample also tells what a profile with
  // ignore_adjacent alone would see.
  std::set<std::pair<int, int>> parent_child;
  for (int k = 1; k < n; ++k) {
    const int p = model.link(k).parent_link;
    parent_child.emplace(std::min(k, p), std::max(k, p));
  }
  const CollisionWorld world = MakeWorld(geometry, parent_child);
  std::vector<std::pair<int, int>> default_pairs;  // decided after the samples
  {
    CollisionWorldState state(world);
    state.SetPoses(model.ForwardKinematics(robot.q_default));
    for (const auto& pr : CollidingPairs(state)) {
      if (decided.count(pr)) continue;
      if (cross_arm(pr)) {
        result.cross_arm_default.push_back({pr.first, pr.second, DisableReason::kDefault, 0.0});
      } else {
        default_pairs.push_back(pr);
      }
    }
  }
  result.seconds_adjacent_default = Seconds(t0);
  std::vector<int> sampled = robot.sampled_q;
  if (sampled.empty()) {
    for (int e = 0; e < model.num_q(); ++e) sampled.push_back(e);
  }
  result.num_sampled_joints = static_cast<int>(sampled.size());

  // Samples: the colliding pairs of each (stored per sample to score the final set).
  const Clock::time_point t1 = Clock::now();
  const int N = std::max(0, options.num_samples);
  std::vector<std::vector<std::pair<int, int>>> hits(N), hits_open(robot.open_hands.empty() ? 0 : N);
  tbb::parallel_for(tbb::blocked_range<int>(0, N, 16), [&](const tbb::blocked_range<int>& r) {
    CollisionWorldState state(world);  // cheap (shape bounds); one per chunk
    std::vector<Pose> X_BK;
    VecX q = robot.q_default;
    for (int i = r.begin(); i != r.end(); ++i) {
      Rng rng = Rng::ForStream(options.seed, static_cast<uint64_t>(i));
      q = robot.q_default;
      for (int e : sampled) q[e] = rng.Uniform(model.q_lower()[e], model.q_upper()[e]);
      model.ForwardKinematics(q, &X_BK);
      state.SetPoses(X_BK);
      hits[i] = CollidingPairs(state);
      if (robot.open_hands.empty()) continue;
      for (const auto& [e, v] : robot.open_hands) q[e] = v;
      model.ForwardKinematics(q, &X_BK);
      state.SetPoses(X_BK);
      hits_open[i] = CollidingPairs(state);
    }
  });
  std::map<std::pair<int, int>, int> count;
  int free_parent_child = 0;
  for (const auto& h : hits) {
    free_parent_child += h.empty();
    for (const auto& pr : h) ++count[pr];
  }
  for (const auto& pr : default_pairs) {
    const double share = N > 0 ? double(count[pr]) / N : 1.0;
    if (N == 0 || share >= options.default_min_share) {
      decided[pr] = {pr.first, pr.second, DisableReason::kDefault, share};
    } else {
      result.posed_default.push_back({pr.first, pr.second, DisableReason::kDefault, share});
    }
  }
  if (N > 0) {
    for (const auto& [pr, c] : count) {
      const double share = double(c) / N;
      auto it = decided.find(pr);
      if (it != decided.end()) {
        it->second.collision_share = share;
      } else if (share >= options.always_share && !cross_arm(pr)) {
        decided[pr] = {pr.first, pr.second, DisableReason::kAlways, share};
      }
    }
    if (options.never_colliding) {
      for (int a = 0; a < n; ++a) {
        if (!geometry.has_geometry(a)) continue;
        for (int b = a + 1; b < n; ++b) {
          if (geometry.has_geometry(b) && !decided.count({a, b}) && !count.count({a, b})) {
            decided[{a, b}] = {a, b, DisableReason::kNever, 0.0};
          }
        }
      }
    }
    auto free_count = [&](const std::vector<std::vector<std::pair<int, int>>>& all) {
      int free = 0;
      for (const auto& h : all) {
        bool ok = true;
        for (const auto& pr : h) ok = ok && decided.count(pr) > 0;
        free += ok;
      }
      return free;
    };
    const int free_after = free_count(hits);
    result.free_share_after_hands_open = double(robot.open_hands.empty() ? free_after : free_count(hits_open)) / N;
    for (DisabledLinkPair& p : result.cross_arm_default) p.collision_share = double(count[{p.link_a, p.link_b}]) / N;
    result.free_share_parent_child = double(free_parent_child) / N;
    result.free_share_after = double(free_after) / N;
  }
  result.seconds_sampling = Seconds(t1);
  for (const auto& [pr, p] : decided) result.pairs.push_back(p);
  return result;
}

}  // namespace bigrasp
