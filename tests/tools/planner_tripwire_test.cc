// The planner revision tripwire (issue 26). kPlannerRevision (src/pipeline/run_spec.h) must change
// whenever the same inputs give different grasps, so that a database planned before never resumes
// or merges with grasps of a different algorithm. A constant people must remember to bump goes
// stale; this test plans three fixed small cases through the CLI and compares `db digest` with the
// values pinned below, next to the revision they were pinned at. A change of results fails it with
// the message to bump the revision and re-pin; a bumped revision fails it until the values are
// re-pinned. The pinned digest covers the results only: every grasp's content (db::GraspContent:
// poses, joints, qualities, cluster, candidates, contacts) in attempt order and the object's status
// and integer counters, not the run parameters, so a new canonical key (which changes the run's
// identity but no grasp) does not trip it, and a changed grasp always does.
//
// The cases: the bundled ARMAR-III on the bundled vase with the paper's medial candidates only
// (--no-palm); ARMAR-III on the bundled box with palm candidates (the default); the generated
// underactuated hand (tests/data/test_robots.h: one actuated joint, eight <mimic> phalanges) on the
// vase. Fixed seeds, a few grasps, small in-process reach maps, one planner thread and two (the
// same seed gives the same database whatever the thread count).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/hash.h"
#include "data/test_robots.h"
#include "db/digest.h"
#include "db/grasp_db.h"
#include "pipeline/run_spec.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

// ---- pinned: re-pin with the values the failure message prints, after bumping kPlannerRevision --
constexpr int kPinnedRevision = 3;
constexpr const char* kPinnedMedial = "4 c6911fdd784aa348c6949f8c85df631bc5dd85e95c485335fe713e70b89f8ee0";
constexpr const char* kPinnedPalm = "4 c1c9590ef497eb902cc62a30dc57aa3ff3da4d939035ac89149214bf037dc311";
constexpr const char* kPinnedCoupled = "4 11c4c797ac857c68e534a58130a6cfe9c5091fb6a9cdb0b893b33ffe76e0ffaf";
// -----------------------------------------------------------------------------------------------------

bool Ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// The results of a plan: SHA-256 over each object's name, status and integer counters and its grasps'
// content in attempt order.
std::string ResultsDigest(const std::string& db_path) {
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  std::string bytes;
  std::vector<db::RunObjectStats> stats;
  for (const db::RunRecord& r : gdb.ListRuns()) {
    const std::vector<db::RunObjectStats> s = gdb.ReadRunStats(r.id);
    stats.insert(stats.end(), s.begin(), s.end());
  }
  int64_t grasps = 0;
  for (const db::ObjectRecord& o : gdb.ListObjects()) {
    bytes += o.name + ";" + db::ObjectStatusName(o.status) + ";";
    for (const db::RunObjectStats& st : stats) {
      if (st.object_id != o.id) continue;
      for (int64_t v : {st.attempts, st.valid_grasps, st.bimanual_candidates, st.bimanual_hypotheses,
                        st.cluster_count, st.wrench_count, st.collision_count})
        bytes += std::to_string(v) + ";";
    }
    std::vector<db::GraspRecord> rows = gdb.ReadGrasps(o.id);
    std::sort(rows.begin(), rows.end(), [](const db::GraspRecord& a, const db::GraspRecord& b) { return a.attempt < b.attempt; });
    for (const db::GraspRecord& g : rows) bytes += db::GraspContent(g);
    grasps += static_cast<int64_t>(rows.size());
  }
  return std::to_string(grasps) + " " + Sha256Hex(bytes);
}

// The results digest of a fresh plan (and `db digest` must work on it).
std::string PlanDigest(const std::string& name, const std::vector<std::string>& plan_args, int threads) {
  const std::string dir = ::testing::TempDir() + "/tripwire_" + name + "_" + std::to_string(threads);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db = dir + "/plan.db";
  std::vector<std::string> args{"plan", "--db", db, "--threads", std::to_string(threads), "--quiet",
                                "--map-samples", "1000000"};
  args.insert(args.end(), plan_args.begin(), plan_args.end());
  const int plan = test::RunBigrasp(args, dir + "/plan.out", dir + "/plan.err");
  if (!Ok(plan)) return "plan failed: " + test::Slurp(dir + "/plan.out") + test::Slurp(dir + "/plan.err");
  const int digest = test::RunBigrasp({"db", "digest", db}, dir + "/digest.out", dir + "/digest.err");
  if (!Ok(digest)) return "digest failed: " + test::Slurp(dir + "/digest.err");
  return ResultsDigest(db);
}

void ExpectPinned(const char* what, const std::vector<std::string>& plan_args, const char* pinned) {
  ASSERT_EQ(pipeline::kPlannerRevision, kPinnedRevision)
      << "kPlannerRevision is " << pipeline::kPlannerRevision << " but the tripwire digests were pinned at revision "
      << kPinnedRevision << ": re-pin them (run this test, copy the printed digests) and set kPinnedRevision";
  const std::string one = PlanDigest(what, plan_args, 1);
  const std::string two = PlanDigest(what, plan_args, 2);
  EXPECT_EQ(one, two) << what << ": one and two planner threads gave different databases";
  EXPECT_EQ(one, pinned) << what << ": the planner's results changed (results digest '" << one << "', pinned '" << pinned
                         << "'). If the change is intended, bump kPlannerRevision (src/pipeline/run_spec.h, with a "
                            "line in its history) and re-pin every digest of this test; if not, it is a regression.";
}

const std::string kArmar3 = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kVase = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/vase.obj";
const std::string kBox = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";

TEST(PlannerTripwire, MedialCandidatesOnTheBundledVase) {
  ExpectPinned("medial", {"--robot", kArmar3, "--object", kVase, "--grasps", "4", "--seed", "11", "--no-palm"},
               kPinnedMedial);
}

TEST(PlannerTripwire, PalmCandidatesOnTheBundledBox) {
  ExpectPinned("palm", {"--robot", kArmar3, "--object", kBox, "--grasps", "4", "--seed", "12"}, kPinnedPalm);
}

TEST(PlannerTripwire, CoupledUnderactuatedHandOnTheVase) {
  const std::string robot =
      testing::WriteTestRobot(::testing::TempDir() + "/tripwire_robot", testing::TestHand::kUnderactuated3);
  ExpectPinned("coupled", {"--robot", robot, "--object", kVase, "--grasps", "4", "--seed", "13"}, kPinnedCoupled);
}

}  // namespace
}  // namespace bigrasp
