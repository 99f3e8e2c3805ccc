#include "db/merge.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "db/digest.h"
#include "db/shard_test_util.h"

namespace bigrasp::db {
namespace {

using testing::ErrorOf;

using testing::DigestOf;
using testing::MakeShard;
using testing::ScratchDir;
using testing::ShardSpec;

// Everything a refused merge must leave as it was (content and the run rows' provenance).
std::string Snapshot(const std::string& path) {
  const GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  std::string s = FormatDigest(ContentDigest(db, true));
  for (const RunRecord& r : db.ListRuns())
    s += r.started_at + " " + r.finished_at.value_or("-") + " " + r.stats_json.value_or("-") + "\n";
  for (const ObjectRecord& o : db.ListObjects()) s += o.name + " " + o.mesh_path + "\n";
  return s;
}

bool NoFileWithPrefix(const std::string& path) {
  for (const char* suffix : {"", ".tmp-merge", ".tmp-merge-wal", ".tmp-merge-shm", "-wal", "-shm"})
    if (std::filesystem::exists(path + suffix)) return false;
  return true;
}

TEST(Merge, DisjointShardsEqualOneDatabaseOfTheWholeLibrary) {
  ScratchDir dir("merge_disjoint");
  const std::string s1 = dir.File("s1.db"), s2 = dir.File("s2.db"), whole = dir.File("whole.db"),
                    out = dir.File("out.db");
  // Shard 1 lists bowl (planned by shard 2) as pending; shard 2 ran on another host later.
  MakeShard(s1, {"cup", "vase"}, {}, {"bowl"});
  ShardSpec later;
  later.host = "node2";
  later.started_at = "2024-05-01T09:00:00Z";
  MakeShard(s2, {"bowl"}, later);
  ShardSpec single;
  single.reverse = true;
  single.extra_runs_before = 2;
  MakeShard(whole, {"bowl", "cup", "vase"}, single);

  const MergeStats st = MergeDatabases(out, {s1, s2});
  EXPECT_EQ(st.inputs, 2);
  EXPECT_EQ(st.objects, 3);
  EXPECT_EQ(st.grasps, 15);
  EXPECT_EQ(st.grasps_added, 15);
  ASSERT_EQ(st.runs.size(), 1u);
  EXPECT_EQ(st.runs[0].robot, "pr2");
  EXPECT_EQ(st.runs[0].seed, 42u);
  EXPECT_EQ(FormatMergeSummary(st, out), "merged 15 grasps of 3 objects from 2 databases into " + out +
                                             " (robot pr2, run params sha256 " + st.runs[0].params_sha256.substr(0, 12) +
                                             ")");
  EXPECT_EQ(DigestOf(out), DigestOf(whole));
  EXPECT_TRUE(NoFileWithPrefix(out + ".tmp-merge"));

  const GraspDb db = GraspDb::Open(out, OpenMode::kReadOnly);
  EXPECT_TRUE(db.Verify().empty());
  EXPECT_EQ(db.FindObject("bowl")->status, ObjectStatus::kDone);  // done in s2, pending in s1
  const auto runs = db.ListRuns();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].started_at, "2024-05-01T09:00:00Z");  // the earliest
  EXPECT_EQ(runs[0].host, "node1");                       // the first input's provenance
  ASSERT_TRUE(runs[0].stats_json.has_value());
  const nlohmann::json stats = nlohmann::json::parse(*runs[0].stats_json);
  EXPECT_EQ(stats["grasps"], 15);
  EXPECT_EQ(stats["merged_from"], nlohmann::json::array({s1, s2}));
  EXPECT_EQ(db.ReadRunStats(runs[0].id).size(), 3u);
}

