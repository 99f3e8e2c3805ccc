#include "db/grasp_db.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/hash.h"
#include "db/db_test_util.h"

namespace bigrasp::db {
namespace {

using testing::ErrorOf;
using testing::RandomGrasp;
using testing::RawExec;
using testing::RawInt;
using testing::ScratchDir;
using testing::Seed;

bool Contains(const std::vector<std::string>& lines, const std::string& needle) {
  for (const auto& l : lines) {
    if (l.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(GraspDb, SchemaSqlIsEmbeddedFromSchemasDir) {
  const std::string file = ReadFile(std::string(BIGRASP_SOURCE_DIR) + "/schemas/grasp_db.sql");
  EXPECT_EQ(file, GraspDb::SchemaSql());
  EXPECT_NE(file.find("PRAGMA user_version = " + std::to_string(GraspDb::SchemaVersion()) + ";"),
            std::string::npos);
}

TEST(GraspDb, RoundTripsEveryFieldBitExactly) {
  ScratchDir dir("roundtrip");
  const std::string path = dir.File("g.db");
  std::vector<GraspRecord> written;
  testing::SeededDb s;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    s = Seed(db);
    Rng rng(7);
    for (int a = 0; a < 20; ++a) written.push_back(RandomGrasp(rng, s.run_id, s.object_id, a, 1 + a % 13));
    // Awkward doubles: tiny, huge, negative zero, subnormal, values not exact in decimal.
    written[0].epsilon = 1e-300;
    written[0].gws_volume = 1.7976931348623157e308;
    written[0].manip_left = -0.0;
    written[0].manip_right = 4.9406564584124654e-324;
    written[0].cluster_extents[0] = -0.1;
    written[0].cluster_extents[1] = 0.30000000000000004;
    // Every grasp of a robot has the robot's joints (schema 4: one joint order per robot).
    for (auto& g : written) g.joints["weird"] = -0.25;
    written[0].joints["weird"] = 1.0 / 3.0;
    written[0].joints["l_arm_joint_0"] = -0.0;
    written[0].X_OC.x = std::nextafter(0.1, 1.0);
    written[0].left_candidate.reset();
    InsertResult r = db.InsertGrasps(&written);
    EXPECT_EQ(r.inserted, 20);
    EXPECT_EQ(r.skipped, 0);
    RunObjectStats st;
    st.run_id = s.run_id;
    st.object_id = s.object_id;
    st.attempts = 100;
    st.valid_grasps = 20;
    st.bimanual_candidates = 1399;
    st.bimanual_hypotheses = 38;
    st.planning_time_s = 16.42;
    st.cluster_count = 38;
    st.cluster_time_s = 3.0;
    st.wrench_count = 38;
    st.wrench_time_s = 0.836;
    st.collision_count = 5000;
    st.collision_time_s = 12.5;
    st.extra_json = R"({"note": "x"})";
    db.UpsertRunStats(st);
    db.FinishRun(s.run_id, R"({"grasps": 20})");
  }
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  const auto read = db.ReadGrasps(s.object_id);
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_NE(written[i].id, 0);
    // Bit-exact against the stored form: everything as written, the contacts' points and normals
    // rounded to float32 (schema 4) ...
    EXPECT_TRUE(read[i] == AsStored(written[i])) << "grasp " << i;
    // ... which is within the documented 2^-24 of each coordinate's magnitude.
    ASSERT_EQ(read[i].contacts.size(), written[i].contacts.size());
    for (size_t k = 0; k < read[i].contacts.size(); ++k) {
      for (int d = 0; d < 3; ++d) {
        const double p = written[i].contacts[k].p_OQ_O[d], n = written[i].contacts[k].n_O[d];
        EXPECT_LE(std::abs(read[i].contacts[k].p_OQ_O[d] - p), std::ldexp(std::abs(p), -24)) << i << " " << k;
        EXPECT_LE(std::abs(read[i].contacts[k].n_O[d] - n), std::ldexp(std::abs(n), -24)) << i << " " << k;
      }
    }
  }
  // The one documented exception to bit-exactness: SQLite stores integral REAL values as integers,
  // so -0.0 in a REAL column reads back as +0.0 (equal under ==, different sign bit); in a blob
  // (joints, cluster_extents) it keeps its sign.
  EXPECT_FALSE(std::signbit(read[0].manip_left));
  EXPECT_TRUE(std::signbit(read[0].joints.at("l_arm_joint_0")));
  const auto one = db.ReadGrasp(written[3].id);
  ASSERT_TRUE(one.has_value());
  EXPECT_TRUE(*one == AsStored(written[3]));
  EXPECT_FALSE(db.ReadGrasp(999999).has_value());

  const auto objects = db.ListObjects();
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].name, "vase");
  EXPECT_EQ(objects[0].scale, 0.001);
  EXPECT_EQ(objects[0].p_OM_O, Vec3(0.01, -0.02, 0.3));
  EXPECT_EQ(objects[0].torque_scale, 0.15);
  const auto run = db.ReadRun(s.run_id);
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(run->seed, 42u);
  EXPECT_EQ(run->params_json, R"({"mu": 0.5, "cone_edges": 8})");
  EXPECT_FALSE(run->version.empty());
  EXPECT_FALSE(run->host.empty());
  ASSERT_TRUE(run->finished_at.has_value());
  EXPECT_EQ(*run->stats_json, R"({"grasps": 20})");
  const auto stats = db.ReadRunStats(s.run_id);
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].bimanual_candidates, 1399);
  EXPECT_EQ(stats[0].collision_time_s, 12.5);
  EXPECT_DOUBLE_EQ(stats[0].TimePerValidGrasp(), 0.821);
  EXPECT_DOUBLE_EQ(stats[0].HypothesesPerValidGrasp(), 1.9);
  EXPECT_EQ(stats[0].extra_json, R"({"note": "x"})");
  EXPECT_TRUE(db.Verify().empty());
}

TEST(GraspDb, LargeSeedRoundTrips) {
  ScratchDir dir("seed");
  GraspDb db = GraspDb::Open(dir.File("g.db"), OpenMode::kCreate);
  auto s = Seed(db);
  RunRecord r;
  r.robot_id = s.robot_id;
  r.seed = 0xFFFFFFFFFFFFFFF0ull;
  const int64_t id = db.BeginRun(r);
  EXPECT_EQ(db.ReadRun(id)->seed, 0xFFFFFFFFFFFFFFF0ull);
}

