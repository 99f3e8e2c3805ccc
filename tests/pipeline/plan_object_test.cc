// PlanObject / PlanLibrary in-process on the bundled robot: an object's rows do not depend on the
// library around it or the thread count; a stopped plan resumes to the same rows; an option change
// starts a new run instead of resuming; the record converters round-trip.
#include "pipeline/plan_object.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <utility>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>
#include <string>

#include "db/digest.h"
#include "db/grasp_db.h"
#include "pipeline/convert.h"

namespace bigrasp::pipeline {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kBox = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";
const std::string kBowl = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/bowl.obj";

RunSpec SmallSpec(int threads) {
  RunSpec s;
  s.robot = kRobot;
  s.seed = 11;
  s.grasps = 3;
  s.threads = threads;
  s.use_reach_map = false;  // no map build in a unit test
  s.object.medial.num_samples = 6000;
  s.checkpoint_interval_s = 0;  // a checkpoint after every attempt
  return s;
}

std::string FreshDb(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("bigrasp_plan_object_test_" + std::to_string(::getpid()) + "_" + name + ".db");
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(p.string() + ext);
  return p.string();
}

db::ObjectDigest DigestOf(const std::string& db_path, const std::string& object) {
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  for (const auto& d : db::ContentDigest(gdb)) {
    if (d.name == object) return d;
  }
  ADD_FAILURE() << "no object " << object << " in " << db_path;
  return {};
}

// One setup for the whole suite (loading the robot is the slow part).
const PlanSetup& SharedSetup(int threads) {
  static const PlanSetup one = MakePlanSetup(SmallSpec(1));
  static const PlanSetup two = MakePlanSetup(SmallSpec(2));
  return threads == 1 ? one : two;
}

TEST(PlanObject, RowsDoNotDependOnTheLibraryOrThreads) {
  const std::string alone = FreshDb("alone"), lib = FreshDb("lib");
  {
    DbSink sink(alone);
    const ObjectResult r = PlanObject(SharedSetup(2), {kBox, "box", 1.0}, sink);
    sink.Close();
    ASSERT_EQ(r.outcome, ObjectOutcome::kDone) << r.reason;
    EXPECT_EQ(r.grasps, 3);
  }
  {
    DbSink sink(lib);
    const LibrarySummary s = PlanLibrary(SharedSetup(1), {{kBowl, "bowl", 1.0}, {kBox, "box", 1.0}}, sink);
    sink.Close();
    EXPECT_EQ(s.done, 2);
  }
  const db::ObjectDigest a = DigestOf(alone, "box"), b = DigestOf(lib, "box");
  EXPECT_EQ(a.grasps, 3);
  EXPECT_TRUE(a == b) << a.sha256 << " vs " << b.sha256;
}

TEST(PlanObject, AStoppedPlanResumesToTheSameRows) {
  const std::string whole = FreshDb("whole"), stopped = FreshDb("stopped");
  {
    DbSink sink(whole);
    PlanObject(SharedSetup(2), {kBox, "box", 1.0}, sink);
  }
  std::atomic<bool> stop{false};
  PlanHooks hooks;
  hooks.on_grasp = [&](int queued) {
    if (queued == 1) stop = true;
  };
  {
    DbSink sink(stopped);
    const ObjectResult r = PlanObject(SharedSetup(2), {kBox, "box", 1.0}, sink, {}, &stop, hooks);
    EXPECT_EQ(r.outcome, ObjectOutcome::kInterrupted);
    EXPECT_GE(r.grasps, 1);
    EXPECT_LT(r.grasps, 3);
  }
  EXPECT_EQ(DigestOf(stopped, "box").status, "interrupted");
  {
    DbSink sink(stopped);
    const ObjectResult r = PlanObject(SharedSetup(1), {kBox, "box", 1.0}, sink);
    EXPECT_EQ(r.outcome, ObjectOutcome::kDone);
    EXPECT_EQ(r.grasps, 3);
  }
  const db::ObjectDigest a = DigestOf(whole, "box"), b = DigestOf(stopped, "box");
  EXPECT_TRUE(a == b) << "grasps and integer counters of a resumed plan equal an uninterrupted one";
  const db::GraspDb gdb = db::GraspDb::Open(stopped, db::OpenMode::kReadOnly);
  EXPECT_EQ(gdb.ListRuns().size(), 1u);
}

// Resuming after an algorithm change (here: the closing's contact depth) must not mix old and new
// grasps in one run.
TEST(PlanObject, AnOptionChangeStartsANewRun) {
  const std::string path = FreshDb("option");
  {
    DbSink sink(path);
    PlanObject(SharedSetup(2), {kBox, "box", 1.0}, sink);
  }
  RunSpec changed = SmallSpec(2);
  changed.planner.closing.contact_depth = 0.0005;
  const PlanSetup other = MakePlanSetup(changed);
  EXPECT_NE(other.params_sha256, SharedSetup(2).params_sha256);
  {
    DbSink sink(path);
    const ObjectResult r = PlanObject(other, {kBox, "box", 1.0}, sink);
    EXPECT_EQ(r.outcome, ObjectOutcome::kDone);
    EXPECT_EQ(r.session.attempts > 0, true) << "planned from attempt 0 in a new run, not resumed";
  }
  {
    DbSink sink(path);
    const ObjectResult r = PlanObject(SharedSetup(2), {kBox, "box", 1.0}, sink);  // the first run again
    EXPECT_FALSE(r.planned) << "nothing left to plan in the first run";
  }
  const db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  const auto runs = gdb.ListRuns();
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& run : runs) {
    db::GraspFilter f;
    f.run_id = run.id;
    EXPECT_EQ(gdb.CountGrasps(f), 3) << "run " << run.id;
  }
}