TEST(Merge, IsIdempotentAndIncremental) {
  ScratchDir dir("merge_idempotent");
  const std::string s1 = dir.File("s1.db"), s2 = dir.File("s2.db"), out = dir.File("out.db"),
                    step = dir.File("step.db");
  MakeShard(s1, {"cup", "vase"});
  MakeShard(s2, {"bowl"});
  MergeDatabases(out, {s1, s2});
  const std::string once = Snapshot(out);
  const MergeStats again = MergeDatabases(out, {s1, s2, s1});  // OUT exists: one more input
  EXPECT_EQ(again.grasps_added, 0);
  EXPECT_EQ(again.pairs_skipped, 5);  // s1: cup, vase; s2: bowl; s1 again
  EXPECT_EQ(again.grasps, 15);
  EXPECT_EQ(Snapshot(out), once);
  EXPECT_NE(FormatMergeSummary(again, out).find("merged 15 grasps (0 new) of 3 objects from 3 databases"),
            std::string::npos);
  // OUT as one of its own inputs changes nothing either.
  MergeDatabases(out, {out});
  EXPECT_EQ(Snapshot(out), once);

  // One shard at a time into the same OUT gives the same content as both at once.
  MergeDatabases(step, {s2});
  MergeDatabases(step, {s1});
  EXPECT_EQ(DigestOf(step), DigestOf(out));
  const GraspDb db = GraspDb::Open(step, OpenMode::kReadOnly);
  const nlohmann::json stats = nlohmann::json::parse(*db.ListRuns().at(0).stats_json);
  EXPECT_EQ(stats["merged_from"], nlohmann::json::array({s2, s1}));
  EXPECT_EQ(stats["grasps"], 15);
}

TEST(Merge, RefusesADifferentRobot) {
  ScratchDir dir("merge_robot");
  const std::string a = dir.File("a.db"), b = dir.File("b.db"), out = dir.File("out.db");
  MakeShard(a, {"cup"});
  ShardSpec other;
  other.profile_sha256 = std::string(64, 'f');
  MakeShard(b, {"vase"}, other);
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, b}); }),
            "db merge: robots differ: robot.profile_sha256 is '" + std::string(64, 'a') + "' in '" + a + "' but '" +
                std::string(64, 'f') + "' in '" + b + "'");
  EXPECT_TRUE(NoFileWithPrefix(out));
}

TEST(Merge, RefusesDifferentParametersNamingTheKeyPath) {
  ScratchDir dir("merge_params");
  const std::string a = dir.File("a.db"), b = dir.File("b.db"), c = dir.File("c.db"), d = dir.File("d.db"),
                    out = dir.File("out.db");
  MakeShard(a, {"cup"});
  ShardSpec mu;
  mu.params_json = R"({"arms_map":"arms.map sha256:0123","ik":{"tol_position":0.001},"mu":0.3})";
  MakeShard(b, {"vase"}, mu);
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, b}); }),
            "db merge: run parameters differ: params.mu is 0.5 in '" + a + "' but 0.3 in '" + b + "'");
  ShardSpec nested;
  nested.params_json = R"({"arms_map":"arms.map sha256:0123","ik":{"tol_position":0.002},"mu":0.5})";
  MakeShard(c, {"vase"}, nested);
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, c}); }),
            "db merge: run parameters differ: params.ik.tol_position is 0.001 in '" + a + "' but 0.002 in '" + c + "'");
  // The arms map (path and hash) is a parameter like any other; a missing key says so.
  ShardSpec map;
  map.params_json = R"({"arms_map":"arms.map sha256:4567","ik":{"tol_position":0.001},"mu":0.5,"x":1})";
  MakeShard(d, {"vase"}, map);
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, d}); }),
            "db merge: run parameters differ: params.arms_map is \"arms.map sha256:0123\" in '" + a +
                "' but \"arms.map sha256:4567\" in '" + d + "'");
  EXPECT_TRUE(NoFileWithPrefix(out));
}

TEST(Merge, RefusesADifferentSeed) {
  ScratchDir dir("merge_seed");
  const std::string a = dir.File("a.db"), b = dir.File("b.db"), out = dir.File("out.db");
  MakeShard(a, {"cup"});
  ShardSpec other;
  other.seed = 43;
  MakeShard(b, {"vase"}, other);
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, b}); }),
            "db merge: run seeds differ: seed is 42 in '" + a + "' but 43 in '" + b + "'");
}

