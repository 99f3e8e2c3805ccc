// `bigrasp db migrate` upgrades a version-1 grasp database in place; read-only commands on a
// version-1 file say how (docs/database.md, "Versioning and identification").
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "db/grasp_db.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

using test::Slurp;

TEST(DbCli, MigrateUpgradesAVersion1FileInPlace) {
  const std::string dir = std::string(BIGRASP_BINARY_DIR) + "/test_db_migrate_cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/v1.db";
  // A version-1 file from the frozen version-1 schema, with one object.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  const std::string sql = Slurp(std::string(BIGRASP_SOURCE_DIR) + "/tests/db/data/grasp_db_v1.sql") +
                          "INSERT INTO objects (id, name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, "
                          "torque_scale, status, error, updated_at) VALUES (7, 'vase', '/x/vase.obj', '', 1, 0, 0, "
                          "0, 1, 'done', '', 't');";
  ASSERT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(raw);
  sqlite3_close(raw);

  const int info = test::RunBigrasp({"db", "info", path}, dir + "/info.out", dir + "/info.err");
  EXPECT_TRUE(WIFEXITED(info) && WEXITSTATUS(info) == 1);
  EXPECT_EQ(Slurp(dir + "/info.err"), "bigrasp: error: open grasp db '" + path +
                                          "': schema version 1 is older than this bigrasp's 7; migrate it in "
                                          "place with 'bigrasp db migrate " +
                                          path + "' (any plan into it does the same)\n");
  EXPECT_EQ(test::RunBigrasp({"db", "migrate", path}, dir + "/m1.out"), 0);
  EXPECT_EQ(Slurp(dir + "/m1.out"), path + ": migrated schema version 1 -> 7\n");
  EXPECT_EQ(test::RunBigrasp({"db", "migrate", path}, dir + "/m2.out"), 0);
  EXPECT_EQ(Slurp(dir + "/m2.out"), path + ": schema version 7, nothing to migrate\n");
  const db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  EXPECT_TRUE(gdb.Verify().empty());
  ASSERT_TRUE(gdb.FindObject("vase").has_value());
  EXPECT_EQ(gdb.FindObject("vase")->id, 7);
  EXPECT_EQ(gdb.FindObject("vase")->status, db::ObjectStatus::kDone);
}

}  // namespace
}  // namespace bigrasp