// Schema 4: the first grasp of a robot sets its joint order; a grasp with other joint names is an
// error naming it (nothing of the batch is stored), never silently reordered or padded.
TEST(GraspDb, JointsMustMatchTheRobotsJointOrder) {
  ScratchDir dir("joint_order");
  const std::string path = dir.File("g.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  const auto s = Seed(db);
  Rng rng(3);
  db.InsertGrasps({RandomGrasp(rng, s.run_id, s.object_id, 0)});
  EXPECT_EQ(RawInt(path, "SELECT json_array_length(joint_names) FROM robots WHERE id = 1"), 20);
  std::vector<GraspRecord> batch{RandomGrasp(rng, s.run_id, s.object_id, 1),
                                 RandomGrasp(rng, s.run_id, s.object_id, 2)};
  batch[1].joints["extra_joint"] = 0.5;
  EXPECT_EQ(ErrorOf([&] { db.InsertGrasps(batch); }),
            "insert grasps into '" + path + "': grasp (run 1, object 1, attempt 2): its 21 joints do not match "
            "robot 1's joint order (20 joints, robots.joint_names, set by its first grasp): joint 'extra_joint' "
            "is not in it");
  batch[1].joints.erase("extra_joint");
  batch[1].joints.erase("r_finger_2");
  EXPECT_NE(ErrorOf([&] { db.InsertGrasps(batch); }).find("it has no joint 'r_finger_2'"), std::string::npos);
  EXPECT_EQ(db.CountGrasps(), 1);
  batch[1] = RandomGrasp(rng, s.run_id, s.object_id, 2);
  EXPECT_EQ(db.InsertGrasps(batch).inserted, 2);
  EXPECT_TRUE(db.Verify().empty());
}

// The stored bytes follow the documented little-endian layouts (docs/database.md, "Blob layouts"),
// decoded here by hand from a raw connection.
TEST(GraspDb, BlobsHaveTheDocumentedLayout) {
  ScratchDir dir("layout");
  const std::string path = dir.File("g.db");
  GraspRecord g;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    const auto s = Seed(db);
    Rng rng(8);
    g = RandomGrasp(rng, s.run_id, s.object_id, 0, 3);
    g.contacts[2].link = g.contacts[0].link;  // a link used twice: one name, one index
    db.InsertGrasps({g});
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw,
                               "SELECT g.joints, g.cluster_extents, g.contacts, r.joint_names, r.contact_links "
                               "FROM grasps AS g JOIN runs AS u ON u.id = g.run_id JOIN robots AS r ON r.id = u.robot_id",
                               -1, &st, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  auto bytes = [&](int col) {
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(st, col));
    return std::vector<unsigned char>(p, p + sqlite3_column_bytes(st, col));
  };
  auto le = [](const unsigned char* p, int n) {
    uint64_t u = 0;
    for (int k = 0; k < n; ++k) u |= static_cast<uint64_t>(p[k]) << (8 * k);
    return u;
  };
  auto f64 = [&](const unsigned char* p) {
    const uint64_t u = le(p, 8);
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  };
  auto f32 = [&](const unsigned char* p) {
    const uint32_t u = static_cast<uint32_t>(le(p, 4));
    float v;
    std::memcpy(&v, &u, 4);
    return static_cast<double>(v);
  };
  const auto joints = bytes(0), ext = bytes(1), contacts = bytes(2);
  const auto names = nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, 3)));
  const auto links = nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, 4)));
  ASSERT_EQ(joints.size(), 8 * g.joints.size());
  ASSERT_EQ(names.size(), g.joints.size());
  size_t k = 0;
  for (const auto& [name, v] : g.joints) {  // sorted by name
    EXPECT_EQ(names[k].get<std::string>(), name);
    EXPECT_EQ(f64(joints.data() + 8 * k), v) << name;
    ++k;
  }
  ASSERT_EQ(ext.size(), 96u);
  for (int e = 0; e < kClusterExtents; ++e) EXPECT_EQ(f64(ext.data() + 8 * e), g.cluster_extents[e]);
  ASSERT_EQ(contacts.size(), 3u * 27u);
  EXPECT_EQ(links, nlohmann::json::array({g.contacts[0].link, g.contacts[1].link}));
  for (size_t i = 0; i < 3; ++i) {
    const unsigned char* p = contacts.data() + 27 * i;
    EXPECT_EQ(p[0], static_cast<unsigned char>(g.contacts[i].hand));
    EXPECT_EQ(links.at(le(p + 1, 2)).get<std::string>(), g.contacts[i].link);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(f32(p + 3 + 4 * d), static_cast<double>(static_cast<float>(g.contacts[i].p_OQ_O[d])));
      EXPECT_EQ(f32(p + 15 + 4 * d), static_cast<double>(static_cast<float>(g.contacts[i].n_O[d])));
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(raw);
}

TEST(GraspDb, ExistingAttemptIsSkippedNotDuplicated) {
  ScratchDir dir("unique");
  GraspDb db = GraspDb::Open(dir.File("g.db"), OpenMode::kCreate);
  auto s = Seed(db);
  Rng rng(1);
  std::vector<GraspRecord> batch;
  for (int a = 0; a < 5; ++a) batch.push_back(RandomGrasp(rng, s.run_id, s.object_id, a * 3));
  EXPECT_EQ(db.InsertGrasps(batch).inserted, 5);
  // A resumed run re-submits attempt 3 (different values) and a new attempt 100; 3 is ignored.
  std::vector<GraspRecord> again{RandomGrasp(rng, s.run_id, s.object_id, 3),
                                 RandomGrasp(rng, s.run_id, s.object_id, 100),
                                 RandomGrasp(rng, s.run_id, s.object_id, 100)};
  const InsertResult r = db.InsertGrasps(again);
  EXPECT_EQ(r.inserted, 1);
  EXPECT_EQ(r.skipped, 2);
  EXPECT_EQ(db.CountGrasps(), 6);
  EXPECT_EQ(db.AttemptsDone(s.run_id, s.object_id), (std::set<int64_t>{0, 3, 6, 9, 12, 100}));
  EXPECT_EQ(db.MaxAttempt(s.run_id, s.object_id), 100);
  EXPECT_EQ(db.MaxAttempt(s.run_id, s.object_id + 1), -1);
  // The stored attempt 3 kept its original values and contacts (no extra contacts added).
  const auto stored = db.ReadGrasps(s.object_id, GraspFilter{std::nullopt, std::nullopt, std::nullopt, 2, std::nullopt});
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_EQ(stored[1].attempt, 3);
  EXPECT_EQ(stored[1].epsilon, batch[1].epsilon);
  EXPECT_EQ(stored[1].contacts.size(), batch[1].contacts.size());
  EXPECT_TRUE(db.Verify().empty());
}

TEST(GraspDb, InvalidBatchInsertsNothing) {
  ScratchDir dir("invalid");
  const std::string path = dir.File("g.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  auto s = Seed(db);
  Rng rng(2);
  std::vector<GraspRecord> batch{RandomGrasp(rng, s.run_id, s.object_id, 0),
                                 RandomGrasp(rng, s.run_id, s.object_id, 1)};
  batch[1].epsilon = std::nan("");
  EXPECT_EQ(ErrorOf([&] { db.InsertGrasps(batch); }),
            "insert grasps into '" + path + "': grasp (run 1, object 1, attempt 1): epsilon is not finite (nan)");
  batch[1].epsilon = 0.1;
  batch[1].X_OL.qw = 2;
  EXPECT_NE(ErrorOf([&] { db.InsertGrasps(batch); }).find("left quaternion is not unit"), std::string::npos);
  batch[1] = RandomGrasp(rng, s.run_id, s.object_id, 1);
  batch[1].contacts.clear();
  EXPECT_NE(ErrorOf([&] { db.InsertGrasps(batch); }).find("no contacts"), std::string::npos);
  batch[1] = RandomGrasp(rng, s.run_id, s.object_id, 1);
  batch[1].cluster_volume = 0;
  EXPECT_NE(ErrorOf([&] { db.InsertGrasps(batch); }).find("cluster_volume 0 is not > 0"), std::string::npos);
  // Unknown object: a foreign key error from SQLite; the whole batch rolls back.
  batch[1] = RandomGrasp(rng, s.run_id, s.object_id + 7, 1);
  EXPECT_NE(ErrorOf([&] { db.InsertGrasps(batch); }).find("FOREIGN KEY constraint failed"), std::string::npos);
  EXPECT_EQ(db.CountGrasps(), 0);
  EXPECT_TRUE(db.Verify().empty());
}

TEST(GraspDb, MissingFileIsAnError) {
  ScratchDir dir("missing");
  const std::string path = dir.File("nope.db");
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, OpenMode::kReadOnly); }),
            "open grasp db '" + path + "': no such file");
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, OpenMode::kReadWrite); }),
            "open grasp db '" + path + "': no such file");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(GraspDb, RandomBytesAreNotADatabase) {
  ScratchDir dir("random");
  const std::string path = dir.File("random.db");
  {
    Rng rng(3);
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 10000; ++i) out.put(static_cast<char>(rng.UniformInt(256)));
  }
  for (OpenMode mode : {OpenMode::kCreate, OpenMode::kReadWrite, OpenMode::kReadOnly}) {
    EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, mode); }),
              "open grasp db '" + path + "': file is not a database");
  }
}

TEST(GraspDb, TruncatedDatabaseIsReported) {
  ScratchDir dir("truncated");
  const std::string path = dir.File("t.db");
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    auto s = Seed(db);
    Rng rng(4);
    std::vector<GraspRecord> batch;
    for (int a = 0; a < 400; ++a) batch.push_back(RandomGrasp(rng, s.run_id, s.object_id, a));
    db.InsertGrasps(batch);
  }
  ASSERT_FALSE(std::filesystem::exists(path + "-wal"));  // checkpointed on close
  const auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 100000u);
  std::filesystem::resize_file(path, size / 2);
  // Open may already see it (schema pages); otherwise Verify must.
  std::string error;
  std::vector<std::string> problems;
  try {
    GraspDb db = GraspDb::Open(path, OpenMode::kReadWrite);
    problems = db.Verify();
  } catch (const Error& e) {
    error = e.what();
  }
  if (error.empty()) {
    ASSERT_FALSE(problems.empty());
    EXPECT_TRUE(Contains(problems, "database disk image is malformed") ||
                Contains(problems, "integrity_check"))
        << problems[0];
  } else {
    EXPECT_EQ(error, "open grasp db '" + path + "': database disk image is malformed");
  }
}

