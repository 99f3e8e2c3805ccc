#include "db/records.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"

namespace bigrasp::db {
namespace {

TEST(PoseRecord, MatchesPoseWithCanonicalSign) {
  Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    Pose X = Pose::Identity();
    X.linear() = rng.UniformRotation().toRotationMatrix();
    X.translation() = Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    const PoseRecord p = PoseRecord::FromPose(X);
    EXPECT_GE(p.qw, 0.0);
    EXPECT_NEAR(std::sqrt(p.qw * p.qw + p.qx * p.qx + p.qy * p.qy + p.qz * p.qz), 1.0, 1e-12);
    const Pose Y = p.ToPose();
    EXPECT_LT(TranslationDistance(X, Y), 1e-15);
    EXPECT_LT(RotationAngle(X, Y), 1e-12);
    EXPECT_TRUE(PoseRecord::FromPose(Y) == p || RotationAngle(PoseRecord::FromPose(Y).ToPose(), Y) < 1e-12);
  }
}

TEST(ObjectStatus, NamesRoundTrip) {
  std::set<std::string> names;
  for (ObjectStatus s : {ObjectStatus::kPending, ObjectStatus::kRunning, ObjectStatus::kDone,
                         ObjectStatus::kFailed, ObjectStatus::kExhausted, ObjectStatus::kInterrupted}) {
    EXPECT_EQ(ObjectStatusFromName(ObjectStatusName(s)), s);
    names.insert(ObjectStatusName(s));
  }
  EXPECT_EQ(names.size(), 6u);  // distinct names
  EXPECT_EQ(std::string(ObjectStatusName(ObjectStatus::kExhausted)), "exhausted");
  EXPECT_EQ(std::string(ObjectStatusName(ObjectStatus::kInterrupted)), "interrupted");
  EXPECT_THROW(ObjectStatusFromName("Done"), Error);
}

TEST(RunObjectStats, TableIRatios) {
  RunObjectStats s;
  EXPECT_TRUE(std::isnan(s.TimePerValidGrasp()));
  s.valid_grasps = 4;
  s.planning_time_s = 2;
  s.bimanual_candidates = 100;
  s.bimanual_hypotheses = 8;
  s.cluster_count = 8;
  s.cluster_time_s = 0.4;
  s.collision_count = 0;
  EXPECT_EQ(s.TimePerValidGrasp(), 0.5);
  EXPECT_EQ(s.CandidatesPerValidGrasp(), 25);
  EXPECT_EQ(s.HypothesesPerValidGrasp(), 2);
  EXPECT_DOUBLE_EQ(s.ClusterTimePerHypothesis(), 0.05);
  EXPECT_TRUE(std::isnan(s.CollisionTimePerCheck()));
}

}  // namespace
}  // namespace bigrasp::db
