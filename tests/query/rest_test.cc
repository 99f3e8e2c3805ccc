// plan --rest and the query's resting-pose match (docs/planner.md, "Resting poses"):
//  - the projected base map (reach/rest_reach.h) against a slow reference that never uses it: for
//    random X_OC of a box resting on a face, sample table heights h and yaws and ask the base map
//    itself (CountFreeXY, then Count at an explicit x, y) whether X_BC = T(x, y, h) RotZ(yaw) X_SC
//    is reached;
//  - grasps planned with --rest (PlanObject into a database) are reachable by that reference at their
//    stored resting pose, the object's resting poses are stored, and the query picks pose k for an
//    object pose resting on face k (and none for a tilted one);
//  - bad arguments of `bigrasp plan --rest` are one error line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "db/digest.h"
#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "geometry/stable_poses.h"
#include "pipeline/plan_object.h"
#include "planner/planner.h"
#include "query/query.h"
#include "reach/rest_reach.h"
#include "reach/robot_maps.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kBox = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";
constexpr double kHMin = 0.6, kHMax = 0.9;

std::string Scratch() {
  // Per process: ctest runs the tests in parallel processes.
  const std::string dir = std::string(BIGRASP_BINARY_DIR) + "/test_scratch/rest_" + std::to_string(getpid());
  fs::create_directories(dir);
  return dir;
}

// The coarse base map of the query tests (5 cm, n = 6), saved for PlanObject.
const std::string& BaseMapPath() {
  static const std::string path = [] {
    RobotReachOptions ro;
    ro.build.samples = 300000;
    ro.build.seed = 5;
    ro.build.threads = 2;
    ro.cell_size = 0.05;
    ro.orientation_divisions = 6;
    const std::string p = Scratch() + "/base.reach";
    BuildRobotReachMap(RobotProfile::Load(kRobot), ReachChainKind::kBase, ro).Save(p);
    return p;
  }();
  return path;
}
const ReachMap& BaseMap() {
  static const ReachMap map = ReachMap::Load(BaseMapPath());
  return map;
}

// The slow reference: heights every 5 mm in [kHMin, kHMax], yaws every 0.5 deg, the map's own
// free-xy count (max over x, y), then an explicit x, y cell centre where Count agrees. Never uses
// RestReachMap. *witness gets the pose found.
bool ReferenceReachable(const ReachMap& map, const Pose& X_SC, Pose* witness = nullptr) {
  for (int i = 0; i <= 60; ++i) {
    const double h = kHMin + (kHMax - kHMin) * i / 60.0;
    for (int k = 0; k < 720; ++k) {
      Pose X_BC = Pose::Identity();
      X_BC.translation() = Vec3(0, 0, h);
      X_BC.linear() = Eigen::AngleAxisd(2 * M_PI * k / 720.0, Vec3::UnitZ()).toRotationMatrix();
      X_BC = X_BC * X_SC;
      if (map.CountFreeXY(X_BC) == 0) continue;
      const ReachGrid& g = map.grid();
      const auto dims = g.dims();
      for (int ix = 0; ix < dims[0]; ++ix)
        for (int iy = 0; iy < dims[1]; ++iy) {
          Pose X = X_BC;
          X.translation().x() = g.lower.x() + (ix + 0.5) * g.cell_size;
          X.translation().y() = g.lower.y() + (iy + 0.5) * g.cell_size;
          if (map.Count(X) > 0) {
            if (witness) *witness = X;
            return true;
          }
        }
      ADD_FAILURE() << "CountFreeXY > 0 but no x, y cell has a count";
    }
  }
  return false;
}

