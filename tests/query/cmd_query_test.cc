// `bigrasp query --solve` as a user runs it (subprocesses of build/bigrasp): the object mesh for the
// final collision check comes from the database's mesh path or --object-mesh, and a missing file is
// one error line naming it (exit 1).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "kinematics/robot_profile.h"
#include "reach/robot_maps.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs bigrasp with args, stdout / stderr captured to files in dir.
CliRun RunBigrasp(const std::string& dir, const std::vector<std::string>& args) {
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const int status = test::RunBigrasp(args, out, err);
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

struct Fixture {
  std::string dir, db, map;
};

// A database with one object whose recorded mesh path does not exist (no grasps: the mesh is
// loaded before the query runs), and a tiny base map.
const Fixture& Files() {
  static const Fixture f = [] {
    Fixture x;
    // Per process: ctest runs each test in its own process, in parallel; a shared folder would be
    // wiped and its stdout/stderr files overwritten by the others.
    x.dir = std::string(BIGRASP_BINARY_DIR) + "/test_scratch/cmd_query_" + std::to_string(getpid());
    fs::remove_all(x.dir);
    fs::create_directories(x.dir);
    const RobotProfile profile = RobotProfile::Load(kRobot);
    x.db = x.dir + "/q.db";
    db::GraspDb gdb = db::GraspDb::Open(x.db, db::OpenMode::kCreate);
    db::RobotRecord rr;
    rr.name = "armar3";
    rr.profile_sha256 = profile.profile_sha256();
    rr.urdf_sha256 = profile.urdf_sha256();
    gdb.UpsertRobot(rr);
    db::ObjectRecord orec;
    orec.name = "vase";
    orec.mesh_path = x.dir + "/moved/vase.obj";
    orec.mesh_sha256 = std::string(64, '0');
    gdb.UpsertObject(orec);
    RobotReachOptions ro;
    ro.build.samples = 20000;
    ro.build.seed = 1;
    ro.build.threads = 1;
    ro.cell_size = 0.1;
    ro.orientation_divisions = 4;
    x.map = x.dir + "/base.reach";
    BuildRobotReachMap(profile, ReachChainKind::kBase, ro).Save(x.map);
    return x;
  }();
  return f;
}

std::vector<std::string> SolveArgs() {
  const Fixture& f = Files();
  return {"query", f.db, "--object", "vase", "--object-pose", "0.6 0 0.9 0 0 0", "--base-map", f.map,
          "--robot", kRobot, "--solve"};
}

size_t Lines(const std::string& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), '\n')); }

TEST(CmdQuery, MovedMeshOfTheDatabaseIsOneErrorLineNamingTheFile) {
  const CliRun r = RunBigrasp(Files().dir, SolveArgs());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("bigrasp: error: query --solve: object 'vase': load mesh '", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("'" + Files().dir + "/moved/vase.obj'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--object-mesh"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CmdQuery, BadObjectMeshOptionIsOneErrorLineNamingTheFile) {
  std::vector<std::string> args = SolveArgs();
  const std::string bad = Files().dir + "/no_such_mesh.stl";
  args.insert(args.end(), {"--object-mesh", bad});
  const CliRun r = RunBigrasp(Files().dir, args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("load mesh '" + bad + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
}

TEST(CmdQuery, NoCollisionCheckSkipsTheMesh) {
  // Without the check the mesh is not needed: the run gets as far as the (empty) query.
  std::vector<std::string> args = SolveArgs();
  args.push_back("--no-collision-check");
  const CliRun r = RunBigrasp(Files().dir, args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no reachable grasp of 'vase'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("load mesh"), std::string::npos) << r.err;
}

TEST(CmdQuery, ObjectMeshNeedsSolve) {
  std::vector<std::string> args = SolveArgs();
  args.pop_back();  // --solve
  args.insert(args.end(), {"--object-mesh", "x.obj"});
  const CliRun r = RunBigrasp(Files().dir, args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--object-mesh and --no-collision-check need --solve"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bigrasp