TEST(PlanObject, RecordConvertersRoundTrip) {
  const std::string path = FreshDb("convert");
  {
    DbSink sink(path);
    PlanObject(SharedSetup(2), {kBox, "box", 1.0}, sink);
  }
  const db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  const auto obj = gdb.FindObject("box");
  ASSERT_TRUE(obj.has_value());
  const RobotProfile& profile = *SharedSetup(2).profile;
  const Chain arms = profile.ArmsChain();
  const auto grasps = gdb.ReadGrasps(obj->id);
  ASSERT_EQ(grasps.size(), 3u);
  for (const auto& r : grasps) {
    const BimanualGrasp g = FromRecord(r, profile, arms);
    db::GraspRecord back = ToRecord(g, profile, arms, r.run_id, r.object_id);
    back.id = r.id;
    // Poses pass through a rotation matrix (Pose): equal to rounding; everything else exactly.
    for (auto [a, b] : {std::pair{&back.X_OL, &r.X_OL}, {&back.X_OR, &r.X_OR}, {&back.X_OC, &r.X_OC}}) {
      const double d[7] = {a->x - b->x, a->y - b->y, a->z - b->z, a->qw - b->qw, a->qx - b->qx, a->qy - b->qy, a->qz - b->qz};
      for (double v : d) EXPECT_LE(std::abs(v), 1e-15) << "attempt " << r.attempt;
      *a = *b;
    }
    EXPECT_TRUE(back == r) << "attempt " << r.attempt;
    EXPECT_EQ(g.contacts.size(), r.contacts.size());
  }
}

}  // namespace
}  // namespace bigrasp::pipeline