TEST(GraspDb, ForeignSqliteFileIsRejected) {
  ScratchDir dir("foreign");
  const std::string path = dir.File("other.db");
  RawExec(path, "CREATE TABLE grasps(a, b); INSERT INTO grasps VALUES (1, 2);");
  for (OpenMode mode : {OpenMode::kCreate, OpenMode::kReadWrite, OpenMode::kReadOnly}) {
    EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, mode); }),
              "open grasp db '" + path + "': not a bigrasp database (user_version 0, expected 7)");
  }
  // The foreign file was not modified.
  RawExec(path, "SELECT a FROM grasps");
}

// Schema 3: candidate kinds and the resting pose round-trip, into export too.
TEST(GraspDb, CandidateKindsAndRestPosesRoundTrip) {
  ScratchDir dir("kinds");
  GraspDb db = GraspDb::Open(dir.File("k.db"), OpenMode::kCreate);
  const auto s = Seed(db, "box");
  Rng rng(5);
  GraspRecord g = RandomGrasp(rng, s.run_id, s.object_id, 0);
  g.left_kind = CandidateKind::kPalm;
  g.rest_pose = 1;
  GraspRecord h = RandomGrasp(rng, s.run_id, s.object_id, 1);
  std::vector<GraspRecord> batch = {g, h};
  db.InsertGrasps(&batch);
  const auto back = db.ReadGrasps(s.object_id);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(back[0] == AsStored(batch[0]));
  EXPECT_TRUE(back[1] == AsStored(batch[1]));
  EXPECT_EQ(back[0].left_kind, CandidateKind::kPalm);
  EXPECT_EQ(back[1].left_kind, CandidateKind::kMedial);
  EXPECT_FALSE(back[1].rest_pose.has_value());
  RestPoseRecord a, b;
  a.pose = 0;
  a.probability = 0.7;
  a.X_SO = PoseRecord{0, 0, 0.1, 1, 0, 0, 0};
  b.pose = 1;
  b.probability = 0.3;
  b.X_SO = PoseRecord{0, 0, 0.05, std::sqrt(0.5), std::sqrt(0.5), 0, 0};
  db.SetRestPoses(s.object_id, {a, b});
  auto rest = db.ReadRestPoses(s.object_id);
  ASSERT_EQ(rest.size(), 2u);
  a.object_id = b.object_id = s.object_id;
  EXPECT_TRUE(rest[0] == a);
  EXPECT_TRUE(rest[1] == b);
  db.SetRestPoses(s.object_id, {b});  // replaces
  EXPECT_EQ(db.ReadRestPoses(s.object_id).size(), 1u);
  RestPoseRecord bad = a;
  bad.probability = 1.5;
  EXPECT_NE(ErrorOf([&] { db.SetRestPoses(s.object_id, {bad}); }).find("probability 1.5 not in [0, 1]"),
            std::string::npos);
  std::ostringstream csv;
  db.Export(ExportFormat::kCsv, csv);
  EXPECT_NE(csv.str().find(",left_kind,right_kind,rest_pose,"), std::string::npos);
  EXPECT_NE(csv.str().find(",palm,medial,1,"), std::string::npos);
  EXPECT_TRUE(db.Verify().empty());
}

TEST(GraspDb, OtherSchemaVersionIsRejected) {
  ScratchDir dir("version");
  const std::string path = dir.File("v.db");
  GraspDb::Open(path, OpenMode::kCreate);
  RawExec(path, "PRAGMA user_version = 8");
  for (OpenMode mode : {OpenMode::kCreate, OpenMode::kReadWrite, OpenMode::kReadOnly}) {
    EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, mode); }),
              "database '" + path + "' has schema version 8, newer than this bigrasp's 7; use a newer bigrasp");
  }
  RawExec(path, "PRAGMA user_version = 0");  // a bigrasp application id with no version
  for (OpenMode mode : {OpenMode::kReadWrite, OpenMode::kReadOnly}) {
    EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, mode); }),
              "open grasp db '" + path +
                  "': schema version 0 is not supported (expected 7); written by another bigrasp version");
  }
}

TEST(GraspDb, EmptyFileIsInitialisedByCreate) {
  ScratchDir dir("empty");
  const std::string path = dir.File("e.db");
  std::ofstream(path).close();
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(path, OpenMode::kReadWrite); }),
            "open grasp db '" + path + "': not a bigrasp database (user_version 0, expected 7)");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  EXPECT_TRUE(db.Verify().empty());
  // Reopening with kCreate keeps the content.
  Seed(db);
  GraspDb again = GraspDb::Open(path, OpenMode::kCreate);
  EXPECT_EQ(again.ListObjects().size(), 1u);
}

TEST(GraspDb, HostileStringsAreStoredVerbatim) {
  ScratchDir dir("hostile");
  GraspDb db = GraspDb::Open(dir.File("h.db"), OpenMode::kCreate);
  const std::string evil = "x'); DROP TABLE grasps;--";
  const std::string evil2 = std::string("a\"b'c;\n\r,\\%_*") + '\0' + "after nul \xC3\xA9 \xF0\x9F\x98\x80";
  const std::string evil3 = "bad utf8 \xFF\xFE'";
  auto s = Seed(db, evil);
  ObjectRecord o2;
  o2.name = evil2;
  o2.mesh_path = evil3;
  o2.mesh_sha256 = evil;
  const int64_t id2 = db.UpsertObject(o2);
  db.SetObjectStatus(id2, ObjectStatus::kFailed, evil2);
  Rng rng(5);
  GraspRecord g = RandomGrasp(rng, s.run_id, s.object_id, 0, 2);
  g.contacts[0].link = evil;
  g.contacts[1].link = evil2;
  g.joints[evil] = 0.5;
  g.joints[evil2] = -0.5;
  db.InsertGrasps({g});
  const auto found = db.FindObject(evil);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->name, evil);
  const auto o2r = db.FindObject(evil2);
  ASSERT_TRUE(o2r.has_value());
  EXPECT_EQ(o2r->name, evil2);
  EXPECT_EQ(o2r->name.size(), evil2.size());
  EXPECT_EQ(o2r->mesh_path, evil3);
  EXPECT_EQ(o2r->error, evil2);
  EXPECT_EQ(o2r->status, ObjectStatus::kFailed);
  const auto read = db.ReadGrasps(s.object_id);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].contacts[0].link, evil);
  EXPECT_EQ(read[0].contacts[1].link, evil2);
  EXPECT_EQ(read[0].joints.at(evil), 0.5);
  EXPECT_EQ(read[0].joints.at(evil2), -0.5);
  EXPECT_FALSE(db.FindObject("x").has_value());
  EXPECT_EQ(db.CountGrasps(), 1);  // table intact
  EXPECT_TRUE(db.Verify().empty());
  std::ostringstream json, csv;
  db.Export(ExportFormat::kJson, json);  // invalid UTF-8 is replaced, not a crash
  db.Export(ExportFormat::kCsv, csv);
  EXPECT_FALSE(nlohmann::json::parse(json.str(), nullptr, false).is_discarded());
}

