// `query --base-placement` verifies its best placements (issue 13, item 3). Reproduction: a box
// (data/objects/box.obj, 0.6 x 0.4 x 0.3 m, held with two hands) planned by `bigrasp plan`, a coarse
// base map, the object 0.7 m ahead of W at several heights: the best placement by map count alone
// can solve into in_collision (platform vs hip) or not_reached; the verified ranking holds only
// placements that re-check clean with code that is not the query's (FK of the returned joints in
// the world frame, a fresh RobotCollisionModel / RobotCollisionState and the planner's
// SceneCollision). Timings are printed, not asserted.
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "collision/collision.h"
#include "collision/robot_collision.h"
#include "collision/scene_collision.h"
#include "core/error.h"
#include "core/pose.h"
#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "query/query.h"
#include "reach/robot_maps.h"
#include "tools/run_bigrasp.h"

namespace bigrasp::query {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kBox = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";
constexpr double kTolPosition = 1e-3;  // m: SolveOptions' FK tolerance
constexpr double kTolRotation = 1e-2;  // rad
const std::vector<double> kHeights = {0.6, 0.7, 0.85, 1.0, 1.2};  // m: object origin (its bottom face) in W

const RobotProfile& Profile() {
  static const RobotProfile p = RobotProfile::Load(kRobot);
  return p;
}

struct Files {
  std::string dir, db, map_path;
  std::shared_ptr<const ReachMap> map;
};

// 24 grasps of the box planned by the CLI (as a user does; ~3 s), and a coarse base map (5 cm cells,
// n = 6: a recall-heavy predicate, as a small map is).
const Files& TestFiles() {
  static const Files f = [] {
    Files x;
    // Per process (ctest runs the tests in parallel processes; a shared folder would be wiped).
    x.dir = std::string(BIGRASP_BINARY_DIR) + "/test_scratch/placement_verify_" + std::to_string(getpid());
    fs::remove_all(x.dir);
    fs::create_directories(x.dir);
    x.db = x.dir + "/box.db";
    const int st = test::RunBigrasp({"plan", "--robot", kRobot, "--object", kBox, "--grasps", "24", "--db", x.db,
                                     "--threads", "2", "--seed", "4", "--no-reach", "--medial-samples", "6000",
                                     "--quiet"},
                                    x.dir + "/plan.out", x.dir + "/plan.err");
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << test::Slurp(x.dir + "/plan.err");
    RobotReachOptions ro;
    ro.build.samples = 300000;
    ro.build.seed = 5;
    ro.build.threads = 2;
    ro.cell_size = 0.05;
    ro.orientation_divisions = 6;
    x.map = std::make_shared<const ReachMap>(BuildRobotReachMap(Profile(), ReachChainKind::kBase, ro));
    x.map_path = x.dir + "/base.reach";
    x.map->Save(x.map_path);
    return x;
  }();
  return f;
}

Pose ObjectPose(double z) { return PoseFromXyzRpy(Vec3(0.7, 0, z), Vec3::Zero()); }

PlacementOptions Options(int verify_top) {
  PlacementOptions po;
  po.query.object = "box";
  po.radius = 1.0;
  po.step = 0.1;
  po.yaws = 4;
  po.top = 0;  // every passing one
  po.verify_top = verify_top;
  return po;
}

// The independent re-check of one verified placement, in the world frame W (the query works in B).
struct Recheck {
  const db::GraspDb& gdb;
  TriangleMesh mesh_O;
  CollisionGeometry geometry;
  RobotCollisionModel model;
  SceneCollision scene;
  explicit Recheck(const db::GraspDb& g, const TriangleMesh& m)
      : gdb(g), mesh_O(m), geometry(CollisionGeometry::FromMesh(mesh_O)),
        model(RobotCollisionModel::FromProfile(Profile(), &geometry, /*separate_hands=*/true)),
        scene(Profile(), mesh_O) {}

