// `bigrasp db merge` and `bigrasp db digest` as a user runs them: the one error line and exit code
// of a refused merge and of a missing input, the summary line, and digests that agree.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <string>

#include "db/shard_test_util.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

using db::testing::MakeShard;
using db::testing::ShardSpec;
using test::Slurp;

// One directory per test (ctest may run the tests of this file in parallel).
struct CliDir {
  CliDir() : path(std::string(BIGRASP_BINARY_DIR) + "/test_db_merge_cli/" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name()) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  std::string File(const std::string& name) const { return path + "/" + name; }
  std::string path;
};

int ExitCodeOf(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

TEST(DbMergeCli, RefusedMergePrintsOneLineAndLeavesNoOut) {
  CliDir dir;
  const std::string a = dir.File("a.db"), b = dir.File("b.db"), out = dir.File("out.db");
  MakeShard(a, {"cup"});
  ShardSpec mu;
  mu.params_json = R"({"arms_map":"arms.map sha256:0123","ik":{"tol_position":0.001},"mu":0.3})";
  MakeShard(b, {"vase"}, mu);
  const int status = test::RunBigrasp({"db", "merge", out, a, b}, dir.File("m.out"), dir.File("m.err"));
  EXPECT_EQ(ExitCodeOf(status), 1);
  EXPECT_EQ(Slurp(dir.File("m.err")),
            "bigrasp: error: db merge: run parameters differ: params.mu is 0.5 in '" + a + "' but 0.3 in '" + b + "'\n");
  EXPECT_EQ(Slurp(dir.File("m.out")), "");
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp-merge"));
}

TEST(DbMergeCli, MissingInputIsNamed) {
  CliDir dir;
  const std::string a = dir.File("a.db"), out = dir.File("out.db"), missing = dir.File("shard_7.db");
  MakeShard(a, {"cup"});
  const int status = test::RunBigrasp({"db", "merge", out, a, missing}, dir.File("m.out"), dir.File("m.err"));
  EXPECT_EQ(ExitCodeOf(status), 1);
  EXPECT_EQ(Slurp(dir.File("m.err")), "bigrasp: error: db merge: open grasp db '" + missing + "': no such file\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(DbMergeCli, MergedShardsHaveTheDigestOfTheWholeRun) {
  CliDir dir;
  const std::string s1 = dir.File("s1.db"), s2 = dir.File("s2.db"), whole = dir.File("whole.db"),
                    out = dir.File("out.db");
  MakeShard(s1, {"cup", "vase"}, {}, {"bowl"});
  MakeShard(s2, {"bowl"});
  ShardSpec single;
  single.reverse = true;
  MakeShard(whole, {"bowl", "cup", "vase"}, single);
  ASSERT_EQ(ExitCodeOf(test::RunBigrasp({"db", "merge", out, s1, s2}, dir.File("m.out"), dir.File("m.err"))), 0)
      << Slurp(dir.File("m.err"));
  const std::string summary = Slurp(dir.File("m.out"));
  EXPECT_EQ(summary.rfind("merged 15 grasps of 3 objects from 2 databases into " + out + " (robot pr2, run params sha256 ", 0),
            0u)
      << summary;
  for (const auto& [db, name] : {std::pair{out, "out"}, std::pair{whole, "whole"}}) {
    ASSERT_EQ(ExitCodeOf(test::RunBigrasp({"db", "digest", db}, dir.File(std::string(name) + ".digest"))), 0);
    ASSERT_EQ(ExitCodeOf(test::RunBigrasp({"db", "digest", db, "--grasps-only"},
                                          dir.File(std::string(name) + ".gdigest"))),
              0);
  }
  const std::string digest = Slurp(dir.File("out.digest"));
  EXPECT_EQ(digest, Slurp(dir.File("whole.digest")));
  EXPECT_EQ(Slurp(dir.File("out.gdigest")), Slurp(dir.File("whole.gdigest")));
  EXPECT_NE(digest, Slurp(dir.File("out.gdigest")));
  EXPECT_EQ(digest.rfind("bowl done 5 ", 0), 0u) << digest;
  EXPECT_NE(digest.find("\ntotal 3 15 "), std::string::npos) << digest;
}

}  // namespace
}  // namespace bigrasp