TEST(GraspDb, UpsertObjectRefusesToChangeMeshUnderGrasps) {
  ScratchDir dir("upsert");
  const std::string path = dir.File("u.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  auto s = Seed(db);
  ObjectRecord o = *db.ReadObject(s.object_id);
  o.mesh_path = "/moved/vase.obj";
  EXPECT_EQ(db.UpsertObject(o), s.object_id);  // same mesh: path update is fine
  EXPECT_EQ(db.ReadObject(s.object_id)->mesh_path, "/moved/vase.obj");
  Rng rng(6);
  db.InsertGrasps({RandomGrasp(rng, s.run_id, s.object_id, 0)});
  o.mesh_sha256 = std::string(64, 'd');
  EXPECT_EQ(ErrorOf([&] { db.UpsertObject(o); }),
            "upsert object into '" + path +
                "': object 'vase': mesh sha256/scale differ from the stored ones and 1 grasps refer to "
                "the stored mesh");
  RobotRecord r = db.ListRobots()[0];
  EXPECT_EQ(db.UpsertRobot(r), s.robot_id);
  r.urdf_sha256 = std::string(64, 'e');
  EXPECT_NE(db.UpsertRobot(r), s.robot_id);
  EXPECT_NE(ErrorOf([&] { db.SetObjectStatus(999, ObjectStatus::kDone); }).find("no object with id 999"),
            std::string::npos);
}

TEST(GraspDb, ReadOnlyRejectsWrites) {
  ScratchDir dir("readonly");
  const std::string path = dir.File("r.db");
  testing::SeededDb s;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    s = Seed(db);
  }
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  EXPECT_EQ(db.ListObjects().size(), 1u);
  Rng rng(8);
  EXPECT_EQ(ErrorOf([&] { db.InsertGrasps({RandomGrasp(rng, s.run_id, s.object_id, 0)}); }),
            "insert grasps into '" + path + "': database opened read-only");
}

TEST(GraspDb, CoaBoxQueryEqualsBruteForce) {
  ScratchDir dir("rtree");
  GraspDb db = GraspDb::Open(dir.File("q.db"), OpenMode::kCreate);
  auto s = Seed(db);
  ObjectRecord other;
  other.name = "bicycle";
  const int64_t other_id = db.UpsertObject(other);
  Rng rng(9);
  std::vector<GraspRecord> grasps;
  for (int a = 0; a < 3000; ++a) {
    GraspRecord g = RandomGrasp(rng, s.run_id, a % 3 == 0 ? other_id : s.object_id, a, 1);
    if (a % 10 == 0) g.X_OC.x = 0.1;  // exactly on a box face below (not representable as float)
    grasps.push_back(std::move(g));
  }
  db.InsertGrasps(&grasps);
  for (int q = 0; q < 200; ++q) {
    Box3 box;
    for (int k = 0; k < 3; ++k) {
      const double a = rng.Uniform(-1.1, 1.1), b = rng.Uniform(-1.1, 1.1);
      box.min[k] = std::min(a, b);
      box.max[k] = std::max(a, b);
    }
    if (q % 4 == 0) box.min.x() = 0.1;
    if (q % 4 == 1) box.max.x() = 0.1;
    if (q % 4 == 2) box.max.x() = std::nextafter(0.1, 0.0);  // excludes 0.1 exactly
    for (int64_t object : {s.object_id, other_id}) {
      std::vector<int64_t> expected;
      for (const auto& g : grasps) {
        if (g.object_id == object && box.Contains(Vec3(g.X_OC.x, g.X_OC.y, g.X_OC.z))) {
          expected.push_back(g.id);
        }
      }
      EXPECT_EQ(db.QueryCoaBox(object, box), expected) << "query " << q;
    }
  }
  EXPECT_TRUE(db.Verify().empty());
}

// The query's lean read path returns exactly the written values of the matching grasps, by id, for
// each of its three statements (no box, box by scan, box by R*Tree), and its counts agree.
TEST(GraspDb, SummariesEqualTheWrittenGrasps) {
  ScratchDir dir("summaries");
  const std::string path = dir.File("s.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  auto s = Seed(db);
  ObjectRecord other;
  other.name = "bicycle";
  const int64_t other_id = db.UpsertObject(other);
  Rng rng(11);
  std::vector<GraspRecord> grasps;
  for (int a = 0; a < 900; ++a) {
    GraspRecord g = RandomGrasp(rng, s.run_id, a % 3 == 0 ? other_id : s.object_id, a, 1);
    if (a % 4 == 1) g.rest_pose = a % 3;
    grasps.push_back(std::move(g));
  }
  db.InsertGrasps(&grasps);
  for (int q = 0; q < 40; ++q) {
    std::optional<Box3> box;
    if (q % 3 != 0) {
      box.emplace();
      for (int k = 0; k < 3; ++k) {
        const double a = rng.Uniform(-1.1, 1.1), b = rng.Uniform(-1.1, 1.1);
        box->min[k] = std::min(a, b);
        box->max[k] = std::max(a, b);
      }
    }
    const std::optional<double> min_eps = q % 2 ? std::optional<double>(0.25) : std::nullopt;
    for (int64_t object : {s.object_id, other_id}) {
      std::vector<const GraspRecord*> expected;
      int64_t count = 0, count_rest = 0;
      for (const auto& g : grasps) {
        if (g.object_id != object || (min_eps && g.epsilon < *min_eps)) continue;
        ++count;
        if (!g.rest_pose || *g.rest_pose == 0 || *g.rest_pose == 2) ++count_rest;
        if (!box || box->Contains(Vec3(g.X_OC.x, g.X_OC.y, g.X_OC.z))) expected.push_back(&g);
      }
      EXPECT_EQ(db.CountObjectGrasps(object, min_eps), count);
      EXPECT_EQ(db.CountObjectGrasps(object, min_eps, {0, 2}), count_rest);
      for (bool use_rtree : {false, true}) {
        size_t i = 0;
        db.ForEachSummary(object, min_eps, box, use_rtree, [&](const GraspSummary& g) {
          ASSERT_LT(i, expected.size());
          const GraspRecord& w = *expected[i++];
          EXPECT_EQ(g.id, w.id);
          EXPECT_EQ(g.attempt, w.attempt);
          EXPECT_EQ(g.X_OC, w.X_OC);
          EXPECT_EQ(g.epsilon, w.epsilon);
          EXPECT_EQ(g.manip_left, w.manip_left);
          EXPECT_EQ(g.manip_right, w.manip_right);
          EXPECT_EQ(g.cluster_volume, w.cluster_volume);
          EXPECT_EQ(g.cluster_extents, w.cluster_extents);
          EXPECT_EQ(g.rest_pose, w.rest_pose);
        });
        EXPECT_EQ(i, expected.size()) << "query " << q << " rtree " << use_rtree;
      }
    }
    if (box) {
      for (int64_t object : {s.object_id, other_id}) {
        int64_t in_box = 0;  // the object's grasps in the box: all in the ranges the count sums
        for (const auto& g : grasps) {
          in_box += g.object_id == object && box->Contains(Vec3(g.X_OC.x, g.X_OC.y, g.X_OC.z));
        }
        EXPECT_GE(db.CountCoaRtreeBox(object, *box, 100000), in_box);  // float boxes contain the doubles
        EXPECT_LE(db.CountCoaRtreeBox(object, *box, 3), 3);
      }
    }
  }
  // Entry 1 of the float64[12] blob made inf (bytes 9..16), then a blob of the wrong length (written
  // past the CHECK constraint, as a foreign tool might).
  RawExec(path, "UPDATE grasps SET cluster_extents = CAST(substr(cluster_extents, 1, 8) || X'000000000000F07F' || "
                "substr(cluster_extents, 17) AS BLOB) WHERE id = " + std::to_string(grasps[0].id));
  EXPECT_EQ(ErrorOf([&] { db.ForEachSummary(grasps[0].object_id, std::nullopt, std::nullopt, false,
                                            [](const GraspSummary&) {}); }),
            "query '" + path + "': grasp " + std::to_string(grasps[0].id) +
                ": cluster_extents entry 1 is not a finite number");
  RawExec(path, "PRAGMA ignore_check_constraints = ON; UPDATE grasps SET cluster_extents = X'0102' WHERE id = " +
                    std::to_string(grasps[0].id));
  EXPECT_EQ(ErrorOf([&] { db.ForEachSummary(grasps[0].object_id, std::nullopt, std::nullopt, false,
                                            [](const GraspSummary&) {}); }),
            "query '" + path + "': grasp " + std::to_string(grasps[0].id) +
                ": cluster_extents is not a blob of 12 float64");
}

TEST(GraspDb, VerifyReportsEachKindOfDamage) {
  ScratchDir dir("verify");
  const std::string path = dir.File("v.db");
  std::vector<GraspRecord> grasps;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    auto s = Seed(db);
    Rng rng(10);
    for (int a = 0; a < 10; ++a) grasps.push_back(RandomGrasp(rng, s.run_id, s.object_id, a));
    db.InsertGrasps(&grasps);
    ASSERT_TRUE(db.Verify().empty());
  }
  auto id = [&](int i) { return std::to_string(grasps[i].id); };
  const std::string object = std::to_string(grasps[0].object_id), next = std::to_string(grasps[0].object_id + 1);
  // Blob damage by byte offsets of the documented layouts (docs/database.md, "Blob layouts"): the
  // joints' value 1 (bytes 9..16) made NaN; contact 0's nx (float32 at bytes 16..19) made 5.0;
  // contact 0's link index (uint16 at bytes 2..3) made 65535; a cluster_extents blob of the wrong
  // length written past the CHECK constraint.
  RawExec(path, "UPDATE grasps SET left_qw = 2 WHERE id = " + id(0) + ";"
                "UPDATE grasps SET contacts = X'' WHERE id = " + id(1) + ";"
                "PRAGMA ignore_check_constraints = ON;"
                "UPDATE grasps SET cluster_extents = X'00' WHERE id = " + id(2) + ";"
                "PRAGMA ignore_check_constraints = OFF;"
                "UPDATE grasps SET cluster_volume = 0 WHERE id = " + id(3) + ";"
                // The R*Tree's groups replaced by one per grasp: none for grasp 4, grasp 8's 1 m off,
                // grasp 9's in the next object's range (the fourth dimension) with its own object_id.
                "DELETE FROM grasps_coa_rtree;"
                "INSERT INTO grasps_coa_rtree (min_x, max_x, min_y, max_y, min_z, max_z, min_object, max_object, "
                "object_id, ids) "
                "SELECT coa_x + d, coa_x + d, coa_y, coa_y, coa_z, coa_z, object_id + o, object_id + o, object_id, "
                "CAST(id AS TEXT) "
                "FROM (SELECT *, CASE id WHEN " + id(8) + " THEN 1.0 ELSE 0.0 END AS d, "
                "CASE id WHEN " + id(9) + " THEN 1 ELSE 0 END AS o FROM grasps) "
                "WHERE id <> " + id(4) + ";"
                "UPDATE grasps SET epsilon = 'abc' WHERE id = " + id(5) + ";"
                "UPDATE grasps SET joints = CAST(substr(joints, 1, 8) || X'000000000000F87F' || substr(joints, 17) AS BLOB) "
                "WHERE id = " + id(6) + ";"
                "UPDATE grasps SET contacts = CAST(substr(contacts, 1, 15) || X'0000A040' || substr(contacts, 20) AS BLOB) "
                "WHERE id = " + id(0) + ";"
                "UPDATE grasps SET contacts = CAST(substr(contacts, 1, 1) || X'FFFF' || substr(contacts, 4) AS BLOB) "
                "WHERE id = " + id(7) + ";");
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  const auto problems = db.Verify();
  EXPECT_TRUE(Contains(problems, "grasp " + id(0) + ": left quaternion is not unit"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(1) + ": no contacts"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(2) + ": cluster_extents is not a blob of 12 float64"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(3) + ": cluster_volume 0 is not > 0"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(4) + ": no R*Tree row"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(8) + ": R*Tree box does not contain p_OC"));
  const int64_t row9 = RawInt(path, "SELECT id FROM grasps_coa_rtree WHERE ids = '" + id(9) + "'");
  EXPECT_TRUE(Contains(problems, "R*Tree row " + std::to_string(row9) + ": object range " + next + ".." + next +
                                     " does not contain object " + object));
  EXPECT_TRUE(Contains(problems, "grasp " + id(9) + ": no R*Tree row"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(5) + ": epsilon is not a finite number"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(6) + ": joint 'l_arm_joint_1' is not a finite number (nan)"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(0) + ": contact 0: normal is not unit"));
  EXPECT_TRUE(Contains(problems, "grasp " + id(7) + ": contact 0: link index 65535 is not in its robot's "
                                 "contact_links (12)"));
  EXPECT_EQ(problems.size(), 12u) << ::testing::PrintToString(problems);
  // The read paths name the damage too.
  EXPECT_EQ(ErrorOf([&] { db.ReadGrasp(grasps[6].id); }),
            "read grasp from '" + path + "': grasp " + id(6) + ": joint 'l_arm_joint_1' is nan, not a finite number "
            "(run 'bigrasp db verify " + path + "')");
  EXPECT_EQ(ErrorOf([&] { db.ReadGrasp(grasps[7].id); }),
            "read grasp from '" + path + "': grasp " + id(7) + ": contact 0 has link index 65535; robot 1 has 12 "
            "contact_links (run 'bigrasp db verify " + path + "')");
}