  // FK of the returned joints reproduces both grasp frames; no body-object or self collision.
  void ExpectClean(const Placement& p, const Pose& X_WO) const {
    SCOPED_TRACE("placement " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.yaw));
    const PlacementAttempt* a = p.Decisive();
    ASSERT_NE(a, nullptr);
    const std::optional<db::GraspRecord> g = gdb.ReadGrasp(a->grasp_id);
    ASSERT_TRUE(g.has_value());
    const RobotModel& rm = Profile().model();
    VecX q = Profile().OpenHandsQ();
    JointOverrides overrides;
    std::vector<std::string> unknown;
    rm.SplitJointValues(a->solution.joints, &q, &overrides, &unknown);
    ASSERT_TRUE(unknown.empty()) << unknown.front();
    EXPECT_TRUE(rm.WithinLimits(q, 1e-9));
    const Pose X_WB = PoseFromXyzRpy(Vec3(p.x, p.y, 0), Vec3(0, 0, p.yaw));
    const std::vector<Pose> X_BK = rm.ForwardKinematics(q, overrides);
    for (Side side : {Side::kLeft, Side::kRight}) {
      const Pose X_WG = X_WB * Profile().X_BG(side, X_BK);
      const Pose X_WG_goal = X_WO * (side == Side::kLeft ? g->X_OL : g->X_OR).ToPose();
      EXPECT_LT(TranslationDistance(X_WG, X_WG_goal), kTolPosition);
      EXPECT_LT(RotationAngle(X_WG, X_WG_goal), kTolRotation);
    }
    RobotCollisionState state(model);
    state.SetConfiguration(q, overrides, X_WB);
    state.SetObjectPose(X_WO);
    CollisionPair c;
    EXPECT_FALSE(state.BodyObjectCollision(&c)) << rm.link(std::min(c.body_a, c.body_b)).name << " vs object";
    EXPECT_FALSE(state.HeldSelfCollision(&c)) << rm.link(c.body_a).name << " / " << rm.link(c.body_b).name;
    SceneCollisionWorkspace ws(scene);
    EXPECT_FALSE(scene.InCollision(q, overrides, X_WO.inverse() * X_WB, SceneCollision::kHeld, ws));
  }
};

std::string Outcome(const Placement& p) {
  std::string s = SolveStatusName(p.status);
  if (const PlacementAttempt* a = p.Decisive())
    for (const auto& pair : a->solution.collisions) s += " " + pair.a + "/" + pair.b;
  return s;
}

