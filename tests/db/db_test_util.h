// Shared helpers for the db tests: random but valid records, scratch directories and paths, raw
// SQLite reads.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "db/grasp_db.h"

namespace bigrasp::db::testing {

/// A fresh directory under the build tree; removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) {
    path_ = std::string(BIGRASP_BINARY_DIR) + "/test_scratch/db_" + name + "_" + std::to_string(::getpid());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline PoseRecord RandomPose(Rng& rng) {
  PoseRecord p;
  p.x = rng.Uniform(-1, 1);
  p.y = rng.Uniform(-1, 1);
  p.z = rng.Uniform(-1, 1);
  Eigen::Quaterniond q(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  p.qw = q.w();
  p.qx = q.x();
  p.qy = q.y();
  p.qz = q.z();
  return p;
}

/// A valid grasp with `contacts` contacts (half per hand) and random (finite) values.
inline GraspRecord RandomGrasp(Rng& rng, int64_t run_id, int64_t object_id, int64_t attempt,
                               int contacts = 12) {
  GraspRecord g;
  g.run_id = run_id;
  g.object_id = object_id;
  g.attempt = attempt;
  g.X_OL = RandomPose(rng);
  g.X_OR = RandomPose(rng);
  g.X_OC = RandomPose(rng);
  for (const char* arm : {"l_", "r_"}) {
    for (int j = 0; j < 7; ++j) g.joints[std::string(arm) + "arm_joint_" + std::to_string(j)] = rng.Uniform(-3, 3);
    for (int j = 0; j < 3; ++j) g.joints[std::string(arm) + "finger_" + std::to_string(j)] = rng.Uniform(0, 0.04);
  }
  g.epsilon = rng.Uniform(0, 0.5);
  g.gws_volume = rng.Uniform(0, 1e-3);
  g.manip_left = rng.Uniform(0, 1);
  g.manip_right = rng.Uniform(0, 1);
  g.cluster_volume = rng.Uniform(1e-9, 1e-3);
  for (int k = 0; k < kClusterExtents; k += 2) {
    g.cluster_extents[k] = -rng.Uniform(0, 0.2);
    g.cluster_extents[k + 1] = rng.Uniform(0, 0.2);
  }
  g.left_candidate = static_cast<int64_t>(rng.Uniform(0, 1000));
  if (attempt % 2 == 0) g.right_candidate = static_cast<int64_t>(rng.Uniform(0, 1000));
  for (int c = 0; c < contacts; ++c) {
    ContactRecord ct;
    ct.hand = c % 2 == 0 ? 'L' : 'R';
    ct.link = std::string(ct.hand == 'L' ? "l_" : "r_") + "finger_link_" + std::to_string(c / 2);
    ct.p_OQ_O = Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    ct.n_O = Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)).normalized();
    g.contacts.push_back(ct);
  }
  return g;
}

struct SeededDb {
  int64_t robot_id = 0, object_id = 0, run_id = 0;
};

/// Adds one robot, one object ("vase") and one run to db.
inline SeededDb Seed(GraspDb& db, const std::string& object_name = "vase") {
  SeededDb s;
  RobotRecord r;
  r.name = "pr2";
  r.profile_sha256 = std::string(64, 'a');
  r.urdf_sha256 = std::string(64, 'b');
  r.profile_json = R"({"arms": 2})";
  s.robot_id = db.UpsertRobot(r);
  ObjectRecord o;
  o.name = object_name;
  o.mesh_path = "/data/objects/" + object_name + ".obj";
  o.mesh_sha256 = std::string(64, 'c');
  o.scale = 0.001;
  o.p_OM_O = Vec3(0.01, -0.02, 0.3);
  o.torque_scale = 0.15;
  s.object_id = db.UpsertObject(o);
  RunRecord run;
  run.robot_id = s.robot_id;
  run.params_json = R"({"mu": 0.5, "cone_edges": 8})";
  run.seed = 42;
  s.run_id = db.BeginRun(run);
  return s;
}

/// A fresh path for `name` in ::testing::TempDir()/dir: the directory made, the file and its -wal
/// and -shm removed.
inline std::string FreshPath(const std::string& dir, const std::string& name) {
  const std::string d = ::testing::TempDir() + "/" + dir;
  std::filesystem::create_directories(d);
  const std::string p = d + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p + suffix);
  return p;
}

/// Runs `sql` on a raw SQLite connection to `path` (to build foreign files and to tamper with a
/// database); a failing open or statement fails the test.
inline void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg);
  EXPECT_EQ(rc, SQLITE_OK) << (msg ? msg : "");
  sqlite3_free(msg);
  sqlite3_close(db);
}

/// The first column of the first row that `sql` gives on the file `path`, opened read-only with
/// SQLite itself (not GraspDb), or -1 without a row; a failing open or statement fails the test.
inline int64_t RawInt(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  const int64_t v = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -1;
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

/// The message of the bigrasp::Error that f() throws, or "" if it throws none.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace bigrasp::db::testing
