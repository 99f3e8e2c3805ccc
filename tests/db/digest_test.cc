#include "db/digest.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>

#include "db/shard_test_util.h"

namespace bigrasp::db {
namespace {

using testing::DigestOf;
using testing::MakeShard;
using testing::ScratchDir;
using testing::ShardSpec;

// Runs SQL on a raw connection (to change one stored value without going through GraspDb).
void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg), SQLITE_OK) << (msg ? msg : "");
  sqlite3_free(msg);
  sqlite3_close(db);
}

TEST(Digest, IndependentOfInsertionOrderAndRowIds) {
  ScratchDir dir("digest_order");
  const std::string a = dir.File("a.db"), b = dir.File("b.db");
  MakeShard(a, {"bowl", "cup", "vase"});
  ShardSpec other;
  other.reverse = true;           // objects and grasps in reverse order, one transaction per grasp
  other.extra_runs_before = 3;    // the run has another id
  other.host = "elsewhere";       // provenance is not content
  other.started_at = "2030-01-01T00:00:00Z";
  MakeShard(b, {"bowl", "cup", "vase"}, other);
  {
    const GraspDb da = GraspDb::Open(a, OpenMode::kReadOnly), db = GraspDb::Open(b, OpenMode::kReadOnly);
    ASSERT_NE(da.FindObject("bowl")->id, db.FindObject("bowl")->id);
    ASSERT_NE(da.ListRuns().back().id, db.ListRuns().back().id);
  }
  const auto da = DigestOf(a), db = DigestOf(b);
  ASSERT_EQ(da.size(), 3u);
  EXPECT_EQ(da, db);
  EXPECT_EQ(FormatDigest(da), FormatDigest(db));
  EXPECT_EQ(da[0].name, "bowl");
  EXPECT_EQ(da[2].name, "vase");
  EXPECT_EQ(da[1].status, "done");
  EXPECT_EQ(da[1].grasps, 5);
  const std::string text = FormatDigest(da);
  EXPECT_EQ(text.substr(0, 15), "bowl done 5 " + da[0].sha256.substr(0, 3));
  EXPECT_NE(text.find("\ntotal 3 15 "), std::string::npos) << text;
}

TEST(Digest, ChangesWhenOneDoubleChangesByOneUlp) {
  ScratchDir dir("digest_ulp");
  const std::string a = dir.File("a.db");
  MakeShard(a, {"cup", "vase"});
  const auto before = DigestOf(a);
  double eps = 0, px = 0;
  int64_t grasp_id = 0;
  {
    const GraspDb db = GraspDb::Open(a, OpenMode::kReadOnly);
    const GraspRecord g = db.ReadGrasps(db.FindObject("vase")->id).at(2);
    eps = g.epsilon;
    px = g.contacts.at(1).p_OQ_O.x();
    grasp_id = g.id;
  }
  char sql[256];
  std::snprintf(sql, sizeof(sql), "UPDATE grasps SET epsilon = %.17g WHERE id = %lld", std::nextafter(eps, 1.0),
                static_cast<long long>(grasp_id));
  RawExec(a, sql);
  const auto after = DigestOf(a);
  EXPECT_EQ(after[0], before[0]);  // cup untouched
  EXPECT_NE(after[1].sha256, before[1].sha256);
  EXPECT_NE(FormatDigest(after), FormatDigest(before));
  std::snprintf(sql, sizeof(sql), "UPDATE grasps SET epsilon = %.17g WHERE id = %lld", eps,
                static_cast<long long>(grasp_id));
  RawExec(a, sql);
  EXPECT_EQ(DigestOf(a), before);  // back

  // A contact coordinate (second contact of the grasp, stored order): its float32 px (schema 4:
  // bytes 4..7 of the 27-byte contact, docs/database.md "Blob layouts") one float32 ulp lower.
  const float px32 = std::nextafter(static_cast<float>(px), -1.0f);
  uint32_t u = 0;
  std::memcpy(&u, &px32, 4);
  std::snprintf(sql, sizeof(sql),
                "UPDATE grasps SET contacts = CAST(substr(contacts, 1, 30) || X'%02X%02X%02X%02X' || substr(contacts, 35) AS BLOB) "
                "WHERE id = %lld",
                u & 0xFF, (u >> 8) & 0xFF, (u >> 16) & 0xFF, u >> 24, static_cast<long long>(grasp_id));
  RawExec(a, sql);
  {
    const GraspDb db = GraspDb::Open(a, OpenMode::kReadOnly);
    EXPECT_EQ(db.ReadGrasp(grasp_id)->contacts.at(1).p_OQ_O.x(), static_cast<double>(px32));
  }
  EXPECT_NE(DigestOf(a)[1].sha256, before[1].sha256);
}

TEST(Digest, CountersButNotTimesUnlessGraspsOnly) {
  ScratchDir dir("digest_counters");
  const std::string a = dir.File("a.db");
  MakeShard(a, {"vase"});
  const auto full = DigestOf(a), grasps_only = DigestOf(a, false);
  EXPECT_NE(full[0].sha256, grasps_only[0].sha256);
  RawExec(a, "UPDATE run_object_stats SET planning_time_s = 99, wrench_time_s = 3, extra = '{\"x\": 1}'");
  EXPECT_EQ(DigestOf(a), full);  // times and extra are not content
  RawExec(a, "UPDATE run_object_stats SET collision_count = collision_count + 1");
  EXPECT_NE(DigestOf(a)[0].sha256, full[0].sha256);
  EXPECT_EQ(DigestOf(a, false), grasps_only);
  // The object row is content too.
  RawExec(a, "UPDATE objects SET status = 'exhausted', error = 'patience'");
  EXPECT_NE(DigestOf(a, false), grasps_only);
}

TEST(Digest, RunIdentityIgnoresProvenanceAndKeyOrder) {
  RobotRecord robot;
  robot.name = "pr2";
  robot.profile_sha256 = "p";
  robot.urdf_sha256 = "u";
  RunRecord a, b;
  a.seed = b.seed = 3;
  a.params_json = R"({"mu": 0.5, "ik": {"a": 1, "b": 2}})";
  b.params_json = R"({"ik":{"b":2,"a":1},"mu":0.5})";
  b.host = "other";
  b.threads = 16;
  EXPECT_EQ(RunIdentity(robot, a), RunIdentity(robot, b));
  b.seed = 4;
  EXPECT_NE(RunIdentity(robot, a), RunIdentity(robot, b));
  b.seed = 3;
  robot.urdf_sha256 = "v";
  EXPECT_NE(RunIdentity(RobotRecord{0, "pr2", "p", "u", "{}", ""}, a), RunIdentity(robot, a));
}

}  // namespace
}  // namespace bigrasp::db