TEST(GraspDb, VerifyReportsAnExhaustedOrFailedObjectWithoutReason) {
  ScratchDir dir("verify_status");
  const std::string path = dir.File("v.db");
  int64_t object_id = 0;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    object_id = Seed(db).object_id;
    db.SetObjectStatus(object_id, ObjectStatus::kExhausted, "no attempt got past the IK");
    EXPECT_TRUE(db.Verify().empty());
    db.SetObjectStatus(object_id, ObjectStatus::kExhausted, "");
    EXPECT_EQ(db.Verify(), std::vector<std::string>{"object " + std::to_string(object_id) +
                                                    ": status 'exhausted' without a reason"});
    db.SetObjectStatus(object_id, ObjectStatus::kFailed, "");
    EXPECT_EQ(db.Verify(), std::vector<std::string>{"object " + std::to_string(object_id) +
                                                    ": status 'failed' without a reason"});
    for (ObjectStatus st : {ObjectStatus::kDone, ObjectStatus::kInterrupted, ObjectStatus::kRunning,
                            ObjectStatus::kPending}) {
      db.SetObjectStatus(object_id, st);
      EXPECT_TRUE(db.Verify().empty()) << ObjectStatusName(st);
    }
  }
  // The CHECK constraint admits exactly the six statuses.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(raw, "UPDATE objects SET status = 'bogus'", nullptr, nullptr, nullptr),
            SQLITE_CONSTRAINT);
  EXPECT_EQ(sqlite3_exec(raw, "UPDATE objects SET status = 'interrupted'", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
}

// ---- migrations from schema versions 1, 2 and 3 ----------------------------------------------------

const std::string kV1Schema = std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v1.sql";
const std::string kV2Schema = std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v2.sql";
const std::string kV3Schema = std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v3.sql";

// Writes grasps into an old-version file the way that version's InsertGrasps did: joints and
// cluster_extents as JSON text (nlohmann's round-trip-exact doubles), one contacts row per contact
// with float64 columns and the link name as text, and (version 3) the kinds and resting pose. Keeps
// each record's id.
void WriteOldGrasps(const std::string& path, int version, const std::vector<GraspRecord>& grasps) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr), SQLITE_OK);
  const std::string cols = std::string("id, run_id, object_id, attempt, "
                                       "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
                                       "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
                                       "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, joints, epsilon, "
                                       "gws_volume, manip_left, manip_right, cluster_volume, cluster_extents, "
                                       "left_candidate, right_candidate") +
                           (version >= 3 ? ", left_kind, right_kind, rest_pose" : "");
  const int n = version >= 3 ? 37 : 34;
  std::string marks;
  for (int k = 0; k < n; ++k) marks += k ? ", ?" : "?";
  sqlite3_stmt* g = nullptr;
  sqlite3_stmt* c = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, ("INSERT INTO grasps (" + cols + ") VALUES (" + marks + ")").c_str(), -1, &g,
                               nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db);
  ASSERT_EQ(sqlite3_prepare_v2(db, "INSERT INTO contacts VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", -1, &c, nullptr),
            SQLITE_OK);
  for (const GraspRecord& r : grasps) {
    int i = 1;
    for (int64_t v : {r.id, r.run_id, r.object_id, r.attempt}) sqlite3_bind_int64(g, i++, v);
    for (const PoseRecord* p : {&r.X_OL, &r.X_OR, &r.X_OC})
      for (double v : {p->x, p->y, p->z, p->qw, p->qx, p->qy, p->qz}) sqlite3_bind_double(g, i++, v);
    const std::string joints = nlohmann::json(r.joints).dump();
    const std::string ext = nlohmann::json(r.cluster_extents).dump();
    sqlite3_bind_text(g, i++, joints.c_str(), -1, SQLITE_TRANSIENT);
    for (double v : {r.epsilon, r.gws_volume, r.manip_left, r.manip_right, r.cluster_volume})
      sqlite3_bind_double(g, i++, v);
    sqlite3_bind_text(g, i++, ext.c_str(), -1, SQLITE_TRANSIENT);
    for (const auto& cand : {r.left_candidate, r.right_candidate}) {
      if (cand) sqlite3_bind_int64(g, i++, *cand); else sqlite3_bind_null(g, i++);
    }
    if (version >= 3) {
      sqlite3_bind_text(g, i++, CandidateKindName(r.left_kind), -1, SQLITE_STATIC);
      sqlite3_bind_text(g, i++, CandidateKindName(r.right_kind), -1, SQLITE_STATIC);
      if (r.rest_pose) sqlite3_bind_int64(g, i++, *r.rest_pose); else sqlite3_bind_null(g, i++);
    }
    ASSERT_EQ(sqlite3_step(g), SQLITE_DONE) << sqlite3_errmsg(db);
    sqlite3_reset(g);
    for (const ContactRecord& ct : r.contacts) {
      const std::string hand(1, ct.hand);
      sqlite3_bind_int64(c, 1, r.id);
      sqlite3_bind_text(c, 2, hand.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(c, 3, ct.link.data(), static_cast<int>(ct.link.size()), SQLITE_TRANSIENT);
      for (int k = 0; k < 3; ++k) {
        sqlite3_bind_double(c, 4 + k, ct.p_OQ_O[k]);
        sqlite3_bind_double(c, 7 + k, ct.n_O[k]);
      }
      ASSERT_EQ(sqlite3_step(c), SQLITE_DONE) << sqlite3_errmsg(db);
      sqlite3_reset(c);
    }
  }
  sqlite3_finalize(g);
  sqlite3_finalize(c);
  ASSERT_EQ(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

// A real old-version file (1, 2 or 3): created by that version's frozen schema
// (tests/db/data/grasp_db_vN.sql), its robots, objects, runs and counters copied from a current
// database (same columns but the robots' new ones), its grasps written as that version wrote them
// (WriteOldGrasps) with the ids the current database gave them. Objects get ids 1, 3 (id 2 deleted)
// to show ids are kept. f.grasps are the records as written (contacts in float64).
struct V1Fixture {
  std::string v1, source;
  int64_t vase = 0, bowl = 0;
  std::vector<GraspRecord> grasps;
};

V1Fixture MakeVersion1File(const ScratchDir& dir, int version = 1) {
  V1Fixture f;
  f.v1 = dir.File("v" + std::to_string(version) + ".db");
  f.source = dir.File("source.db");
  {
    GraspDb db = GraspDb::Open(f.source, OpenMode::kCreate);
    const auto s = Seed(db, "vase");
    f.vase = s.object_id;
    ObjectRecord gone;
    gone.name = "gone";
    gone.mesh_path = "/x/gone.obj";
    const int64_t gone_id = db.UpsertObject(gone);
    ObjectRecord bowl;
    bowl.name = "bowl";
    bowl.mesh_path = "/x/bowl.obj";
    bowl.mesh_sha256 = std::string(64, 'd');
    f.bowl = db.UpsertObject(bowl);
    RawExec(f.source, "DELETE FROM objects WHERE id = " + std::to_string(gone_id));
    db.SetObjectStatus(f.vase, ObjectStatus::kDone);
    db.SetObjectStatus(f.bowl, ObjectStatus::kFailed, "load mesh '/x/bowl.obj': no such file");
    Rng rng(21);
    for (int a = 0; a < 9; ++a) f.grasps.push_back(RandomGrasp(rng, s.run_id, s.object_id, 3 * a));
    if (version >= 3) {  // what version 3 added
      f.grasps[1].left_kind = CandidateKind::kPalm;
      f.grasps[2].right_kind = CandidateKind::kPalm;
      f.grasps[2].rest_pose = 1;
    }
    db.InsertGrasps(&f.grasps);  // for the ids
    RunObjectStats st;
    st.run_id = s.run_id;
    st.object_id = s.object_id;
    st.attempts = 27;
    st.valid_grasps = 9;
    st.extra_json = R"({"next_attempt": 27})";
    db.UpsertRunStats(st);
    db.FinishRun(s.run_id, R"({"grasps": 9})");
  }
  const std::string old_sql = ReadFile(version == 1 ? kV1Schema : version == 2 ? kV2Schema : kV3Schema);
  EXPECT_NE(old_sql.find("PRAGMA user_version = " + std::to_string(version) + ";"), std::string::npos);
  if (version == 1) {
    EXPECT_NE(old_sql.find("CHECK (status IN ('pending', 'running', 'done', 'failed'))"), std::string::npos);
  }
  RawExec(f.v1, "PRAGMA journal_mode = WAL;" + old_sql);
  RawExec(f.v1, "ATTACH '" + f.source + "' AS src; BEGIN;"
                "INSERT INTO robots SELECT id, name, profile_sha256, urdf_sha256, profile_json, created_at "
                "FROM src.robots;"
                "INSERT INTO objects SELECT * FROM src.objects;"
                "INSERT INTO runs SELECT * FROM src.runs;"
                "INSERT INTO run_object_stats SELECT * FROM src.run_object_stats;"
                "COMMIT; DETACH src;");
  WriteOldGrasps(f.v1, version, f.grasps);  // the trigger fills the R*Tree
  return f;
}

// The column list (name, type, notnull, default, pk) of a table, as one string.
std::string RawTableInfo(const std::string& path, const std::string& table) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, ("PRAGMA table_info(" + table + ")").c_str(), -1, &st, nullptr), SQLITE_OK);
  std::string out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    for (int k = 1; k < 6; ++k) {
      const unsigned char* t = sqlite3_column_text(st, k);
      out += (t ? reinterpret_cast<const char*>(t) : "NULL") + std::string("|");
    }
    out += "\n";
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(GraspDbMigration, Version1FileIsMigratedInPlaceKeepingIdsAndRows) {
  ScratchDir dir("migrate");
  const V1Fixture f = MakeVersion1File(dir);
  ASSERT_EQ(RawInt(f.v1, "PRAGMA user_version"), 1);
  ASSERT_EQ(RawInt(f.v1, "SELECT count(*) FROM grasps_coa_rtree"), 9);
  const std::vector<ObjectRecord> objects_before = GraspDb::Open(f.source, OpenMode::kReadOnly).ListObjects();
  ASSERT_EQ(objects_before.size(), 2u);
  ASSERT_EQ(objects_before[1].id, 3);  // id 2 was deleted: the ids have a gap

  {
    GraspDb db = GraspDb::Open(f.v1, OpenMode::kReadWrite);
    EXPECT_EQ(db.schema_version_at_open(), 1);
    EXPECT_TRUE(db.Verify().empty()) << ::testing::PrintToString(db.Verify());
    const auto objects = db.ListObjects();
    ASSERT_EQ(objects.size(), objects_before.size());
    for (size_t i = 0; i < objects.size(); ++i) {
      EXPECT_EQ(objects[i].id, objects_before[i].id);
      EXPECT_EQ(objects[i].name, objects_before[i].name);
      EXPECT_EQ(objects[i].mesh_path, objects_before[i].mesh_path);
      EXPECT_EQ(objects[i].mesh_sha256, objects_before[i].mesh_sha256);
      EXPECT_EQ(objects[i].scale, objects_before[i].scale);
      EXPECT_EQ(objects[i].p_OM_O, objects_before[i].p_OM_O);
      EXPECT_EQ(objects[i].torque_scale, objects_before[i].torque_scale);
      EXPECT_EQ(objects[i].status, objects_before[i].status);
      EXPECT_EQ(objects[i].error, objects_before[i].error);
      EXPECT_EQ(objects[i].updated_at, objects_before[i].updated_at);
    }
    const auto grasps = db.ReadGrasps(f.vase);
    ASSERT_EQ(grasps.size(), f.grasps.size());
    for (size_t i = 0; i < grasps.size(); ++i) EXPECT_TRUE(grasps[i] == AsStored(f.grasps[i])) << "grasp " << i;
    EXPECT_EQ(db.ReadRunStats(1).at(0).attempts, 27);
    EXPECT_EQ(db.QueryCoaBox(f.vase, Box3{Vec3(-2, -2, -2), Vec3(2, 2, 2)}).size(), 9u);
    // The new statuses are accepted, and the foreign keys still hold (enforced: a grasp of a
    // missing object is refused).
    db.SetObjectStatus(f.bowl, ObjectStatus::kExhausted, "0 grasp candidates");
    db.SetObjectStatus(f.vase, ObjectStatus::kInterrupted);
    GraspRecord orphan = f.grasps[0];
    orphan.object_id = 2;
    orphan.attempt = 100;
    EXPECT_NE(ErrorOf([&] { db.InsertGrasps({orphan}); }).find("FOREIGN KEY constraint failed"), std::string::npos);
  }
  EXPECT_EQ(RawInt(f.v1, "PRAGMA user_version"), GraspDb::SchemaVersion());  // 1 -> 2 -> ... -> current in one open
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master WHERE name = 'objects_v2'"), 0);
  // The migrated tables are the ones a new file gets.
  const std::string fresh = dir.File("fresh.db");
  GraspDb::Open(fresh, OpenMode::kCreate);
  for (const char* table : {"robots", "objects", "grasps", "rest_poses"}) {
    EXPECT_EQ(RawTableInfo(f.v1, table), RawTableInfo(fresh, table)) << table;
  }
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master WHERE tbl_name = 'objects'"),
            RawInt(fresh, "SELECT count(*) FROM sqlite_master WHERE tbl_name = 'objects'"));
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master"), RawInt(fresh, "SELECT count(*) FROM sqlite_master"));
  // Opening again does nothing more.
  EXPECT_EQ(GraspDb::Open(f.v1, OpenMode::kReadWrite).schema_version_at_open(), GraspDb::SchemaVersion());
  EXPECT_EQ(GraspDb::Open(f.v1, OpenMode::kReadOnly).ReadObject(f.bowl)->status, ObjectStatus::kExhausted);
}