TEST(RestReach, ProjectedMapAgreesWithABruteForceOverTheBaseMap) {
  const ReachMap& map = BaseMap();
  const RestReachMap rest(map);
  const TriangleMesh box = MakeBox(Vec3(0.3, 0.2, 0.15));
  const std::vector<StablePose> poses = ComputeStablePoses(box, Vec3::Zero());
  ASSERT_EQ(poses.size(), 6u);
  Rng rng = Rng::ForStream(17, 0);
  int both = 0, neither = 0, fast_only = 0, slow_only = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const StablePose& sp = poses[i % poses.size()];
    // Random Center of Arms poses above the table: heights 0..1 m over it, tilts up to 90 deg.
    const double tilt = M_PI / 2 * rng.Uniform(), dir = 2 * M_PI * rng.Uniform(), yaw = 2 * M_PI * rng.Uniform();
    Pose X_SC = Pose::Identity();
    X_SC.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) *
                     Eigen::AngleAxisd(tilt, Vec3(std::cos(dir), std::sin(dir), 0)))
                        .toRotationMatrix();
    X_SC.translation() = Vec3(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Uniform(0.0, 1.0));
    const Pose X_OC = sp.X_SO.inverse() * X_SC;  // what the planner hands accept_coa
    const bool fast = rest.Reachable(sp.X_SO * X_OC, kHMin, kHMax);
    const bool slow = ReferenceReachable(map, sp.X_SO * X_OC);
    both += fast && slow;
    neither += !fast && !slow;
    fast_only += fast && !slow;
    slow_only += !fast && slow;
  }
  std::printf("projected vs brute force on %d random X_OC: both reach %d, neither %d, projected only %d, brute "
              "force only %d\n",
              n, both, neither, fast_only, slow_only);
  EXPECT_GE(both, n / 10);
  EXPECT_GE(neither, n / 10);
  EXPECT_LE(fast_only, n / 50) << "accepted, but the base map has no such pose";
  EXPECT_LE(slow_only, n / 20) << "rejected, but the base map reaches it";
}

TEST(RestReach, SplitOfTheGraspsOverThePoses) {
  EXPECT_EQ(pipeline::SplitRestGrasps(20, {0.5, 0.3, 0.2}), (std::vector<int>{10, 6, 4}));
  EXPECT_EQ(pipeline::SplitRestGrasps(3, {0.9, 0.05, 0.05}), (std::vector<int>{1, 1, 1}));
  EXPECT_EQ(pipeline::SplitRestGrasps(10, {0.35, 0.35, 0.3}), (std::vector<int>{4, 3, 3}));
  int sum = 0;
  for (const int g : pipeline::SplitRestGrasps(101, {0.21, 0.2, 0.2, 0.2, 0.06, 0.06, 0.04, 0.03})) sum += g;
  EXPECT_EQ(sum, 101);
  EXPECT_THROW(pipeline::SplitRestGrasps(2, {0.5, 0.3, 0.2}), Error);
}

struct Planned {
  std::string db;
  std::vector<StablePose> poses;  // as PlanObject computed them
  pipeline::ObjectResult result;
};

pipeline::RunSpec BoxSpec() {
  pipeline::RunSpec s;
    s.robot = kRobot;
    s.seed = 3;
    s.grasps = 6;
    s.threads = 2;
    s.use_reach_map = false;
    s.object.medial.num_samples = 6000;
    s.rest.poses = 2;
    s.rest.h_min = kHMin;
    s.rest.h_max = kHMax;
    s.rest.base_map = BaseMapPath();
  return s;
}

std::string FreshDb(const std::string& name) {
  const std::string db = Scratch() + "/" + name + ".db";
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db + ext);
  return db;
}

// 6 grasps of the bundled box on its 2 most probable faces, no arms map (a unit test).
const Planned& PlannedBox() {
  static const Planned p = [] {
    Planned x;
    x.db = FreshDb("box_rest");
    const pipeline::PlanSetup setup = pipeline::MakePlanSetup(BoxSpec());
    pipeline::DbSink sink(x.db);
    x.result = pipeline::PlanObject(setup, {kBox, "box", 1.0}, sink);
    sink.Close();
    const TriangleMesh mesh = LoadMesh(kBox);
    x.poses = ComputeStablePoses(mesh, ObjectCenterOfMass(mesh));
    return x;
  }();
  return p;
}

