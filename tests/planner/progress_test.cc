// The funnel stage an attempt stopped at, and the reasons of an exhausted object, for every stage
// (the CLI tests in tests/tools reach the collision stage and the no-candidate case only).
#include "planner/progress.h"

#include <gtest/gtest.h>

#include <string>

namespace bigrasp {
namespace {

AttemptStats Stats(int pairs, int ik, int free, int both, int fc) {
  AttemptStats st;
  st.reachable = pairs;
  st.pairs = pairs;
  st.ik_solved = ik;
  st.hypotheses = free;
  st.both_hands_contact = both;
  st.force_closure = fc;
  return st;
}

TEST(Funnel, AttemptStopStageIsTheStageAfterTheFurthestOneReached) {
  EXPECT_EQ(AttemptStopStage(Stats(0, 0, 0, 0, 0)), FunnelStage::kPair);
  EXPECT_EQ(AttemptStopStage(Stats(5, 0, 0, 0, 0)), FunnelStage::kIk);
  EXPECT_EQ(AttemptStopStage(Stats(5, 3, 0, 0, 0)), FunnelStage::kCollision);
  EXPECT_EQ(AttemptStopStage(Stats(5, 3, 2, 0, 0)), FunnelStage::kClosing);
  EXPECT_EQ(AttemptStopStage(Stats(5, 3, 2, 1, 0)), FunnelStage::kForceClosure);
  EXPECT_EQ(AttemptStopStage(Stats(5, 3, 2, 1, 1)), FunnelStage::kCluster);
  // Decided from the last stage backwards: a later count wins even if an earlier one is zero.
  EXPECT_EQ(AttemptStopStage(Stats(5, 3, 2, 0, 1)), FunnelStage::kCluster);
  for (int k = 0; k < kFunnelStages; ++k) EXPECT_STRNE(FunnelStageKey(static_cast<FunnelStage>(k)), "");
}

// Totals of `attempts` attempts without a grasp that all stopped at `stage`.
FunnelTotals AllStoppedAt(FunnelStage stage, uint64_t attempts) {
  FunnelTotals t;
  t.attempts = attempts;
  t.stopped_at[static_cast<int>(stage)] = attempts;
  return t;
}

const CandidateUse kUse{40, 40, 40, true};

TEST(ExhaustedReason, NamesTheBudgetTheGraspsAndTheStage) {
  FunnelTotals t = AllStoppedAt(FunnelStage::kIk, 100);
  t.pairs = t.reachable = 900;
  EXPECT_EQ(ExhaustedReason(t, RunStop::kPatience, 100, 100, 1000000, 30, kUse),
            "100 attempts in a row without a grasp (patience 100); 0 of 30 grasps in 100 attempts; no attempt "
            "got an IK solution: the arms IK solved 0 of 900 pairs tried");
  EXPECT_EQ(ExhaustedReason(t, RunStop::kMaxAttempts, 100, 100, 100, 30, kUse),
            "the hard cap of 100 attempts was reached (--max-attempts); 0 of 30 grasps in 100 attempts; no attempt "
            "got an IK solution: the arms IK solved 0 of 900 pairs tried");
  FunnelTotals one = AllStoppedAt(FunnelStage::kIk, 1);
  EXPECT_EQ(ExhaustedReason(one, RunStop::kPatience, 1, 1, 1000000, 5, kUse),
            "1 attempt in a row without a grasp (patience 1); 0 of 5 grasps in 1 attempt; no attempt got an IK "
            "solution: the arms IK solved 0 of 0 pairs tried");
}

TEST(ExhaustedReason, ClosingSplitsOneHandFromClosedHandsThatCollide) {
  FunnelTotals t = AllStoppedAt(FunnelStage::kClosing, 50);
  t.pairs = 400;
  t.ik_solved = 300;
  t.collision_free = 120;
  t.closed_hands_collide = 20;
  t.closed_body_collide = 5;
  // The paper's order (IK, collision, closing): of the collision-free hypotheses.
  EXPECT_EQ(ExhaustedReason(t, RunStop::kPatience, 50, 50, 1000000, 30, kUse),
            "50 attempts in a row without a grasp (patience 50); 0 of 30 grasps in 50 attempts; no attempt closed "
            "both hands on the object: 95 of 120 collision-free hypotheses closed with contacts on one hand or "
            "none, 20 with contacts on both but the closed hands touching each other, 5 with the closed hands "
            "hitting the body");
  // Closings first (few candidates): of the pairs tried; a closed hand hitting the body is a
  // collision, after the IK.
  t.closing_first = true;
  EXPECT_EQ(ExhaustedReason(t, RunStop::kPatience, 50, 50, 1000000, 30, kUse),
            "50 attempts in a row without a grasp (patience 50); 0 of 30 grasps in 50 attempts; no attempt closed "
            "both hands on the object: 380 of 400 pairs tried closed with contacts on one hand or none, 20 with "
            "contacts on both but the closed hands touching each other");
}

TEST(ExhaustedReason, MostAttemptsWhenTheStagesDifferAndEveryAttemptWhenGraspsWereFound) {
  FunnelTotals t;
  t.attempts = 110;
  t.grasps = 10;
  t.both_hands = 300;
  t.force_closure = 12;
  t.clusters = 12;
  t.zero_volume = 2;
  t.stopped_at[static_cast<int>(FunnelStage::kForceClosure)] = 70;
  t.stopped_at[static_cast<int>(FunnelStage::kCollision)] = 30;
  const std::string r = ExhaustedReason(t, RunStop::kPatience, 100, 100, 1000000, 30, kUse);
  EXPECT_EQ(r, "100 attempts in a row without a grasp (patience 100); 10 of 30 grasps in 110 attempts; most attempts "
               "without a grasp (70 of 100) reached no force closure: 288 of 300 hypotheses closed with contacts on "
               "both hands are not force closure");
  t.stopped_at[static_cast<int>(FunnelStage::kCollision)] = 0;
  t.stopped_at[static_cast<int>(FunnelStage::kCluster)] = 30;
  t.stopped_at[static_cast<int>(FunnelStage::kForceClosure)] = 30;
  t.stopped_at[static_cast<int>(FunnelStage::kIk)] = 40;
  EXPECT_NE(ExhaustedReason(t, RunStop::kPatience, 100, 100, 1000000, 30, kUse)
                .find("; most attempts without a grasp (40 of 100) got no IK solution: "),
            std::string::npos);
  FunnelTotals c = AllStoppedAt(FunnelStage::kCluster, 20);
  c.attempts = 25;
  c.grasps = 5;
  c.clusters = 25;
  c.zero_volume = 20;
  EXPECT_NE(ExhaustedReason(c, RunStop::kPatience, 20, 20, 1000000, 30, kUse)
                .find("; every attempt without a grasp got only zero-volume manipulability clusters: 20 of 25 "
                      "force-closure grasps had a cluster of zero volume"),
            std::string::npos);
}

TEST(ExhaustedReason, NoPairSaysWhichHandOrTheMap) {
  const FunnelTotals t = AllStoppedAt(FunnelStage::kPair, 100);
  EXPECT_NE(ExhaustedReason(t, RunStop::kPatience, 100, 100, 1000000, 30, CandidateUse{12, 0, 12, true})
                .find("no attempt found a pair to try: the open left hand collides with the object at every "
                      "back-off of all 12 candidates"),
            std::string::npos);
  EXPECT_NE(ExhaustedReason(t, RunStop::kPatience, 100, 100, 1000000, 30, CandidateUse{12, 12, 0, true})
                .find("the open right hand collides"),
            std::string::npos);
  EXPECT_NE(ExhaustedReason(t, RunStop::kPatience, 100, 100, 1000000, 30, CandidateUse{12, 5, 7, true})
                .find("0 right-hand candidates in total were reachable from the drawn left-hand ones (arms "
                      "reachability map; 5 of 12 candidates usable by the left hand, 7 by the right)"),
            std::string::npos);
}

TEST(NoCandidatesReason, SaysWhyThereAreFewerThanTwo) {
  CandidateStats s;
  s.spheres = 900;
  s.angle_ok = 44;
  s.too_thick = 44;
  EXPECT_EQ(NoCandidatesReason(0, s, 120, 0.05, 8),
            "0 grasp candidates (2 needed): all 44 medial spheres with an object angle >= 120 deg are thicker than "
            "the hands' max grasp radius 0.05 m");
  s.too_thick = 40;
  s.few_neighbors = 3;
  s.plane_spheres = 1;
  EXPECT_EQ(NoCandidatesReason(1, s, 120, 0.05, 8),
            "1 grasp candidate (2 needed): of 900 medial spheres, 44 have an object angle >= 120 deg, 40 of those "
            "are thicker than the hands' max grasp radius 0.05 m; of the thinned rest 3 have fewer than 8 "
            "neighbours and 1 lie inside a symmetry plane (no candidate)");
  s.angle_ok = 0;
  EXPECT_EQ(NoCandidatesReason(0, s, 120, 0.05, 8),
            "0 grasp candidates (2 needed): none of the 900 medial spheres has an object angle >= 120 deg");
}

TEST(ProgressLine, ShowsAttemptsRateGraspsStreakAndTheFunnel) {
  FunnelTotals t;
  t.attempts = 120;
  t.grasps = 3;
  t.reachable = 4000;
  t.pairs = 1500;
  t.ik_solved = 1400;
  t.collision_free = 150;
  t.both_hands = 140;
  t.force_closure = 100;
  t.clusters = 100;
  t.zero_volume = 97;
  RunProgress p;
  p.elapsed_s = 2.0;
  p.finished = 100;
  p.running = 2;
  p.streak = 17;
  EXPECT_EQ(FormatProgressLine("vase", t, p, 30, 100),
            "plan vase: 120 attempts (50.0/s, 2 running), 3 / 30 grasps, 17 in a row without a grasp (patience "
            "100); funnel: reachable 4000 -> tried 1500 -> IK 1400 -> collision-free 150 -> both hands 140 -> force "
            "closure 100 -> cluster 3");
  EXPECT_NE(FormatProgressLine("vase", t, p, 30, 0).find("(no patience limit)"), std::string::npos);
}

}  // namespace
}  // namespace bigrasp