// Version 2 -> 3: the grasps gain candidate kinds ('medial') and no resting pose; rest_poses exists.
TEST(GraspDbMigration, Version2GainsCandidateKindsAndRestPoses) {
  ScratchDir dir("migrate_v2");
  const V1Fixture f = MakeVersion1File(dir, 2);
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(f.v1, OpenMode::kReadOnly); }),
            "open grasp db '" + f.v1 + "': schema version 2 is older than this bigrasp's 7; migrate it "
            "in place with 'bigrasp db migrate " + f.v1 + "' (any plan into it does the same)");
  {
    GraspDb db = GraspDb::Open(f.v1, OpenMode::kReadWrite);
    EXPECT_EQ(db.schema_version_at_open(), 2);
    EXPECT_TRUE(db.Verify().empty());
    const auto grasps = db.ReadGrasps(f.vase);
    ASSERT_EQ(grasps.size(), f.grasps.size());
    for (size_t i = 0; i < grasps.size(); ++i) {
      GraspRecord expected = AsStored(f.grasps[i]);
      expected.left_kind = expected.right_kind = CandidateKind::kMedial;
      expected.rest_pose.reset();
      EXPECT_TRUE(grasps[i] == expected) << i;
    }
    RestPoseRecord rp;
    rp.pose = 0;
    rp.probability = 0.5;
    db.SetRestPoses(f.vase, {rp});
    EXPECT_EQ(db.ReadRestPoses(f.vase).size(), 1u);
  }
  EXPECT_EQ(RawInt(f.v1, "PRAGMA user_version"), GraspDb::SchemaVersion());
  const std::string fresh = dir.File("fresh.db");
  GraspDb::Open(fresh, OpenMode::kCreate);
  for (const char* table : {"robots", "objects", "grasps", "rest_poses"}) {
    EXPECT_EQ(RawTableInfo(f.v1, table), RawTableInfo(fresh, table)) << table;
  }
}