namespace bigrasp::pipeline {
namespace {

// Issue 26: an object whose name belongs to another mesh with grasps is refused at Begin; the
// failure must not be recorded on that other object's row (DbSink::Failed found rows by name and
// marked the healthy 'box' failed).
TEST(PlanLibraryFailed, AnObjectRefusedForItsNameNeverTouchesTheOtherMeshsRow) {
  const std::string db_path = FreshDb("name_taken");
  DbSink sink(db_path);
  const std::vector<LibraryEntry> first{{kBox, "thing", 1.0}};
  const LibrarySummary a = PlanLibrary(SharedSetup(1), first, sink, {}, nullptr);
  ASSERT_EQ(a.done, 1);
  // The same name for another mesh: refused, counted failed; 'thing' (the box) stays done.
  std::vector<std::string> lines;
  PlanLog log;
  log.info = [&](const std::string& l) { lines.push_back(l); };
  // The refusal does not stop the writer: the next object of the library is planned.
  const std::vector<LibraryEntry> second{{kBowl, "thing", 1.0}, {kBowl, "bowl", 1.0}};
  const LibrarySummary b = PlanLibrary(SharedSetup(1), second, sink, log, nullptr);
  sink.Close();
  EXPECT_EQ(b.failed, 1);
  EXPECT_EQ(b.done, 1);
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  const std::optional<db::ObjectRecord> thing = gdb.FindObject("thing");
  ASSERT_TRUE(thing.has_value());
  EXPECT_EQ(thing->status, db::ObjectStatus::kDone) << thing->error;
  EXPECT_EQ(thing->error, "");
  EXPECT_EQ(fs::path(thing->mesh_path).filename(), "box.obj");
  bool said = false;
  for (const std::string& l : lines) said = said || l.find("whose row is left as it is") != std::string::npos;
  EXPECT_TRUE(said);
  // A broken object of its own name is recorded failed, with its error.
  const std::string broken = (fs::path(db_path).parent_path() / ("broken_" + std::to_string(::getpid()) + ".obj")).string();
  std::ofstream(broken) << "v 0 0 0\n";
  DbSink sink2(db_path);
  const LibrarySummary c = PlanLibrary(SharedSetup(1), {{broken, "broken", 1.0}}, sink2, {}, nullptr);
  sink2.Close();
  EXPECT_EQ(c.failed, 1);
  const db::GraspDb gdb2 = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  const std::optional<db::ObjectRecord> b2 = gdb2.FindObject("broken");
  ASSERT_TRUE(b2.has_value());
  EXPECT_EQ(b2->status, db::ObjectStatus::kFailed);
  EXPECT_FALSE(b2->error.empty());
  fs::remove(broken);
}

}  // namespace
}  // namespace bigrasp::pipeline

namespace bigrasp::pipeline {
namespace {

// "Already complete" is decided once, before any setup cost (issue 26): a rerun of a finished
// library computes no medial axis for its complete objects (the single process used to prepare
// the object and only then find nothing to plan; MPI rank 0 decided by name alone).
TEST(PlanLibraryComplete, ACompleteObjectIsDecidedBeforeItsSetup) {
  const std::string db_path = FreshDb("complete");
  {
    DbSink sink(db_path);
    ASSERT_EQ(PlanLibrary(SharedSetup(1), {{kBox, "box", 1.0}}, sink, {}, nullptr).done, 1);
    sink.Close();
  }
  std::vector<std::string> lines;
  PlanLog log;
  log.info = [&](const std::string& l) { lines.push_back(l); };
  DbSink sink(db_path);
  const LibrarySummary again = PlanLibrary(SharedSetup(1), {{kBox, "box", 1.0}}, sink, log, nullptr);
  sink.Close();
  EXPECT_EQ(again.done, 1);
  ASSERT_EQ(again.results.size(), 1u);
  EXPECT_EQ(again.results[0].grasps, 3);
  bool prepared = false, complete = false;
  for (const std::string& l : lines) {
    prepared = prepared || l.find("medial spheres") != std::string::npos;
    complete = complete || l.find("complete (3 grasps stored for this run)") != std::string::npos;
  }
  EXPECT_FALSE(prepared) << "the complete object was set up again";
  EXPECT_TRUE(complete);
  // The same name with another scale is another object: not complete (Begin then refuses it: its
  // grasps belong to the stored mesh and scale).
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  CompleteQuery q{SharedSetup(1).robot, SharedSetup(1).params_json, SharedSetup(1).spec.seed, "box", "", 1.0, 3};
  q.mesh_sha256 = gdb.FindObject("box")->mesh_sha256;
  EXPECT_EQ(ObjectComplete(gdb, q), std::optional<int64_t>(3));
  q.scale = 2.0;
  EXPECT_FALSE(ObjectComplete(gdb, q).has_value());
  q.scale = 1.0;
  q.grasps = 4;
  EXPECT_FALSE(ObjectComplete(gdb, q).has_value());
}

}  // namespace
}  // namespace bigrasp::pipeline