TEST(QueryPlacement, VerifiedRankingHoldsOnlyPlacementsThatRecheckClean) {
  const Files& f = TestFiles();
  const db::GraspDb gdb = db::GraspDb::Open(f.db, db::OpenMode::kReadOnly);
  const std::optional<db::ObjectRecord> obj = gdb.FindObject("box");
  ASSERT_TRUE(obj.has_value());
  // The test's own mesh: loaded from the bundled file (not the query's LoadObjectMesh / scene).
  MeshLoadOptions lo;
  lo.scale = obj->scale > 0 ? obj->scale : 1.0;
  const Recheck recheck(gdb, LoadMesh(kBox, lo));
  const SceneCollision collision(Profile(), LoadObjectMesh(*obj));

  int top_fails = 0, fixed = 0, verified_total = 0, solves = 0;
  double verify_seconds = 0, worst_placement = 0;
  for (double z : kHeights) {
    SCOPED_TRACE("object at z " + std::to_string(z));
    const Pose X_WO = ObjectPose(z);
    const PlacementResult u = BasePlacement(gdb, Profile(), *f.map, X_WO, Options(0), &collision);
    EXPECT_TRUE(u.checked.empty());
    const PlacementResult v = BasePlacement(gdb, Profile(), *f.map, X_WO, Options(10), &collision);
    ASSERT_FALSE(u.ranked.empty()) << "no placement reaches a grasp: the case shows nothing";
    // The verified ones are the 10 best of the unverified ranking, in its order.
    ASSERT_EQ(v.checked.size(), std::min<size_t>(10, u.ranked.size()));
    for (size_t i = 0; i < v.checked.size(); ++i) {
      EXPECT_EQ(v.checked[i].x, u.ranked[i].x);
      EXPECT_EQ(v.checked[i].y, u.ranked[i].y);
      EXPECT_EQ(v.checked[i].yaw, u.ranked[i].yaw);
      EXPECT_TRUE(v.checked[i].verified);
      EXPECT_FALSE(v.checked[i].attempts.empty());
      EXPECT_LE(v.checked[i].attempts.size(), 3u);
    }
    // Ranked = exactly the solved ones among the checked, in score order.
    std::vector<const Placement*> solved;
    for (const Placement& p : v.checked)
      if (p.status == SolveStatus::kSolved) solved.push_back(&p);
    ASSERT_EQ(v.ranked.size(), solved.size());
    for (size_t i = 0; i < solved.size(); ++i) {
      EXPECT_EQ(v.ranked[i].x, solved[i]->x);
      EXPECT_EQ(v.ranked[i].y, solved[i]->y);
      EXPECT_EQ(v.ranked[i].yaw, solved[i]->yaw);
    }
    for (const Placement& p : v.ranked) {
      EXPECT_EQ(p.status, SolveStatus::kSolved);
      recheck.ExpectClean(p, X_WO);
    }
    // A reported in_collision outcome is a real collision (the fresh scene agrees).
    for (const Placement& p : v.checked) {
      if (p.status != SolveStatus::kInCollision) continue;
      const PlacementAttempt* a = p.Decisive();
      ASSERT_FALSE(a->solution.collisions.empty());
      const RobotModel& rm = Profile().model();
      VecX q = Profile().OpenHandsQ();
      JointOverrides ov;
      rm.SplitJointValues(a->solution.joints, &q, &ov);
      RobotCollisionState state(recheck.model);
      const Pose X_WB = PoseFromXyzRpy(Vec3(p.x, p.y, 0), Vec3(0, 0, p.yaw));
      state.SetConfiguration(q, ov, X_WB);
      state.SetObjectPose(X_WO);
      EXPECT_TRUE(state.BodyObjectCollision() || state.HeldSelfCollision());
    }
    const Placement& top = v.checked.front();
    const bool top_failed = top.status != SolveStatus::kSolved;
    top_fails += top_failed;
    fixed += top_failed && !v.ranked.empty();
    verified_total += static_cast<int>(v.checked.size());
    solves += v.solves;
    verify_seconds += v.verify_seconds;
    for (const Placement& p : v.checked) worst_placement = std::max(worst_placement, p.verify_seconds);
    char best[96] = "none";
    if (!v.ranked.empty())
      std::snprintf(best, sizeof best, "%.1f, %.1f, yaw %.2f, score rank %d", v.ranked[0].x, v.ranked[0].y,
                    v.ranked[0].yaw,
                    static_cast<int>(std::find_if(v.checked.begin(), v.checked.end(),
                                                  [](const Placement& p) { return p.status == SolveStatus::kSolved; }) -
                                     v.checked.begin()) + 1);
    std::printf("[ placement ] z %.2f: %lld scored placements; unverified top (%.1f, %.1f, yaw %.2f, %d grasps) -> %s; "
                "verified: %zu of %zu pass, best (%s); verification %.1f ms for %zu placements (%d solves)\n",
                z, static_cast<long long>(u.scored_placements), top.x, top.y, top.yaw, top.reachable_grasps,
                Outcome(top).c_str(), v.ranked.size(), v.checked.size(), best, 1e3 * v.verify_seconds,
                v.checked.size(), v.solves);
  }
  std::printf("[ placement ] cost: %.1f ms per verified placement, %.1f ms per solve, worst placement %.1f ms "
              "(%d placements, %d solves)\n",
              1e3 * verify_seconds / std::max(1, verified_total), 1e3 * verify_seconds / std::max(1, solves),
              1e3 * worst_placement, verified_total, solves);
  // The reproduction: the best placement by count alone fails somewhere, and verification finds
  // one that works there.
  EXPECT_GT(top_fails, 0) << "the unverified best placement solved at every height: no reproduction";
  EXPECT_GT(fixed, 0) << "where the unverified best failed, no verified placement passed";
}

