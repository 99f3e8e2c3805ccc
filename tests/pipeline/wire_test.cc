#include "pipeline/wire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/pose.h"

namespace bigrasp::pipeline {
namespace {

db::GraspRecord AwkwardGrasp() {
  db::GraspRecord g;
  g.run_id = 3;
  g.object_id = 9;
  g.attempt = (int64_t{1} << 40) + 7;
  g.X_OL = {0.1, -0.2, 1.0 / 3.0, std::sqrt(0.5), 0, std::sqrt(0.5), 0};
  g.X_OR = {std::nextafter(0.1, 1.0), 5e-324, -0.0, 1, 0, 0, 0};
  g.X_OC = {1e300, -1e-300, 0.30000000000000004, 0.5, 0.5, 0.5, 0.5};
  g.joints = {{"a", 0.1}, {"b", -1.0 / 7.0}, {"ü name", 2.5}};
  g.epsilon = 0.0123456789012345678;
  g.gws_volume = 0.0;
  g.manip_left = 1.0f / 3.0f;  // exactly representable as float: CBOR may store it short
  g.manip_right = std::numeric_limits<double>::denorm_min();
  g.cluster_volume = 1e-9;
  for (int k = 0; k < db::kClusterExtents; ++k) g.cluster_extents[k] = (k % 2 ? 1 : -1) * 0.01 * (k + 1) / 3.0;
  g.left_candidate = 4;
  g.right_kind = db::CandidateKind::kPalm;
  g.rest_pose = 2;
  db::ContactRecord c;
  c.hand = 'R';
  c.link = "finger_1";
  c.p_OQ_O = Vec3(0.1, 0.2, 1.0 / 3.0);
  c.n_O = Vec3(0, 0, 1);
  g.contacts = {c, c};
  g.contacts[1].hand = 'L';
  return g;
}

TEST(Wire, GraspsRoundTripBitExactly) {
  const std::vector<db::GraspRecord> in = {AwkwardGrasp(), AwkwardGrasp()};
  const auto out = wire::DecodeGrasps(wire::EncodeGrasps(in));
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) EXPECT_TRUE(out[i] == in[i]) << i;
  EXPECT_FALSE(out[0].right_candidate.has_value());
  EXPECT_EQ(std::signbit(out[0].X_OR.z), true) << "-0.0 keeps its sign";
}

TEST(Wire, ControlMessagesRoundTrip) {
  db::RunObjectStats s;
  s.run_id = 1;
  s.object_id = 2;
  s.attempts = 77;
  s.valid_grasps = 5;
  s.planning_time_s = 1.0 / 3.0;
  s.extra_json = R"({"next_attempt":77,"streak":3})";
  const auto s2 = wire::DecodeStats(wire::EncodeStats(s));
  EXPECT_EQ(s2.attempts, 77);
  EXPECT_EQ(s2.planning_time_s, s.planning_time_s);
  EXPECT_EQ(s2.extra_json, s.extra_json);

  ObjectBegin b;
  b.robot.name = "r";
  b.robot.profile_sha256 = "p";
  b.object.name = "o";
  b.object.p_OM_O = Vec3(1.0 / 3.0, 0, 0);
  b.object.status = db::ObjectStatus::kRunning;
  b.params_json = R"({"mu":0.5})";
  b.seed = ~uint64_t{0};  // uint64 seeds survive
  db::RestPoseRecord rp;
  rp.pose = 3;
  rp.probability = 1.0 / 3.0;
  rp.X_SO = db::PoseRecord::FromPose(PoseFromXyzRpy(Vec3(0.1, 0.2, 1.0 / 7.0), Vec3(0.3, -0.2, 0.1)));
  b.rest_poses = {rp};
  const ObjectBegin b2 = wire::DecodeBegin(wire::EncodeBegin(b));
  ASSERT_EQ(b2.rest_poses.size(), 1u);  // plan --rest: the resting poses reach rank 0 bit-exact
  EXPECT_TRUE(b2.rest_poses[0] == rp);
  EXPECT_EQ(b2.seed, b.seed);
  EXPECT_EQ(b2.object.p_OM_O, b.object.p_OM_O);
  EXPECT_EQ(b2.object.status, db::ObjectStatus::kRunning);
  EXPECT_EQ(b2.params_json, b.params_json);

  ObjectFinish f;
  f.run_id = 1;
  f.object_id = 2;
  f.status = db::ObjectStatus::kExhausted;
  f.reason = "no pair";
  EXPECT_FALSE(wire::DecodeFinish(wire::EncodeFinish(f)).stats.has_value());
  f.stats = s;
  const ObjectFinish f2 = wire::DecodeFinish(wire::EncodeFinish(f));
  EXPECT_EQ(f2.status, db::ObjectStatus::kExhausted);
  EXPECT_EQ(f2.reason, "no pair");
  ASSERT_TRUE(f2.stats.has_value());
  EXPECT_EQ(f2.stats->attempts, 77);
}

TEST(Wire, GarbageIsAnError) {
  const wire::Bytes junk = {0xff, 0x00, 0x13};
  EXPECT_THROW(wire::DecodeGrasps(junk), Error);
  EXPECT_THROW(wire::DecodeBegin(wire::EncodeStats({})), Error);
}

}  // namespace
}  // namespace bigrasp::pipeline
