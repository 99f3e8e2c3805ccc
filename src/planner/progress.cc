#include "planner/progress.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "core/error.h"

namespace bigrasp {

const char* FunnelStageKey(FunnelStage s) {
  switch (s) {
    case FunnelStage::kPair: return "pair";
    case FunnelStage::kIk: return "ik";
    case FunnelStage::kCollision: return "collision";
    case FunnelStage::kClosing: return "closing";
    case FunnelStage::kForceClosure: return "force_closure";
    case FunnelStage::kCluster: return "cluster";
    case FunnelStage::kRestReach: return "rest_reach";
    case FunnelStage::kPhysics: return "physics";
  }
  return "pair";
}

FunnelStage AttemptStopStage(const AttemptStats& st) {
  if (st.physics_dropped > 0) return FunnelStage::kPhysics;
  if (st.coa_rejected > 0 && st.clusters == 0) return FunnelStage::kRestReach;
  if (st.force_closure > 0) return FunnelStage::kCluster;
  if (st.closing_first) {  // closing, IK, collision, force closure, cluster
    if (st.hypotheses > 0) return FunnelStage::kForceClosure;
    if (st.ik_solved > 0) return FunnelStage::kCollision;
    if (st.both_hands_contact > 0) return FunnelStage::kIk;
    if (st.pairs > 0) return FunnelStage::kClosing;
    return FunnelStage::kPair;
  }
  // The paper's order: IK, collision, closing, force closure, cluster.
  if (st.both_hands_contact > 0) return FunnelStage::kForceClosure;
  if (st.hypotheses > 0) return FunnelStage::kClosing;
  if (st.ik_solved > 0) return FunnelStage::kCollision;
  if (st.pairs > 0) return FunnelStage::kIk;
  return FunnelStage::kPair;
}

namespace {

void AddStats(FunnelTotals* t, const AttemptStats& st) {
  t->reachable += static_cast<uint64_t>(st.reachable);
  t->pairs += static_cast<uint64_t>(st.pairs);
  t->ik_solved += static_cast<uint64_t>(st.ik_solved);
  t->collision_free += static_cast<uint64_t>(st.hypotheses);
  t->both_hands += static_cast<uint64_t>(st.both_hands_contact);
  t->closed_hands_collide += static_cast<uint64_t>(st.closed_hands_collide);
  t->closed_body_collide += static_cast<uint64_t>(st.closed_body_collide);
  t->closing_first = t->closing_first || st.closing_first;
  t->force_closure += static_cast<uint64_t>(st.force_closure);
  t->clusters += static_cast<uint64_t>(st.clusters);
  t->zero_volume += static_cast<uint64_t>(st.zero_volume);
  t->coa_rejected += static_cast<uint64_t>(st.coa_rejected);
  t->physics_dropped += static_cast<uint64_t>(st.physics_dropped);
}

std::string Plural(uint64_t n, const char* one, const char* many) {
  return StrCat(n, " ", n == 1 ? one : many);
}

}  // namespace

void FunnelTotals::Add(const RunSummary& sum) {
  attempts += sum.attempts;
  grasps += static_cast<uint64_t>(sum.grasps);
  AddStats(this, sum.stats);
  for (int k = 0; k < kFunnelStages; ++k) stopped_at[k] += sum.stopped_at[k];
}

void FunnelTotals::Add(const RunProgress& p) {
  attempts += p.finished;
  grasps += static_cast<uint64_t>(p.grasps);
  AddStats(this, p.stats);
}

CandidateUse CandidateUse::Of(const PlannerContext& context) {
  CandidateUse u;
  u.candidates = static_cast<int>(context.candidates().size());
  for (int k = 0; k < u.candidates; ++k) {
    u.usable_left += context.candidate_usable(0, k) ? 1 : 0;
    u.usable_right += context.candidate_usable(1, k) ? 1 : 0;
  }
  u.reach_map = context.options().use_reach_map && context.arms_map() != nullptr;
  return u;
}

std::string FormatProgressLine(const std::string& object, const FunnelTotals& t,
                               const RunProgress& p, int target_grasps, uint64_t patience) {
  char rate[32];
  std::snprintf(rate, sizeof(rate), "%.1f", p.elapsed_s > 0 ? p.finished / p.elapsed_s : 0.0);
  std::string line = StrCat("plan ", object, ": ", t.attempts, " attempts (", rate, "/s, ", p.running,
                         " running), ", t.grasps, " / ", target_grasps, " grasps, ", p.streak,
                         " in a row without a grasp");
  line += patience > 0 ? StrCat(" (patience ", patience, ")") : std::string(" (no patience limit)");
  if (t.closing_first) {
    line += StrCat("; funnel: reachable ", t.reachable, " -> tried ", t.pairs, " -> both hands ", t.both_hands,
                " -> IK ", t.ik_solved, " -> collision-free ", t.collision_free, " -> force closure ",
                t.force_closure, " -> cluster ", t.clusters - t.zero_volume);
  } else {
    line += StrCat("; funnel: reachable ", t.reachable, " -> tried ", t.pairs, " -> IK ", t.ik_solved,
                " -> collision-free ", t.collision_free, " -> both hands ", t.both_hands, " -> force closure ",
                t.force_closure, " -> cluster ", t.clusters - t.zero_volume);
  }
  if (t.physics_dropped > 0) line += StrCat("; ", t.physics_dropped, " did not hold in physics (--validate)");
  return line;
}

namespace {

// What the attempts that stopped at stage s did not manage, and the counts behind it.
struct StageText {
  const char* did;      // "found a pair to try": after "no attempt"
  const char* did_not;  // "found no pair to try": after "every attempt without a grasp"
  std::string detail;
};

StageText DescribeStage(FunnelStage s, const FunnelTotals& t, const CandidateUse& use) {
  switch (s) {
    case FunnelStage::kPair:
      if (use.usable_left == 0)
        return {"found a pair to try", "found no pair to try",
                StrCat("the open left hand collides with the object at every back-off of all ",
                    Plural(static_cast<uint64_t>(use.candidates), "candidate", "candidates"))};
      if (use.usable_right == 0)
        return {"found a pair to try", "found no pair to try",
                StrCat("the open right hand collides with the object at every back-off of all ",
                    Plural(static_cast<uint64_t>(use.candidates), "candidate", "candidates"))};
      return {"found a pair to try", "found no pair to try",
              use.reach_map
                  ? StrCat(t.reachable, " right-hand candidates in total were reachable from the drawn "
                                     "left-hand ones (arms reachability map; ",
                        use.usable_left, " of ", use.candidates, " candidates usable by the left hand, ",
                        use.usable_right, " by the right)")
                  : StrCat(use.usable_left, " of ", use.candidates, " candidates usable by the left hand, ",
                        use.usable_right, " by the right")};
    case FunnelStage::kIk:
      if (t.closing_first)
        return {"got an IK solution", "got no IK solution",
                StrCat("the arms IK solved ", t.ik_solved, " of ", t.both_hands,
                    " pairs whose hands both closed on the object (of ", t.pairs, " pairs tried)")};
      return {"got an IK solution", "got no IK solution",
              StrCat("the arms IK solved ", t.ik_solved, " of ", t.pairs, " pairs tried")};
    case FunnelStage::kCollision: {
      // closing first: the open-hand check and then the closed-hand one; else the open-hand one.
      const uint64_t failed = t.ik_solved - std::min(t.ik_solved, t.collision_free);
      const uint64_t closed = t.closing_first ? std::min(failed, t.closed_body_collide) : 0;
      std::string detail = StrCat(failed - closed, " of ", t.ik_solved, " IK solutions (of ", t.pairs,
                               " pairs tried) collide with open hands: the robot against the object or itself");
      if (closed > 0) detail += StrCat(", ", closed, " with the closed hands against the body");
      return {"found a collision-free configuration", "found no collision-free configuration", detail};
    }
    case FunnelStage::kClosing: {
      // closing first: of the pairs tried; else of the collision-free hypotheses, and the closed
      // hands' check against the body belongs to this stage too.
      const uint64_t base = t.closing_first ? t.pairs : t.collision_free;
      const uint64_t failed = base - std::min(base, t.both_hands);
      const uint64_t overlap = std::min(failed, t.closed_hands_collide);
      const uint64_t body = t.closing_first ? 0 : std::min(failed - overlap, t.closed_body_collide);
      std::string detail = StrCat(failed - overlap - body, " of ", base,
                               t.closing_first ? " pairs tried" : " collision-free hypotheses",
                               " closed with contacts on one hand or none");
      if (overlap > 0) detail += StrCat(", ", overlap, " with contacts on both but the closed hands touching each other");
      if (body > 0) detail += StrCat(", ", body, " with the closed hands hitting the body");
      return {"closed both hands on the object", "did not close both hands on the object", detail};
    }
    case FunnelStage::kForceClosure: {
      const uint64_t base = t.closing_first ? t.collision_free : t.both_hands;
      return {"reached force closure", "reached no force closure",
              StrCat(base - std::min(base, t.force_closure), " of ", base,
                  t.closing_first ? " collision-free hypotheses" : " hypotheses closed with contacts on both hands",
                  " are not force closure")};
    }
    case FunnelStage::kCluster:
      return {"got a manipulability cluster of non-zero volume", "got only zero-volume manipulability clusters",
              StrCat(t.zero_volume, " of ", t.clusters, " force-closure grasps had a cluster of zero volume")};
    case FunnelStage::kRestReach:
      return {"held the resting object where the robot reaches it", "held the resting object only where the robot does not reach it",
              StrCat(t.coa_rejected, " force-closure grasps put the Center of Arms where the robot pose chain does not "
                                  "reach it for the object resting on its support (--rest, base map)")};
    case FunnelStage::kPhysics:
      return {"held in the physics check", "did not hold in the physics check",
              StrCat(t.physics_dropped, " finished grasps did not hold in MuJoCo (--validate: pushed by m x 10 m/s^2 "
                                     "along +-x, +-y, +-z, the object moved 5 cm or turned 15 deg)")};
  }
  return {"", "", ""};
}

}  // namespace

std::string ExhaustedReason(const FunnelTotals& t, RunStop stop, uint64_t streak, uint64_t patience,
                            uint64_t max_attempts, int target_grasps, const CandidateUse& use) {
  std::string out;
  if (stop == RunStop::kPatience) {
    out = StrCat(Plural(streak, "attempt", "attempts"), " in a row without a grasp (patience ", patience, ")");
  } else {
    out = StrCat("the hard cap of ", max_attempts, " attempts was reached (--max-attempts)");
  }
  out += StrCat("; ", t.grasps, " of ", target_grasps, " grasps in ", Plural(t.attempts, "attempt", "attempts"));
  const uint64_t failed = t.attempts - std::min(t.attempts, t.grasps);
  if (failed == 0) return out;
  int worst = 0;  // the stage that stopped most attempts; the earliest one on a tie
  for (int k = 1; k < kFunnelStages; ++k)
    if (t.stopped_at[k] > t.stopped_at[worst]) worst = k;
  const uint64_t n = t.stopped_at[worst];
  const StageText st = DescribeStage(static_cast<FunnelStage>(worst), t, use);
  if (n == t.attempts) {
    out += StrCat("; no attempt ", st.did, ": ", st.detail);
  } else if (n == failed) {
    out += StrCat("; every attempt without a grasp ", st.did_not, ": ", st.detail);
  } else {
    out += StrCat("; most attempts without a grasp (", n, " of ", failed, ") ", st.did_not, ": ", st.detail);
  }
  return out;
}

std::string NoCandidatesReason(size_t candidates, const CandidateStats& s, double min_object_angle_deg,
                               double max_radius, int min_neighbors) {
  char angle[32], radius[32];
  std::snprintf(angle, sizeof(angle), "%g", min_object_angle_deg);
  std::snprintf(radius, sizeof(radius), "%g", max_radius);
  std::string out = StrCat(Plural(candidates, "grasp candidate", "grasp candidates"), " (2 needed): ");
  if (s.spheres == 0) return out + "the medial axis has no spheres";
  if (s.angle_ok == 0)
    return out + StrCat("none of the ", s.spheres, " medial spheres has an object angle >= ", angle, " deg");
  if (s.too_thick == s.angle_ok)
    return out + StrCat("all ", s.angle_ok, " medial spheres with an object angle >= ", angle,
                     " deg are thicker than the hands' max grasp radius ", radius, " m");
  out += StrCat("of ", s.spheres, " medial spheres, ", s.angle_ok, " have an object angle >= ", angle,
             " deg, ", s.too_thick, " of those are thicker than the hands' max grasp radius ", radius,
             " m; of the thinned rest ", s.few_neighbors, " have fewer than ", min_neighbors,
             " neighbours and ", s.plane_spheres, " lie inside a symmetry plane (no candidate)");
  return out;
}

}  // namespace bigrasp
