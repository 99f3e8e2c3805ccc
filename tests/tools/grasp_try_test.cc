// `bigrasp grasp try` shows what `bigrasp plan` computes: for the candidate pair of a planned grasp
// it places the hands the same way (back-off ladder), closes them the same way and evaluates force
// closure about the same centre of mass, so it prints the stored contacts and epsilon.
#include <gtest/gtest.h>

#include "shared_data.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "db/grasp_db.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

using test::Slurp;

void ExpectTryMatchesPlan(const std::string& robot, const std::string& object, const std::string& tag) {
  namespace fs = std::filesystem;
  const std::string dir = ::testing::TempDir() + "/grasp_try_test_" + tag;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db_path = dir + "/plan.db";
  const int status = test::RunBigrasp({"plan", "--robot", robot, "--object", object, "--grasps", "3", "--db", db_path,
                                       "--no-reach", "--seed", "5", "--quiet"},
                                      dir + "/plan.out", dir + "/plan.err");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(dir + "/plan.err");
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  const auto objects = gdb.ListObjects();
  ASSERT_EQ(objects.size(), 1u);
  const std::vector<db::GraspRecord> grasps = gdb.ReadGrasps(objects[0].id);
  ASSERT_GE(grasps.size(), 1u) << Slurp(dir + "/plan.err");
  for (const db::GraspRecord& g : grasps) {
    SCOPED_TRACE("grasp " + std::to_string(g.id));
    ASSERT_TRUE(g.left_candidate && g.right_candidate);
    const std::string out = dir + "/try.out";
    const int s = test::RunBigrasp({"grasp", "try", "--robot", robot, "--object", object, "--candidate",
                                    std::to_string(*g.left_candidate), "--candidate2",
                                    std::to_string(*g.right_candidate)},
                                   out, dir + "/try.err");
    ASSERT_TRUE(WIFEXITED(s) && WEXITSTATUS(s) == 0) << Slurp(dir + "/try.err");
    const std::string text = Slurp(out);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex("force closure (yes|no), epsilon ([0-9.]+)"))) << text;
    EXPECT_EQ(m[1].str(), "yes") << text;
    EXPECT_NEAR(std::stod(m[2].str()), g.epsilon, 6e-6) << text;
    // Every stored contact is printed (same link, same point to the printed 0.1 mm).
    int printed = 0;
    const std::regex contact_re(R"(contact (\S+)\s+p_O \(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\))");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), contact_re); it != std::sregex_iterator(); ++it)
      ++printed;
    EXPECT_EQ(printed, static_cast<int>(g.contacts.size())) << text;
    for (const db::ContactRecord& c : g.contacts) {
      bool found = false;
      for (auto it = std::sregex_iterator(text.begin(), text.end(), contact_re); it != std::sregex_iterator(); ++it) {
        const std::smatch& cm = *it;
        if (cm[1].str() != c.link) continue;
        const Vec3 p(std::stod(cm[2].str()), std::stod(cm[3].str()), std::stod(cm[4].str()));
        found = found || (p - c.p_OQ_O).cwiseAbs().maxCoeff() <= 0.5e-4 + 1e-9;
      }
      EXPECT_TRUE(found) << "stored contact on " << c.link << " at " << c.p_OQ_O.transpose() << " not printed:\n"
                         << text;
    }
  }
}

TEST(GraspTryCli, SameContactsAndEpsilonAsPlanOnYumi) {
  BIGRASP_NEEDS_SHARED_DATA();
  ExpectTryMatchesPlan(BIGRASP_SOURCE_DIR "/tests/data/robots/yumi.json",
                       BIGRASP_SOURCE_DIR "/../shared/data/objects/ycb_006_mustard_bottle.obj", "yumi");
}

TEST(GraspTryCli, SameContactsAndEpsilonAsPlanOnArmar3) {
  ExpectTryMatchesPlan(BIGRASP_SOURCE_DIR "/data/robots/armar3/armar3.json",
                       BIGRASP_SOURCE_DIR "/data/objects/vase.obj", "armar3");
}

}  // namespace
}  // namespace bigrasp