TEST(RestPlan, PlannedGraspsAreReachableAtTheirRestingPoseByTheBruteForce) {
  const Planned& p = PlannedBox();
  ASSERT_EQ(p.result.outcome, pipeline::ObjectOutcome::kDone) << p.result.reason;
  const db::GraspDb gdb = db::GraspDb::Open(p.db, db::OpenMode::kReadOnly);
  const auto obj = gdb.FindObject("box");
  ASSERT_TRUE(obj);
  const std::vector<db::GraspRecord> grasps = gdb.ReadGrasps(obj->id);
  ASSERT_EQ(grasps.size(), 6u);
  const std::vector<int> split = pipeline::SplitRestGrasps(6, {p.poses[0].probability, p.poses[1].probability});
  std::map<int64_t, int> per_pose;
  for (const db::GraspRecord& g : grasps) {
    ASSERT_TRUE(g.rest_pose);
    ASSERT_TRUE(*g.rest_pose == 0 || *g.rest_pose == 1) << *g.rest_pose;
    ++per_pose[*g.rest_pose];
    // Each pose has its own attempt range (kRestAttemptStride).
    EXPECT_EQ(static_cast<uint64_t>(g.attempt) / pipeline::kRestAttemptStride, static_cast<uint64_t>(*g.rest_pose));
    const Pose X_SC = p.poses[*g.rest_pose].X_SO * g.X_OC.ToPose();
    Pose witness;
    EXPECT_TRUE(ReferenceReachable(BaseMap(), X_SC, &witness))
        << "grasp " << g.id << " (pose " << *g.rest_pose << ") is not reachable at rest";
  }
  EXPECT_EQ(per_pose[0], split[0]);
  EXPECT_EQ(per_pose[1], split[1]);
}

TEST(RestPlan, RestPosesAreStoredAndTheQueryPicksTheFaceTheObjectRestsOn) {
  const Planned& p = PlannedBox();
  const db::GraspDb gdb = db::GraspDb::Open(p.db, db::OpenMode::kReadOnly);
  const auto obj = gdb.FindObject("box");
  ASSERT_TRUE(obj);
  const std::vector<db::RestPoseRecord> stored = gdb.ReadRestPoses(obj->id);
  ASSERT_EQ(stored.size(), p.poses.size());
  for (size_t k = 0; k < stored.size(); ++k) {
    EXPECT_EQ(stored[k].pose, static_cast<int64_t>(k));
    EXPECT_NEAR(stored[k].probability, p.poses[k].probability, 1e-12);
    EXPECT_TRUE(stored[k].X_SO.ToPose().isApprox(p.poses[k].X_SO, 1e-9));
  }
  const RobotProfile profile = RobotProfile::Load(kRobot);
  for (size_t k = 0; k < stored.size(); ++k) {
    // The box on face k, 0.7 m ahead on a 0.75 m table, turned by some yaw.
    Pose X_BS = Pose::Identity();
    X_BS.translation() = Vec3(0.7, 0.0, 0.75);
    X_BS.linear() = Eigen::AngleAxisd(0.3 * static_cast<double>(k), Vec3::UnitZ()).toRotationMatrix();
    const Pose X_BO = X_BS * stored[k].X_SO.ToPose();
    query::RestPoseMatch nearest;
    const auto m = query::MatchRestPoses(stored, X_BO.linear(), 10 * M_PI / 180, &nearest);
    ASSERT_EQ(m.size(), 1u) << "face " << k;
    EXPECT_EQ(m[0].pose, static_cast<int64_t>(k));
    EXPECT_LT(m[0].angle, 1e-6);
    // The query sees only that pose's grasps (none planned without a pose here).
    query::QueryOptions qo;
    qo.object = "box";
    qo.free_xy = true;
    qo.top = 0;
    qo.use_rtree = false;
    qo.rest_poses = std::vector<int64_t>{m[0].pose};
    const query::QueryResult r = query::RunQuery(gdb, profile, BaseMap(), X_BO, qo);
    EXPECT_EQ(r.stats.object_grasps, k < 2 ? pipeline::SplitRestGrasps(6, {p.poses[0].probability,
                                                                          p.poses[1].probability})[k]
                                           : 0);
    for (const query::QueryHit& h : r.hits) {
      const auto g = gdb.ReadGrasp(h.grasp_id);
      ASSERT_TRUE(g && g->rest_pose);
      EXPECT_EQ(*g->rest_pose, static_cast<int64_t>(k));
    }
    if (k < 2) {
      EXPECT_GT(r.stats.reachable, 0) << "the grasps planned for face " << k << " are found reachable there";
    }
  }
  // Tilted by 30 deg: no face is down.
  const Pose X_BO = PoseFromXyzRpy(Vec3(0.7, 0, 0.8), Vec3(0.52, 0, 0)) * stored[0].X_SO.ToPose();
  query::RestPoseMatch nearest;
  EXPECT_TRUE(query::MatchRestPoses(stored, X_BO.linear(), 10 * M_PI / 180, &nearest).empty());
  EXPECT_EQ(nearest.pose, 0);
  EXPECT_NEAR(nearest.angle, 0.52, 1e-6);
}