// Version 3 -> 4: joints, cluster_extents and contacts become blobs; every value survives (bit-exactly,
// the contacts to float32), the ids stay, the contacts table goes.
TEST(GraspDbMigration, Version3GetsCompactRowsKeepingEveryValue) {
  ScratchDir dir("migrate_v3");
  const V1Fixture f = MakeVersion1File(dir, 3);
  ASSERT_EQ(RawInt(f.v1, "SELECT count(*) FROM contacts"), 9 * 12);
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(f.v1, OpenMode::kReadOnly); }),
            "open grasp db '" + f.v1 + "': schema version 3 is older than this bigrasp's 7; migrate it "
            "in place with 'bigrasp db migrate " + f.v1 + "' (any plan into it does the same)");
  {
    GraspDb db = GraspDb::Open(f.v1, OpenMode::kReadWrite);
    EXPECT_EQ(db.schema_version_at_open(), 3);
    EXPECT_TRUE(db.Verify().empty()) << ::testing::PrintToString(db.Verify());
    const auto grasps = db.ReadGrasps(f.vase);
    ASSERT_EQ(grasps.size(), f.grasps.size());
    for (size_t i = 0; i < grasps.size(); ++i) {
      EXPECT_EQ(grasps[i].id, f.grasps[i].id);
      EXPECT_TRUE(grasps[i] == AsStored(f.grasps[i])) << "grasp " << i;
      for (size_t k = 0; k < grasps[i].contacts.size(); ++k) {
        for (int d = 0; d < 3; ++d) {
          const double p = f.grasps[i].contacts[k].p_OQ_O[d];
          EXPECT_LE(std::abs(grasps[i].contacts[k].p_OQ_O[d] - p), std::ldexp(std::abs(p), -24));
        }
      }
    }
    EXPECT_EQ(grasps[1].left_kind, CandidateKind::kPalm);
    EXPECT_EQ(grasps[2].rest_pose, std::optional<int64_t>(1));
    EXPECT_EQ(db.Info().contacts, 9 * 12);
    EXPECT_EQ(db.QueryCoaBox(f.vase, Box3{Vec3(-2, -2, -2), Vec3(2, 2, 2)}).size(), 9u);
    // New grasps go in as on a new file.
    Rng rng(4);
    db.InsertGrasps({RandomGrasp(rng, f.grasps[0].run_id, f.vase, 1000)});
    EXPECT_TRUE(db.Verify().empty());
  }
  EXPECT_EQ(RawInt(f.v1, "PRAGMA user_version"), GraspDb::SchemaVersion());
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master WHERE name IN ('contacts', 'contacts_grasp', "
                         "'grasps_v4')"),
            0);
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM robot_joints WHERE robot_id = 1"), 20);
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM robot_links WHERE robot_id = 1"), 12);
  EXPECT_EQ(RawInt(f.v1, "SELECT min(length(joints)) FROM grasps"), 20 * 8);
  EXPECT_EQ(RawInt(f.v1, "SELECT max(length(contacts)) FROM grasps"), 12 * 27);
  const std::string fresh = dir.File("fresh.db");
  GraspDb::Open(fresh, OpenMode::kCreate);
  for (const char* table : {"robots", "objects", "grasps", "rest_poses"}) {
    EXPECT_EQ(RawTableInfo(f.v1, table), RawTableInfo(fresh, table)) << table;
  }
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master"), RawInt(fresh, "SELECT count(*) FROM sqlite_master"));
}

// Schema 4 keeps one joint order per robot: an old file whose grasps of one robot have different
// joint names cannot be converted; the whole migration rolls back, naming both grasps.
TEST(GraspDbMigration, Version3WithTwoJointSetsForOneRobotIsNotMigrated) {
  ScratchDir dir("migrate_v3_joints");
  const V1Fixture f = MakeVersion1File(dir, 3);
  RawExec(f.v1, "UPDATE grasps SET joints = '{\"a\": 1}' WHERE id = " + std::to_string(f.grasps[4].id));
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(f.v1, OpenMode::kReadWrite); }),
            "open grasp db '" + f.v1 + "': migrate schema 3 -> 4: grasp " + std::to_string(f.grasps[4].id) +
                " has other joints than grasp " + std::to_string(f.grasps[0].id) +
                " of the same robot (robot 1, 1 vs 20 joints); schema 4 stores one joint order per robot; the "
                "file was not changed");
  EXPECT_EQ(RawInt(f.v1, "PRAGMA user_version"), 3);
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM contacts"), 9 * 12);
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master WHERE name = 'grasps_v4'"), 0);
}

