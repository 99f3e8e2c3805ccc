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

TEST(Wire, APlanValidateVerdictTravelsWithItsGrasp) {
  // plan --validate --mpi: the worker's verdict reaches rank 0, which stores it with the grasp.
  std::vector<db::GraspRecord> in = {AwkwardGrasp(), AwkwardGrasp()};
  db::PhysicsRecord v;
  v.protocol = "dexgraspbench";
  v.holds = true;
  v.holds_strict = false;
  v.slip_m = 1.0 / 3.0;
  v.slip_rad = 5e-324;
  v.worst_direction = "-z";
  v.sim_s = 4.2;
  v.reason = "";
  v.params_json = R"({"protocol": {"name": "dexgraspbench"}})";
  in[1].physics = v;
  const auto out = wire::DecodeGrasps(wire::EncodeGrasps(in));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out[0].physics.has_value());
  ASSERT_TRUE(out[1].physics.has_value());
  EXPECT_EQ(*out[1].physics, v);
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

// Every field of the begin reply (the resume state), the failure and the report survives, each
// outcome by name (issue 26: these three were never round-tripped; the reply lost the resting-pose
// grasps of a resumed plan --rest on the way).
TEST(Wire, BeginReplyFailureAndReportRoundTripFieldByField) {
  wire::BeginReply r;
  r.ok = false;
  r.error = "mesh taken by another object";
  r.state.run_id = 3;
  r.state.object_id = 4;
  r.state.prev.run_id = 3;
  r.state.prev.object_id = 4;
  r.state.prev.attempts = 91;
  r.state.prev.valid_grasps = 6;
  r.state.prev.bimanual_candidates = 1234;
  r.state.prev.planning_time_s = 1.0 / 7.0;
  r.state.prev.extra_json = R"({"next_attempt":91,"streak":2})";
  r.state.first_attempt = (uint64_t{1} << 32) + 5;
  r.state.streak = 2;
  r.state.have = 6;
  r.state.rest_grasps_before = 11;
  const wire::BeginReply r2 = wire::DecodeBeginReply(wire::EncodeBeginReply(r));
  EXPECT_EQ(r2.ok, r.ok);
  EXPECT_EQ(r2.error, r.error);
  EXPECT_EQ(r2.state.run_id, 3);
  EXPECT_EQ(r2.state.object_id, 4);
  EXPECT_EQ(r2.state.prev.run_id, 3);
  EXPECT_EQ(r2.state.prev.object_id, 4);
  EXPECT_EQ(r2.state.prev.attempts, 91);
  EXPECT_EQ(r2.state.prev.valid_grasps, 6);
  EXPECT_EQ(r2.state.prev.bimanual_candidates, 1234);
  EXPECT_EQ(r2.state.prev.planning_time_s, r.state.prev.planning_time_s);
  EXPECT_EQ(r2.state.prev.extra_json, r.state.prev.extra_json);
  EXPECT_EQ(r2.state.first_attempt, r.state.first_attempt);
  EXPECT_EQ(r2.state.streak, 2u);
  EXPECT_EQ(r2.state.have, 6);
  EXPECT_EQ(r2.state.rest_grasps_before, 11);

  wire::Failure f;
  f.object.name = "broken";
  f.object.mesh_path = "/m/broken.obj";
  f.object.scale = 0.001;
  f.error = "load mesh '/m/broken.obj': no triangles";
  const wire::Failure f2 = wire::DecodeFailure(wire::EncodeFailure(f));
  EXPECT_EQ(f2.object.name, f.object.name);
  EXPECT_EQ(f2.object.mesh_path, f.object.mesh_path);
  EXPECT_EQ(f2.object.scale, f.object.scale);
  EXPECT_EQ(f2.error, f.error);

  for (ObjectOutcome o : {ObjectOutcome::kDone, ObjectOutcome::kExhausted, ObjectOutcome::kFailed,
                          ObjectOutcome::kInterrupted, ObjectOutcome::kNotStarted}) {
    wire::ObjectReport rep;
    rep.name = "mug";
    rep.outcome = o;
    rep.reason = "why";
    rep.grasps = 9;
    rep.seconds = 1.0 / 3.0;
    rep.thread_seconds = 2.0 / 3.0;
    const wire::ObjectReport rep2 = wire::DecodeReport(wire::EncodeReport(rep));
    EXPECT_EQ(rep2.name, "mug");
    EXPECT_EQ(rep2.outcome, o) << ObjectOutcomeName(o);
    EXPECT_EQ(rep2.reason, "why");
    EXPECT_EQ(rep2.grasps, 9);
    EXPECT_EQ(rep2.seconds, rep.seconds);
    EXPECT_EQ(rep2.thread_seconds, rep.thread_seconds);
  }
  // An outcome name the enum does not know is an error, not a silent 'interrupted'.
  EXPECT_THROW(ObjectOutcomeFromName("finished"), Error);
}

TEST(Wire, GarbageIsAnError) {
  const wire::Bytes junk = {0xff, 0x00, 0x13};
  EXPECT_THROW(wire::DecodeGrasps(junk), Error);
  EXPECT_THROW(wire::DecodeBegin(wire::EncodeStats({})), Error);
}

}  // namespace
}  // namespace bigrasp::pipeline