TEST(QueryPlacement, OptionsAreChecked) {
  const Files& f = TestFiles();
  const db::GraspDb gdb = db::GraspDb::Open(f.db, db::OpenMode::kReadOnly);
  PlacementOptions po = Options(-1);
  EXPECT_THROW(BasePlacement(gdb, Profile(), *f.map, ObjectPose(1.0), po), Error);
  po = Options(3);
  po.grasps_per_placement = 0;
  EXPECT_THROW(BasePlacement(gdb, Profile(), *f.map, ObjectPose(1.0), po), Error);
}

// ---- CLI ----------------------------------------------------------------------------------------

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

CliRun RunCli(const std::vector<std::string>& args) {
  const std::string out = TestFiles().dir + "/stdout.txt", err = TestFiles().dir + "/stderr.txt";
  const int st = test::RunBigrasp(args, out, err);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, test::Slurp(out), test::Slurp(err)};
}

std::vector<std::string> PlacementArgs(double z) {
  const Files& f = TestFiles();
  char pose[64];
  std::snprintf(pose, sizeof pose, "0.7 0 %.2f 0 0 0", z);
  return {"query", f.db, "--object", "box", "--object-pose", pose, "--base-map", f.map_path, "--robot", kRobot,
          "--base-placement", "--radius", "1.0", "--step", "0.1"};
}

TEST(QueryPlacement, CliPrintsOutcomesAndExitsFourWhenNoVerifiedPlacementPasses) {
  const Files& f = TestFiles();
  const db::GraspDb gdb = db::GraspDb::Open(f.db, db::OpenMode::kReadOnly);
  const SceneCollision collision(Profile(), LoadObjectMesh(*gdb.FindObject("box")));
  // A height at which the best-scored placement fails but one of the 10 best passes (found by the
  // library, as above).
  double z_fail = -1;
  for (double z : kHeights) {
    if (BasePlacement(gdb, Profile(), *f.map, ObjectPose(z), Options(1), &collision).ranked.empty() &&
        !BasePlacement(gdb, Profile(), *f.map, ObjectPose(z), Options(10), &collision).ranked.empty()) {
      z_fail = z;
      break;
    }
  }
  ASSERT_GT(z_fail, 0) << "no height where the best placement fails and a verified one passes";

  std::vector<std::string> args = PlacementArgs(z_fail);
  args.insert(args.end(), {"--verify-top", "1"});
  CliRun r = RunCli(args);
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_NE(r.err.find("none of the 1 verified placements passed"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("verified ranking"), std::string::npos) << r.out;
  EXPECT_TRUE(r.out.find("in_collision") != std::string::npos || r.out.find("not_reached") != std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(none)"), std::string::npos) << r.out;

  // The default (10 verified) passes there, and JSON names every checked outcome.
  args = PlacementArgs(z_fail);
  args.insert(args.end(), {"--format", "json"});
  r = RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"checked\""), std::string::npos);
  EXPECT_NE(r.out.find("\"status\": \"solved\""), std::string::npos);
  EXPECT_NE(r.out.find("\"verify_top\": 10"), std::string::npos) << r.out;

  // --verify-top 0: the score ranking, said to be unverified, exit 0; no mesh needed.
  args = PlacementArgs(z_fail);
  args.insert(args.end(), {"--verify-top", "0"});
  r = RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("unverified ranking"), std::string::npos) << r.out;

  // An object pose no placement reaches: also exit 4 (nothing verified passes).
  r = RunCli(PlacementArgs(0.2));
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_NE(r.err.find("no placement"), std::string::npos) << r.err;

  // --verify-top needs --base-placement.
  args = PlacementArgs(1.0);
  args.erase(std::find(args.begin(), args.end(), "--base-placement"));
  args.insert(args.end(), {"--verify-top", "3"});
  r = RunCli(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--verify-top and --verify-grasps need --base-placement"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bigrasp::query