TEST(GraspDbMigration, ReadOnlyOpenOfVersion1AsksForMigrationAndChangesNothing) {
  ScratchDir dir("migrate_ro");
  const V1Fixture f = MakeVersion1File(dir);
  EXPECT_EQ(ErrorOf([&] { GraspDb::Open(f.v1, OpenMode::kReadOnly); }),
            "open grasp db '" + f.v1 + "': schema version 1 is older than this bigrasp's 7; migrate it "
            "in place with 'bigrasp db migrate " + f.v1 + "' (any plan into it does the same)");
  EXPECT_EQ(RawInt(f.v1, "PRAGMA user_version"), 1);
}

TEST(GraspDbMigration, BrokenVersion1FileIsNotMigrated) {
  ScratchDir dir("migrate_broken");
  const V1Fixture f = MakeVersion1File(dir);
  // A grasp of a missing object (possible in a file written with foreign keys off).
  RawExec(f.v1, "UPDATE grasps SET object_id = 2 WHERE id = " + std::to_string(f.grasps[4].id));
  const std::string err = ErrorOf([&] { GraspDb::Open(f.v1, OpenMode::kReadWrite); });
  EXPECT_EQ(err, "open grasp db '" + f.v1 + "': migrate schema 1 -> 2: grasps row " +
                     std::to_string(f.grasps[4].id) +
                     " refers to a missing objects row; the file was not changed");
  // Rolled back: still version 1 with the old table (its CHECK refuses 'exhausted').
  EXPECT_EQ(RawInt(f.v1, "PRAGMA user_version"), 1);
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM objects"), 2);
  EXPECT_EQ(RawInt(f.v1, "SELECT count(*) FROM sqlite_master WHERE name = 'objects_v2'"), 0);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(f.v1.c_str(), &raw), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(raw, "UPDATE objects SET status = 'exhausted'", nullptr, nullptr, nullptr),
            SQLITE_CONSTRAINT);
  sqlite3_close(raw);
}

// A minimal RFC 4180 CSV reader for the export test.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field);
      field.clear();
    } else if (c == '\n') {
      rows.back().push_back(field);
      field.clear();
      rows.emplace_back();
    } else {
      field += c;
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

TEST(GraspDb, ExportFormatsParseAndMatch) {
  ScratchDir dir("export");
  GraspDb db = GraspDb::Open(dir.File("x.db"), OpenMode::kCreate);
  auto s = Seed(db, "va,se \"quoted\"\nline");
  Rng rng(11);
  std::vector<GraspRecord> grasps;
  for (int a = 0; a < 25; ++a) grasps.push_back(RandomGrasp(rng, s.run_id, s.object_id, a));
  db.InsertGrasps(&grasps);

  std::ostringstream json_out;
  db.Export(ExportFormat::kJson, json_out);
  const auto j = nlohmann::json::parse(json_out.str());
  EXPECT_EQ(j.at("schema_version"), GraspDb::SchemaVersion());
  EXPECT_EQ(j.at("objects").at(0).at("name"), "va,se \"quoted\"\nline");
  EXPECT_EQ(j.at("runs").at(0).at("params").at("mu"), 0.5);
  ASSERT_EQ(j.at("grasps").size(), grasps.size());
  for (size_t i = 0; i < grasps.size(); ++i) {
    const auto& g = j["grasps"][i];
    EXPECT_EQ(g.at("attempt").get<int64_t>(), grasps[i].attempt);
    EXPECT_EQ(g.at("coa").at("qx").get<double>(), grasps[i].X_OC.qx);
    EXPECT_EQ(g.at("epsilon").get<double>(), grasps[i].epsilon);
    EXPECT_EQ(g.at("cluster_extents").at(11).get<double>(), grasps[i].cluster_extents[11]);
    EXPECT_EQ(g.at("contacts").size(), grasps[i].contacts.size());
    EXPECT_EQ(g.at("contacts").at(3).at("n").at(2).get<double>(), AsStored(grasps[i]).contacts[3].n_O.z());
    EXPECT_EQ(g.at("joints").at("r_arm_joint_4").get<double>(), grasps[i].joints.at("r_arm_joint_4"));
  }

  std::ostringstream csv_out;
  db.Export(ExportFormat::kCsv, csv_out);
  const auto rows = ParseCsv(csv_out.str());
  ASSERT_EQ(rows.size(), grasps.size() + 1);
  const auto& header = rows[0];
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };
  for (size_t i = 0; i < grasps.size(); ++i) {
    const auto& row = rows[i + 1];
    ASSERT_EQ(row.size(), header.size());
    EXPECT_EQ(row[col("object")], "va,se \"quoted\"\nline");
    EXPECT_EQ(std::stod(row[col("left_qz")]), grasps[i].X_OL.qz);
    EXPECT_EQ(std::stod(row[col("cluster_hi_yaw")]), grasps[i].cluster_extents[11]);
    EXPECT_EQ(std::stod(row[col("manip_right")]), grasps[i].manip_right);
    EXPECT_EQ(std::stoll(row[col("contacts")]), 12);
    const auto joints = nlohmann::json::parse(row[col("joints")]);
    EXPECT_EQ(joints.at("l_finger_2").get<double>(), grasps[i].joints.at("l_finger_2"));
  }
  EXPECT_EQ(ErrorOf([] { ExportFormatFromName("xml"); }), "export format 'xml': unknown; expected json or csv");
}

TEST(GraspDb, InfoCountsAndDistribution) {
  ScratchDir dir("info");
  GraspDb db = GraspDb::Open(dir.File("i.db"), OpenMode::kCreate);
  auto s = Seed(db);
  Rng rng(12);
  std::vector<GraspRecord> grasps;
  for (int a = 0; a < 11; ++a) {
    grasps.push_back(RandomGrasp(rng, s.run_id, s.object_id, a));
    grasps.back().epsilon = 0.01 * a;
  }
  db.InsertGrasps(grasps);
  const DbInfo info = db.Info();
  EXPECT_EQ(info.robots, 1);
  EXPECT_EQ(info.objects, 1);
  EXPECT_EQ(info.runs, 1);
  EXPECT_EQ(info.grasps, 11);
  EXPECT_EQ(info.contacts, 11 * 12);
  ASSERT_EQ(info.object_list.size(), 1u);
  EXPECT_EQ(info.object_list[0].epsilon.min, 0.0);
  EXPECT_EQ(info.object_list[0].epsilon.p10, 0.01);
  EXPECT_EQ(info.object_list[0].epsilon.median, 0.05);
  EXPECT_EQ(info.object_list[0].epsilon.max, 0.1);
  EXPECT_EQ(info.schema_version, GraspDb::SchemaVersion());
  EXPECT_NE(FormatInfo(info).find("11 grasps"), std::string::npos);
  EXPECT_NE(FormatInfo(info).find("objects by status: 1 pending\n"), std::string::npos) << FormatInfo(info);
  db.SetObjectStatus(s.object_id, ObjectStatus::kExhausted, "no attempt got past the hand closing");
  const std::string text = FormatInfo(db.Info());
  EXPECT_NE(text.find("objects by status: 1 exhausted\n"), std::string::npos) << text;
  EXPECT_NE(text.find("[exhausted] 11 grasps"), std::string::npos) << text;
  EXPECT_NE(text.find("; reason: no attempt got past the hand closing"), std::string::npos) << text;
}

TEST(GraspDb, TransactionRollsBackOnThrow) {
  ScratchDir dir("tx");
  GraspDb db = GraspDb::Open(dir.File("t.db"), OpenMode::kCreate);
  auto s = Seed(db);
  Rng rng(13);
  EXPECT_THROW(db.Transaction([&] {
                 db.InsertGrasps({RandomGrasp(rng, s.run_id, s.object_id, 0)});
                 Fail("stop");
               }),
               Error);
  EXPECT_EQ(db.CountGrasps(), 0);
  db.Transaction([&] {
    db.InsertGrasps({RandomGrasp(rng, s.run_id, s.object_id, 0)});
    db.SetObjectStatus(s.object_id, ObjectStatus::kDone);
  });
  EXPECT_EQ(db.CountGrasps(), 1);
  EXPECT_EQ(db.ReadObject(s.object_id)->status, ObjectStatus::kDone);
}

}  // namespace
}  // namespace bigrasp::db
