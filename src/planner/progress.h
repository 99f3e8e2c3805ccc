// What a planning run tells its user while it works and when it stops (docs/planner.md,
// "Progress, funnel and budget"): Algorithm 1's funnel, the stage that ended an attempt without a
// grasp, the progress line, and the reason in plain words of an object that ends 'exhausted'.
//
// The funnel of Algorithm 1, per candidate pair: reachable (line 3: right-hand candidates the arms
// map keeps) -> tried (lines 4-7) -> IK solved (line 8) -> collision-free (line 9, the paper's
// bimanual hypotheses) -> closed with contacts on both hands (lines 10-11) -> force closure
// (line 12) -> non-zero cluster (lines 13-15, the grasp). An attempt without a grasp "stopped at"
// the first stage after the furthest one any of its pairs passed (FunnelStage).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "medial/candidates.h"
#include "planner/planner.h"

namespace bigrasp {

/// Stage names for messages: "pair", "ik", "collision", "closing", "force_closure", "cluster"
/// (also the keys under which `bigrasp plan` stores the per-stage counts).
const char* FunnelStageKey(FunnelStage s);

/// The stage an attempt without a grasp stopped at, from its counters: kCluster if a pair reached
/// force closure, else kForceClosure if a closing touched with both hands (closed hands free of
/// the body and each other), else kClosing if a hypothesis was collision-free, else kCollision if
/// an IK solved, else kIk if a pair was tried, else kPair. (The tests go from the last stage
/// backwards, so they do not rely on a stage requiring the one before it.)
FunnelStage AttemptStopStage(const AttemptStats& st);

/// An object's funnel over all its attempts so far (summed over resumed sessions).
struct FunnelTotals {
  uint64_t attempts = 0, grasps = 0;
  uint64_t reachable = 0, pairs = 0, ik_solved = 0, collision_free = 0, both_hands = 0,
           force_closure = 0, clusters = 0, zero_volume = 0, coa_rejected = 0, physics_dropped = 0;
  /// Of the pairs tried that did not reach both_hands: those whose hands both touched but whose
  /// closed hands touch each other (AttemptStats::closed_hands_collide).
  uint64_t closed_hands_collide = 0;
  /// Of the IK solutions that did not reach collision_free: those free with open hands whose
  /// closed hands hit the body (AttemptStats::closed_body_collide).
  uint64_t closed_body_collide = 0;
  /// The closings came before the IK (AttemptStats::closing_first): the funnel's order.
  bool closing_first = false;
  /// Attempts without a grasp by the stage they stopped at (index: FunnelStage).
  std::array<uint64_t, kFunnelStages> stopped_at{};
  /// Adds a run's counters (attempts, grasps, funnel sums, stopped_at).
  void Add(const RunSummary& sum);
  /// Adds live counters of finished attempts (RunProgress; no stopped_at).
  void Add(const RunProgress& p);
};

/// How many candidates each hand can use (the open hand is free of the object at some back-off),
/// for the reason of an object whose attempts find no pair.
struct CandidateUse {
  int candidates = 0, usable_left = 0, usable_right = 0;
  bool reach_map = false;  ///< line 3 filtered by an arms reachability map
  static CandidateUse Of(const PlannerContext& context);
};

/// One progress line (no newline), e.g.
/// "plan vase: 1234 attempts (52.1/s, 2 running), 3 / 100 grasps, 0 in a row without a grasp
///  (patience 100); funnel: reachable 4332 -> tried 1540 -> IK 1428 -> collision-free 152 ->
///  both hands 150 -> force closure 150 -> cluster 100".
/// totals: the object's funnel including this session's finished attempts (attempts and grasps
/// from it); rate from this session's finished attempts over p.elapsed_s.
std::string FormatProgressLine(const std::string& object, const FunnelTotals& totals,
                               const RunProgress& p, int target_grasps, uint64_t patience);

/// The reason of an object that ends 'exhausted' because its budget ran out (stop is kPatience
/// or kMaxAttempts), in plain words: the budget that ran out, the grasps found, and the funnel
/// stage that stopped most attempts without a grasp with its counts, e.g. "100 attempts in a row
/// without a grasp (patience 100); 0 of 30 grasps in 100 attempts; no attempt found a collision-free
/// configuration: all 841 IK solutions (of 953 pairs tried) collide (the robot with open hands vs
/// the object or itself)". One line.
std::string ExhaustedReason(const FunnelTotals& totals, RunStop stop, uint64_t streak,
                            uint64_t patience, uint64_t max_attempts, int target_grasps,
                            const CandidateUse& use);

/// The reason of an object with fewer than 2 grasp candidates, from its candidate statistics and
/// the candidate rules it was computed with (min_object_angle_deg, the hands' max grasp radius in
/// m, min_neighbors), e.g. "0 grasp candidates (2 needed): all 812 medial spheres with an object
/// angle >= 120 deg are thicker than the hands' max grasp radius 0.05 m". One line.
std::string NoCandidatesReason(size_t candidates, const CandidateStats& stats,
                               double min_object_angle_deg, double max_radius, int min_neighbors);

}  // namespace bigrasp