TEST(Merge, RefusesTheSameObjectWithAnotherMesh) {
  ScratchDir dir("merge_mesh");
  const std::string a = dir.File("a.db"), b = dir.File("b.db"), out = dir.File("out.db");
  MakeShard(a, {"cup"});
  MakeShard(b, {"vase"});
  {
    GraspDb db = GraspDb::Open(b, OpenMode::kReadWrite);
    ObjectRecord cup = testing::ShardObject("cup", ObjectStatus::kPending);
    cup.mesh_sha256 = std::string(64, 'e');
    db.UpsertObject(cup);
  }
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, b}); }),
            "db merge: object 'cup': mesh_sha256 is '" + std::string(63, 'c') + "c' in '" + a + "' but '" +
                std::string(64, 'e') + "' in '" + b + "'");
}

TEST(Merge, RefusesConflictingGraspsAndLeavesAnExistingOutUntouched) {
  ScratchDir dir("merge_conflict");
  const std::string a = dir.File("a.db"), b = dir.File("b.db"), out = dir.File("out.db"), other = dir.File("o.db");
  MakeShard(a, {"cup", "vase"});
  MakeShard(b, {"vase"});
  {
    GraspDb db = GraspDb::Open(b, OpenMode::kReadWrite);
    const ObjectRecord vase = *db.FindObject("vase");
    db.InsertGrasps(std::vector<GraspRecord>{testing::ShardGrasp("vase", 7, db.ListRuns().at(0).id, vase.id)});
  }
  MakeShard(other, {"bowl"});
  MergeDatabases(out, {a});
  const std::string before = Snapshot(out);
  // bowl (new) comes first, then vase conflicts: nothing of it may stay in OUT.
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {other, b}); }),
            "db merge: object 'vase': different grasps for the same run (seed 42) in '" + out + "' (5 grasps) and '" +
                b + "' (6 grasps)");
  EXPECT_EQ(Snapshot(out), before);
  EXPECT_FALSE(GraspDb::Open(out, OpenMode::kReadOnly).FindObject("bowl").has_value());
  // Between two inputs into a new OUT: names both inputs, no OUT left behind.
  const std::string fresh = dir.File("fresh.db");
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(fresh, {a, b}); }),
            "db merge: object 'vase': different grasps for the same run (seed 42) in '" + a + "' (5 grasps) and '" +
                b + "' (6 grasps)");
  EXPECT_TRUE(NoFileWithPrefix(fresh));
  // A refused run check leaves the existing OUT as it was too.
  ShardSpec seed;
  seed.seed = 7;
  const std::string s7 = dir.File("s7.db");
  MakeShard(s7, {"bowl"}, seed);
  EXPECT_NE(ErrorOf([&] { MergeDatabases(out, {s7}); }), "");
  EXPECT_EQ(Snapshot(out), before);
}

TEST(Merge, NamesAMissingOrForeignInput) {
  ScratchDir dir("merge_missing");
  const std::string a = dir.File("a.db"), out = dir.File("out.db"), missing = dir.File("nope.db"),
                    text = dir.File("text.db");
  MakeShard(a, {"cup"});
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, missing}); }),
            "db merge: open grasp db '" + missing + "': no such file");
  { std::ofstream(text) << "not a database at all, just some text that is long enough to be a header....\n"; }
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {a, text}); }),
            "db merge: open grasp db '" + text + "': file is not a database");
  EXPECT_TRUE(NoFileWithPrefix(out));
  EXPECT_EQ(ErrorOf([&] { MergeDatabases(out, {}); }), "db merge: no input databases");
}

TEST(Merge, KeepsSeveralRunsApartAndAcceptsASubsetOfThem) {
  ScratchDir dir("merge_runs");
  const std::string both = dir.File("both.db"), one = dir.File("one.db"), out = dir.File("out.db");
  ShardSpec s7;
  s7.seed = 7;
  MakeShard(both, {"cup"});
  MakeShard(both, {"cup"}, s7);  // a second run (seed 7) of the same object in the same file
  MakeShard(one, {"vase"});
  const MergeStats st = MergeDatabases(out, {one, both});
  ASSERT_EQ(st.runs.size(), 2u);
  EXPECT_EQ(st.grasps, 15);
  const GraspDb db = GraspDb::Open(out, OpenMode::kReadOnly);
  EXPECT_TRUE(db.Verify().empty());
  EXPECT_EQ(db.ReadGrasps(db.FindObject("cup")->id).size(), 10u);
}

}  // namespace
}  // namespace bigrasp::db
