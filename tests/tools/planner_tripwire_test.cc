// The planner revision tripwire (issue 26). kPlannerRevision (src/pipeline/run_spec.h) must change
// whenever the same inputs give different grasps, so that a database planned before never resumes
// or merges with grasps of a different algorithm. A constant people must remember to bump goes
// stale; this test plans three fixed small cases through the CLI and compares `db digest` with the
// values pinned below, next to the revision they were pinned at. A change of results fails it with
// the message to bump the revision and re-pin; a bumped revision fails it until the values are
// re-pinned (the digest covers the run parameters, which name the revision).
//
// The cases: the bundled ARMAR-III on the bundled vase with the paper's medial candidates only
// (--no-palm); ARMAR-III on the bundled box with palm candidates (the default); the generated
// underactuated hand (tests/data/test_robots.h: one actuated joint, eight <mimic> phalanges) on the
// vase. Fixed seeds, a few grasps, small in-process reach maps, one planner thread and two (the
// same seed gives the same database whatever the thread count).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "data/test_robots.h"
#include "pipeline/run_spec.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

// ---- pinned: re-pin with the values the failure message prints, after bumping kPlannerRevision --
constexpr int kPinnedRevision = 3;
constexpr const char* kPinnedMedial = "total 1 4 113994f054880486f1d69f5bff6a7b00139e7f0033f3160a1fc4e1bbd4799ee5";
constexpr const char* kPinnedPalm = "total 1 4 b5b740415bb201943e00a5716eca33755683684b9b2ad1f89c86b62defe4abb0";
constexpr const char* kPinnedCoupled = "total 1 4 6cbecb087dc863049ce7b992f24bd1943b745fb56afd4c77d2f2192253909d85";
// -----------------------------------------------------------------------------------------------------

bool Ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// `db digest`'s last line ("total <objects> <grasps> <sha256>") of a fresh plan.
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
  const std::string out = test::Slurp(dir + "/digest.out");
  const size_t at = out.rfind("total ");
  return at == std::string::npos ? "no total line: " + out : out.substr(at, out.find('\n', at) - at);
}

void ExpectPinned(const char* what, const std::vector<std::string>& plan_args, const char* pinned) {
  ASSERT_EQ(pipeline::kPlannerRevision, kPinnedRevision)
      << "kPlannerRevision is " << pipeline::kPlannerRevision << " but the tripwire digests were pinned at revision "
      << kPinnedRevision << ": re-pin them (run this test, copy the printed digests) and set kPinnedRevision";
  const std::string one = PlanDigest(what, plan_args, 1);
  const std::string two = PlanDigest(what, plan_args, 2);
  EXPECT_EQ(one, two) << what << ": one and two planner threads gave different databases";
  EXPECT_EQ(one, pinned) << what << ": the planner's results changed (db digest '" << one << "', pinned '" << pinned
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
