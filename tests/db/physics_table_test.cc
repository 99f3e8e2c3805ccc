// Schema 5: the physics table and the convex-pieces cache (db/grasp_db_physics.cc), the 4 -> 5
// migration, and the verdicts' share of the digest.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "db/digest.h"
#include "db/grasp_db.h"
#include "db/db_test_util.h"

namespace bigrasp::db {
namespace {

using testing::ErrorOf;
using testing::RawExec;
using testing::RawInt;
using testing::RandomGrasp;
using testing::Seed;

std::string Path(const std::string& name) { return testing::FreshPath("physics_table", name); }

constexpr int kCoaGroupSizeForTest = 32;  // db/grasp_db_internal.h, kCoaGroupSize

// The table definitions (sqlite_master.sql, sorted) of a file.
std::string Tables(const std::string& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "SELECT name, sql FROM sqlite_master WHERE sql IS NOT NULL ORDER BY name", -1, &s, nullptr);
  std::string out;
  while (sqlite3_step(s) == SQLITE_ROW)
    out += std::string(reinterpret_cast<const char*>(sqlite3_column_text(s, 0))) + ": " +
           reinterpret_cast<const char*>(sqlite3_column_text(s, 1)) + "\n";
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  return text.str();
}

// SQL that puts the version-`version` Center of Arms R*Tree and its triggers, as the stored schema of
// that version defines them, in place of the current one, filled as that version's writers could:
// version 5 one row per grasp (id = grasp id), version 6 one group per grasp (what its triggers add).
std::string OldCoaRtreeSql(int version) {
  const std::string v = std::to_string(version);
  const std::string old = Slurp(std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v" + v + ".sql");
  const size_t a = old.find("CREATE VIRTUAL TABLE grasps_coa_rtree");
  const size_t b = old.find("PRAGMA user_version = " + v + ";");
  EXPECT_TRUE(a != std::string::npos && b != std::string::npos);
  const std::string fill =
      version == 5 ? "INSERT INTO grasps_coa_rtree SELECT id, coa_x, coa_x, coa_y, coa_y, coa_z, coa_z FROM grasps;"
                   : "INSERT INTO grasps_coa_rtree (min_x, max_x, min_y, max_y, min_z, max_z, object_id, ids) "
                     "SELECT coa_x, coa_x, coa_y, coa_y, coa_z, coa_z, object_id, CAST(id AS TEXT) FROM grasps;";
  return "DROP TRIGGER grasps_coa_rtree_insert; DROP TRIGGER grasps_coa_rtree_update; DROP TABLE grasps_coa_rtree;" +
         old.substr(a, b - a) + fill;
}

PhysicsRecord Verdict(int64_t grasp_id, const std::string& protocol, bool holds) {
  PhysicsRecord p;
  p.grasp_id = grasp_id;
  p.protocol = protocol;
  p.holds = holds;
  p.holds_strict = false;
  p.slip_m = holds ? 0.004 : 0.1021;
  p.slip_rad = 0.03;
  p.worst_direction = "-z";
  p.sim_s = 3.25;
  p.reason = holds ? "" : "slips when pushed along -z";
  p.params_json = R"({"protocol": {"name": "dexgraspbench"}})";
  return p;
}

TEST(PhysicsTable, VerdictsRoundTripReplaceAndCountPerObject) {
  const std::string path = Path("roundtrip.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  const auto s = Seed(db);
  Rng rng(3);
  std::vector<GraspRecord> g;
  for (int a = 0; a < 4; ++a) g.push_back(RandomGrasp(rng, s.run_id, s.object_id, a));
  db.InsertGrasps(&g);
  db.UpsertPhysics({Verdict(g[0].id, "dexgraspbench", true), Verdict(g[1].id, "dexgraspbench", false),
                    Verdict(g[2].id, "dexgraspbench", true), Verdict(g[0].id, "hands-off-5cm", false)});
  const auto all = db.ReadPhysics(s.object_id);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0], Verdict(g[0].id, "dexgraspbench", true));
  EXPECT_EQ(all[1], Verdict(g[0].id, "hands-off-5cm", false));
  EXPECT_EQ(db.ReadPhysics(s.object_id, "hands-off-5cm").size(), 1u);
  auto shares = db.PhysicsShares("dexgraspbench");
  EXPECT_EQ(shares[s.object_id], std::make_pair(int64_t{3}, int64_t{2}));
  // Replace: the key (grasp, protocol) keeps one row.
  db.UpsertPhysics({Verdict(g[1].id, "dexgraspbench", true)});
  shares = db.PhysicsShares("dexgraspbench");
  EXPECT_EQ(shares[s.object_id], std::make_pair(int64_t{3}, int64_t{3}));
  // Bad rows are refused with the grasp named, and nothing is stored.
  PhysicsRecord bad = Verdict(g[3].id, "dexgraspbench", true);
  bad.slip_m = -1;
  EXPECT_NE(ErrorOf([&] { db.UpsertPhysics({bad}); }).find("grasp " + std::to_string(g[3].id)), std::string::npos);
  EXPECT_NE(ErrorOf([&] { db.UpsertPhysics({Verdict(999999, "dexgraspbench", true)}); }).find("no such grasp"),
            std::string::npos);
  bad = Verdict(g[3].id, "dexgraspbench", true);
  bad.worst_direction = "up";
  EXPECT_NE(ErrorOf([&] { db.UpsertPhysics({bad}); }).find("bad direction"), std::string::npos);
  EXPECT_EQ(db.ReadPhysics(s.object_id).size(), 4u);
}

TEST(PhysicsTable, VerdictsJoinTheDigestOnlyWhenPresent) {
  const std::string path = Path("digest.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  const auto s = Seed(db);
  Rng rng(5);
  std::vector<GraspRecord> g = {RandomGrasp(rng, s.run_id, s.object_id, 0), RandomGrasp(rng, s.run_id, s.object_id, 1)};
  db.InsertGrasps(&g);
  const std::string before = FormatDigest(ContentDigest(db));
  db.UpsertPhysics({Verdict(g[0].id, "dexgraspbench", true)});
  const std::string with = FormatDigest(ContentDigest(db));
  EXPECT_NE(before, with);
  PhysicsRecord other = Verdict(g[0].id, "dexgraspbench", true);
  other.slip_m = std::nextafter(other.slip_m, 1.0);  // one ulp
  db.UpsertPhysics({other});
  EXPECT_NE(FormatDigest(ContentDigest(db)), with);
}

TEST(PhysicsTable, Version4FileGainsThePhysicsTablesKeepingEveryRow) {
  // A version-4 file: made by this code, then the two schema-5 tables dropped and the version set
  // back; its table definitions must equal a file made from the version-4 schema itself.
  const std::string v4 = Path("v4.db"), ref = Path("v4_reference.db");
  std::string digest;
  {
    GraspDb db = GraspDb::Open(v4, OpenMode::kCreate);
    const auto s = Seed(db);
    Rng rng(9);
    std::vector<GraspRecord> g;
    for (int a = 0; a < 5; ++a) g.push_back(RandomGrasp(rng, s.run_id, s.object_id, a));
    db.InsertGrasps(&g);
    digest = FormatDigest(ContentDigest(db));
  }
  RawExec(v4, OldCoaRtreeSql(5) + "DROP TABLE physics; DROP TABLE convex_pieces; PRAGMA user_version = 4;");
  RawExec(ref, Slurp(std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v4.sql"));
  ASSERT_EQ(Tables(v4), Tables(ref));
  EXPECT_NE(ErrorOf([&] { GraspDb::Open(v4, OpenMode::kReadOnly); }).find("schema version 4 is older"),
            std::string::npos);
  GraspDb db = GraspDb::Open(v4, OpenMode::kReadWrite);
  EXPECT_EQ(db.schema_version_at_open(), 4);
  EXPECT_EQ(FormatDigest(ContentDigest(db)), digest);
  EXPECT_TRUE(db.Verify().empty());
  EXPECT_TRUE(db.ReadPhysics(std::nullopt).empty());
  const auto s = db.ListObjects().front();
  const auto g = db.ReadGrasps(s.id);
  db.UpsertPhysics({Verdict(g[0].id, "dexgraspbench", true)});
  EXPECT_EQ(db.ReadPhysics(s.id).size(), 1u);
  // The migrated file's tables are a new file's.
  const std::string fresh = Path("fresh.db");
  GraspDb::Open(fresh, OpenMode::kCreate);
  EXPECT_EQ(Tables(v4), Tables(fresh));
}

// A file of schema `version` (5 or 6): made by this code, its R*Tree put back to that version's
// (OldCoaRtreeSql); its definitions must equal the stored schema's. Migrated, the R*Tree groups the
// grasps of each object (with the object as its fourth dimension) and the box query still finds
// exactly the grasps in the box.
void CheckRtreeMigration(int version) {
  const std::string v = std::to_string(version);
  const std::string v5 = Path("v" + v + ".db"), ref = Path("v" + v + "_reference.db");
  std::string digest;
  std::vector<GraspRecord> g;
  int64_t other_id = 0;
  {
    GraspDb db = GraspDb::Open(v5, OpenMode::kCreate);
    const auto s = Seed(db);
    ObjectRecord other;
    other.name = "bicycle";
    other_id = db.UpsertObject(other);
    Rng rng(12);
    for (int a = 0; a < 200; ++a) g.push_back(RandomGrasp(rng, s.run_id, a % 5 == 0 ? other_id : s.object_id, a, 1));
    db.InsertGrasps(&g);
    digest = FormatDigest(ContentDigest(db));
  }
  RawExec(v5, OldCoaRtreeSql(version) + "PRAGMA user_version = " + v + ";");
  RawExec(ref, Slurp(std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v" + v + ".sql"));
  ASSERT_EQ(Tables(v5), Tables(ref));
  GraspDb db = GraspDb::Open(v5, OpenMode::kReadWrite);
  EXPECT_EQ(db.schema_version_at_open(), version);
  EXPECT_EQ(FormatDigest(ContentDigest(db)), digest);
  EXPECT_TRUE(db.Verify().empty()) << ::testing::PrintToString(db.Verify());
  // 160 + 40 grasps of two objects interleaved by id: groups end at every change of object.
  EXPECT_GE(RawInt(v5, "SELECT count(*) FROM grasps_coa_rtree"), 200 / kCoaGroupSizeForTest);
  EXPECT_LT(RawInt(v5, "SELECT count(*) FROM grasps_coa_rtree"), 200);
  Rng rng(13);
  for (int q = 0; q < 50; ++q) {
    Box3 box;
    for (int k = 0; k < 3; ++k) {
      const double a = rng.Uniform(-1.1, 1.1), b = rng.Uniform(-1.1, 1.1);
      box.min[k] = std::min(a, b);
      box.max[k] = std::max(a, b);
    }
    for (const int64_t object : {g[1].object_id, other_id}) {
      std::vector<int64_t> expected;
      for (const auto& r : g)
        if (r.object_id == object && box.Contains(Vec3(r.X_OC.x, r.X_OC.y, r.X_OC.z))) expected.push_back(r.id);
      std::sort(expected.begin(), expected.end());
      EXPECT_EQ(db.QueryCoaBox(object, box), expected) << "query " << q;
    }
  }
  const std::string fresh = Path("fresh" + v + ".db");
  GraspDb::Open(fresh, OpenMode::kCreate);
  EXPECT_EQ(Tables(v5), Tables(fresh));
}

TEST(SchemaMigration, Version5FileGetsTheGroupedRtreeKeepingEveryRow) { CheckRtreeMigration(5); }

TEST(SchemaMigration, Version6FileGetsTheObjectDimensionKeepingEveryRow) { CheckRtreeMigration(6); }

TEST(PhysicsTable, ConvexPiecesCacheByMeshScaleRepairAndMethod) {
  const std::string path = Path("pieces.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  EXPECT_FALSE(db.ReadConvexPieces("abc", 1.0, "r", "m").has_value());
  const std::string blob("\x01\x02\x00\x03", 4);
  db.StoreConvexPieces("abc", 1.0, "r", "m", blob, 0.5);
  EXPECT_EQ(db.ReadConvexPieces("abc", 1.0, "r", "m").value(), blob);
  EXPECT_FALSE(db.ReadConvexPieces("abc", 0.5, "r", "m").has_value());
  EXPECT_FALSE(db.ReadConvexPieces("abc", 1.0, "other", "m").has_value());
  EXPECT_FALSE(db.ReadConvexPieces("abc", 1.0, "r", "other").has_value());
}

}  // namespace
}  // namespace bigrasp::db

namespace bigrasp::db {
namespace {

TEST(PhysicsTable, AGraspsVerdictIsStoredWithItAllOrNothing) {
  const std::string path = Path("with_grasp.db");
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  const auto s = Seed(db);
  Rng rng(5);
  std::vector<GraspRecord> g = {RandomGrasp(rng, s.run_id, s.object_id, 0), RandomGrasp(rng, s.run_id, s.object_id, 1)};
  g[1].physics = Verdict(0, "dexgraspbench", true);  // grasp_id is set on insert
  db.InsertGrasps(&g);
  const auto v = db.ReadPhysics(s.object_id);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], Verdict(g[1].id, "dexgraspbench", true));
  EXPECT_FALSE(db.ReadGrasp(g[1].id)->physics.has_value());  // not part of the row
  // A bad verdict refuses the whole batch: neither grasp nor verdict is stored.
  std::vector<GraspRecord> bad = {RandomGrasp(rng, s.run_id, s.object_id, 2)};
  bad[0].physics = Verdict(0, "dexgraspbench", true);
  bad[0].physics->worst_direction = "up";
  EXPECT_NE(ErrorOf([&] { db.InsertGrasps(bad); }).find("bad direction"), std::string::npos);
  EXPECT_EQ(db.CountGrasps(), 2);
  EXPECT_EQ(db.ReadPhysics(s.object_id).size(), 1u);
}

}  // namespace
}  // namespace bigrasp::db