// Stopped in the first pose, and again in the second, each time resumed by the same call: the same
// rows as the run without a stop.
TEST(RestPlan, AStoppedRunResumesToTheSameRows) {
  const Planned& p = PlannedBox();
  const std::string db = FreshDb("box_rest_resume");
  const pipeline::PlanSetup setup = pipeline::MakePlanSetup(BoxSpec());
  for (const int stop_after : {2, 2, 0}) {
    std::atomic<bool> stop{false};
    pipeline::PlanHooks hooks;
    if (stop_after > 0) hooks.on_grasp = [&](int queued) { if (queued >= stop_after) stop = true; };
    pipeline::DbSink sink(db);
    const pipeline::ObjectResult r = pipeline::PlanObject(setup, {kBox, "box", 1.0}, sink, {}, &stop, hooks);
    sink.Close();
    EXPECT_EQ(r.outcome, stop_after > 0 ? pipeline::ObjectOutcome::kInterrupted : pipeline::ObjectOutcome::kDone);
  }
  auto digest = [](const std::string& path) {
    const db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
    for (const auto& d : db::ContentDigest(gdb))
      if (d.name == "box") return d;
    return db::ObjectDigest{};
  };
  const db::ObjectDigest a = digest(p.db), b = digest(db);
  EXPECT_EQ(b.grasps, 6);
  EXPECT_TRUE(a == b) << a.sha256 << " vs " << b.sha256;
}

struct CliRun {
  int exit_code = -1;
  std::string err;
};
CliRun Plan(const std::vector<std::string>& extra) {
  const std::string dir = Scratch();
  std::vector<std::string> args = {"plan", "--robot", kRobot, "--object", kBox, "--db", dir + "/cli.db",
                                   "--grasps", "2", "--no-reach", "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  const int st = test::RunBigrasp(args, dir + "/cli.out", dir + "/cli.err");
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, test::Slurp(dir + "/cli.err")};
}
int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(RestPlanCli, BadArgumentsAreOneErrorLine) {
  const CliRun no_map = Plan({"--rest", "2"});
  EXPECT_EQ(no_map.exit_code, 1);
  EXPECT_EQ(Lines(no_map.err), 1) << no_map.err;
  EXPECT_NE(no_map.err.find("--rest needs --base-map FILE"), std::string::npos) << no_map.err;
  EXPECT_NE(no_map.err.find("reach build"), std::string::npos) << no_map.err;
  for (const std::string bad : {"0.9", "a:0.9", "0.6:", "0.6:0.9x"}) {
    const CliRun r = Plan({"--rest", "2", "--base-map", BaseMapPath(), "--rest-height", bad});
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--rest-height: expected MIN:MAX"), std::string::npos) << r.err;
  }
  const CliRun inverted = Plan({"--rest", "2", "--base-map", BaseMapPath(), "--rest-height", "0.9:0.6"});
  EXPECT_EQ(inverted.exit_code, 1);
  EXPECT_EQ(Lines(inverted.err), 1) << inverted.err;
  EXPECT_NE(inverted.err.find("MIN <= MAX"), std::string::npos) << inverted.err;
  const CliRun missing = Plan({"--rest", "2", "--base-map", Scratch() + "/nope.reach"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(Lines(missing.err), 1) << missing.err;
  EXPECT_NE(missing.err.find("nope.reach"), std::string::npos) << missing.err;
  const CliRun both = Plan({"--rest", "2", "--rest-pose", "1", "--base-map", BaseMapPath()});
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_EQ(Lines(both.err), 1) << both.err;
  const CliRun too_many = Plan({"--rest", "3", "--base-map", BaseMapPath()});
  EXPECT_EQ(too_many.exit_code, 1);
  EXPECT_NE(too_many.err.find("--grasps >= 3"), std::string::npos) << too_many.err;
}

}  // namespace
}  // namespace bigrasp
